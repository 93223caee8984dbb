// ripsnav explain: re-plans step K of a run folder from the positions after step K-1 and prints
// what the planner saw: fences, every examined candidate with its key and why it was rejected,
// the chosen tail and the path. Re-planning is deterministic, so it reproduces the recorded step.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>
#include <variant>

#include "cli/commands.hpp"
#include "cli/json_out.hpp"
#include "coordination/planner/planner.hpp"
#include "coordination/mission/run_folder.hpp"
#include "coordination/mission/run_io.hpp"
#include "coordination/mission/world_env.hpp"
#include "maps/scenario.hpp"
#include "maps/world_json.hpp"

namespace ripsnav::cli {
namespace {

struct ExplainOptions {
  std::string dir;
  int step = 1;
  int limit = 40;
};

std::string ids(const std::array<int, 3>& s) {
  std::string out;
  for (const int v : s)
    if (v >= 0) out += (out.empty() ? "" : ",") + std::to_string(v);
  return "{" + out + "}";
}

template <int D>
std::string pt(const Vec<D>& p) {
  std::string s = "(";
  for (int d = 0; d < D; ++d) s += (d ? ", " : "") + fmt_double(p[d]);
  return s + ")";
}

template <int D>
int explain_dim(const ExplainOptions& o, const Scenario& s, const WorldOf<D>& world) {
  const auto traj = read_trajectory<D>(o.dir + "/trajectory.csv");
  // The step after the last recorded one is the one that ended the mission (e.g. a fixed point).
  if (o.step < 1 || o.step > static_cast<int>(traj.size()))
    throw InputError("--step", 0, 0,
                     "expected a step in 1.." + std::to_string(static_cast<int>(traj.size())) +
                         " (steps recorded in " + o.dir + "/trajectory.csv)");
  // Re-planning replays no scenario events (failed bodies, inserted robots, a moved goal) yet.
  std::int64_t first_event = s.max_steps + 1;
  for (const auto& ev : s.events)
    first_event = std::min(first_event, std::visit([](const auto& e) { return e.step; }, ev));
  if (first_event <= o.step)
    throw InputError("--step", 0, 0,
                     "expected a step before the first scenario event (step " +
                         std::to_string(first_event) + "): explain does not replay events yet");
  const std::vector<Vec<D>>& pos = traj[static_cast<std::size_t>(o.step - 1)].positions;
  WorldEnvironment<D> env(world, s.robots.radius, s.radius);
  PlannerDef pd;
  pd.R = s.radius;
  pd.delta = s.delta;
  pd.eta = s.planner.eta;
  pd.tail = s.planner.tail;
  pd.max_candidates = static_cast<int>(s.planner.max_candidates);
  Vec<D> goal;
  for (int d = 0; d < D; ++d) goal[d] = s.goal.position[static_cast<std::size_t>(d)];
  auto h = s.heuristic == Heuristic::Geodesic ? make_geodesic<D>(env, goal, {}, s.robots.radius)
                                              : make_euclidean<D>(goal);
  Planner<D> planner(pd, RobotDef{s.robots.radius, s.robots.max_speed}, env);
  planner.set_heuristic(h.get());
  const StepPlan<D> plan = planner.plan(pos, true);

  std::ostringstream out;
  out << "step " << o.step << ": planned on the positions after step " << o.step - 1 << ", "
      << pos.size() << " robots, heuristic " << to_string(s.heuristic) << "\n";
  out << "communication components " << plan.comm_components << ", sensing components "
      << plan.sensing_components << ", motion-clear components " << plan.motion_components
      << ", fences " << plan.num_fences << ", candidates examined "
      << plan.candidates_examined << "\n";
  if (plan.motion_components > 1) {
    out << "motion-clear components (size, best possible tail heuristic):";
    for (std::size_t c = 0; c < plan.component_size.size(); ++c)
      out << "  [" << plan.component_size[c] << ", " << format_double(plan.component_best[c]) << "]";
    out << "\n";
  }
  std::map<std::string, int> by_reason;
  for (const auto& rec : plan.records) ++by_reason[std::string(to_string(rec.kind)) + " " + to_string(rec.reason)];
  out << "candidates by kind and outcome:";
  for (const auto& [k, n] : by_reason) out << "  " << k << "=" << n;
  out << "\n#  kind          key                    simplex       side sample node -> outcome\n";
  int shown = 0;
  for (const auto& rec : plan.records) {
    if (rec.reason == Reject::CapReached) continue;
    if (shown++ >= o.limit) break;
    char line[160];
    std::snprintf(line, sizeof line, "%-3d%-14s%-23s", shown, to_string(rec.kind),
                  fmt_double(rec.key.key).c_str());
    out << line << ids(rec.key.simplex) << " " << int(rec.key.side) << " " << rec.key.sample << " "
        << pt<D>(rec.p) << " -> " << to_string(rec.reason) << "\n";
  }
  if (plan.status == PlanStatus::FixedPoint) {
    out << "result: fixed point (no candidate of any kind yields a tail): the mission terminates\n";
  } else {
    out << "result: " << to_string(plan.kind) << " frontier " << pt<D>(plan.frontier) << " of simplex";
    for (const int v : plan.simplex) out << " " << v;
    out << ", tail " << plan.tail << (plan.bridge ? " (bridge: joins motion-clear components, no progress test)" : "")
        << ", path (tail -> head):";
    for (const int v : plan.path) out << " " << v;
    out << "\nmoves in execution order:\n";
    for (const auto& mv : plan.moves) out << "  robot " << mv.robot << " " << pt<D>(mv.from) << " -> " << pt<D>(mv.to) << "\n";
  }
  write_stdout(out.str());
  return 0;
}

}  // namespace

Command register_explain(CLI::App& parent) {
  auto opt = std::make_shared<ExplainOptions>();
  CLI::App* app = parent.add_subcommand("explain", "Show what the planner saw at one step of a run");
  app->add_option("dir", opt->dir, "Run folder")->required();
  app->add_option("--step", opt->step, "Step to explain (1 = the first planned step)")->required();
  app->add_option("--limit", opt->limit, "Candidates to list (default 40)");
  return {app, [opt]() {
            const Scenario s = load_scenario(opt->dir + "/scenario.resolved.yaml");
            const AnyWorld w = read_world_json(opt->dir + "/world.json");
            if (s.dim == 2) return explain_dim<2>(*opt, s, std::get<World2>(w));
            return explain_dim<3>(*opt, s, std::get<World3>(w));
          }};
}

}  // namespace ripsnav::cli
