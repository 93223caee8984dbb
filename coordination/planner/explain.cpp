#include "coordination/planner/explain.hpp"

#include <algorithm>
#include <cmath>
#include <array>
#include <map>
#include <span>
#include <sstream>
#include <variant>

#include "coordination/mission/run_folder.hpp"  // fmt_double
#include "coordination/mission/run_io.hpp"
#include "coordination/mission/schedule.hpp"
#include "coordination/mission/session.hpp"
#include "coordination/mission/world_env.hpp"
#include "coordination/planner/planner.hpp"
#include "maps/input_error.hpp"
#include "maps/scenario.hpp"
#include "maps/world_json.hpp"

namespace ripsnav {
namespace {

std::string ids(const std::array<int, 3>& s) {
  std::string out;
  for (const int v : s)
    if (v >= 0) out += (out.empty() ? "" : ",") + std::to_string(v);
  return "{" + out + "}";
}

// The first `limit` examined candidates of push `push` (the recorded cap entries left out).
template <int D>
void print_candidates(std::ostringstream& out, const StepPlan<D>& plan, int push, int limit) {
  out << "#  kind          key                    simplex       side sample node -> outcome\n";
  int shown = 0;
  for (const auto& rec : plan.records) {
    if (rec.push != push || rec.reason == Reject::CapReached) continue;
    if (shown++ >= limit) break;
    char line[160];
    std::snprintf(line, sizeof line, "%-3d%-14s%-23s", shown, to_string(rec.kind),
                  fmt_double(rec.key.key).c_str());
    out << line << ids(rec.key.simplex) << " " << int(rec.key.side) << " " << rec.key.sample << " "
        << text_point<D>(rec.p) << " -> " << to_string(rec.reason) << "\n";
  }
}

// The point of segment a-b nearest an obstacle or the bounds, by sampling clearance() (a report:
// the verdict that the capsule is not clear came from the exact swept_clear test).
template <int D>
std::pair<Vec<D>, double> grazing_point(const Environment<D>& env, const Vec<D>& a, const Vec<D>& b,
                                        double r) {
  const double len = (b - a).norm();
  const int n = std::max(8, static_cast<int>(std::ceil(len / (r / 16))));
  Vec<D> best = a;
  double dmin = env.clearance(a);
  for (int i = 1; i <= n; ++i) {
    const Vec<D> p = a + (static_cast<double>(i) / n) * (b - a);
    const double d = env.clearance(p);
    if (d < dmin) dmin = d, best = p;
  }
  return {best, dmin};
}

// Why the motion-clear graph is split: for every component but the largest (up to `limit`), its
// robots and the sight lines that join it to other components, each with the place where its
// capsule passes closer than r to an obstacle.
template <int D>
void print_stranded(std::ostringstream& out, const StepPlan<D>& plan, std::span<const Vec<D>> pos,
                    const Environment<D>& env, double r, int limit) {
  const std::vector<int>& label = plan.motion_label;
  const auto& size = plan.component_size;
  // The largest component (lowest label on ties) is the team; the others are stranded.
  const int team = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
  int shown = 0;
  for (int c = 0; c < static_cast<int>(size.size()) && shown < limit; ++c) {
    if (c == team) continue;
    ++shown;
    std::vector<int> members;
    for (int v = 0; v < static_cast<int>(label.size()); ++v)
      if (label[static_cast<std::size_t>(v)] == c) members.push_back(v);
    out << "stranded: robot" << (members.size() > 1 ? "s" : "");
    for (std::size_t k = 0; k < std::min<std::size_t>(members.size(), 8); ++k) out << " " << members[k];
    if (members.size() > 8) out << " ... (" << members.size() << " robots)";
    int lines = 0;
    for (const auto& e : plan.split_edges) {
      const bool in_a = label[static_cast<std::size_t>(e[0])] == c;
      if (!in_a && label[static_cast<std::size_t>(e[1])] != c) continue;
      const int u = in_a ? e[0] : e[1], v = in_a ? e[1] : e[0];
      if (lines++ >= 4) continue;
      const auto [p, d] = grazing_point<D>(env, pos[static_cast<std::size_t>(u)], pos[static_cast<std::size_t>(v)], r);
      char buf[96];
      std::snprintf(buf, sizeof buf, d < r ? "(clearance %.3g < r = %.3g)" : "(clearance about r = %.3g)",
                    d < r ? d : r, r);
      const char* verb = members.size() > 1 ? " are reachable only along" : " is reachable only along";
      out << (lines == 1 ? verb : ",") << " the line " << u << "-" << v
          << ", which grazes an obstacle at " << text_point<D>(p) << " " << buf;
    }
    if (lines > 4) out << " and " << lines - 4 << " more such lines";
    if (lines == 0) out << " sees no robot of another motion-clear component";
    out << "\n";
  }
}

// The chosen pushes and every move in execution order (pushes after the first are numbered as
// in paths.csv, from 0).
template <int D>
void print_result(std::ostringstream& out, const StepPlan<D>& plan) {
  if (plan.retried) out << "retry pass: kinds stopped at the candidate cap were searched again\n";
  if (plan.passage) out << "passage pass: each robot's geodesic descent path within R - delta\n";
  if (plan.status == PlanStatus::FixedPoint) {
    out << "result: fixed point (no candidate of any kind yields a tail): the mission terminates\n";
    return;
  }
  const auto push_line = [&](FrontierKind kind, const Vec<D>& f, const std::vector<int>& simplex,
                             int tail) {
    out << to_string(kind) << " frontier " << text_point<D>(f) << " of simplex";
    for (const int v : simplex) out << " " << v;
    out << ", tail " << tail;
  };
  out << "result: ";
  push_line(plan.kind, plan.frontier, plan.simplex, plan.tail);
  out << (plan.bridge ? " (bridge: joins motion-clear components, no progress test)" : "")
      << ", path (tail -> head):";
  for (const int v : plan.path) out << " " << v;
  out << "\n";
  for (std::size_t j = 0; j < plan.later.size(); ++j) {
    const PushPlan<D>& p = plan.later[j];
    out << "push " << j + 1 << ": ";
    push_line(p.kind, p.frontier, p.simplex, p.tail);
    out << ", path (tail -> head):";
    for (const int v : p.path) out << " " << v;
    out << "\n";
  }
  // The step's schedule, from the same rule the mission uses (coordination/mission/schedule.hpp).
  out << "moves in execution order, with their schedule (seconds from the step's start):\n";
  double makespan = 0;
  for (std::size_t k = 0; k < plan.moves.size(); ++k) {
    const Move<D>& mv = plan.moves[k];
    if (k > 0 && mv.push != plan.moves[k - 1].push) out << "  push " << mv.push << ":\n";
    out << "  robot " << mv.robot << " " << text_point<D>(mv.from) << " -> " << text_point<D>(mv.to)
        << "  [" << fmt_double(mv.t_start) << ", " << fmt_double(mv.t_end) << "]\n";
    makespan = std::max(makespan, mv.t_end);
  }
  out << "schedule length " << fmt_double(makespan) << " s\n";
}

template <int D>
std::string explain_dim(const std::string& dir, int step, int limit, const Scenario& s,
                        const WorldOf<D>& world) {
  const auto traj = read_trajectory<D>(dir + "/trajectory.csv");
  // The step after the last recorded one is the one that ended the mission (e.g. a fixed point).
  if (step < 1 || step > static_cast<int>(traj.size()))
    throw InputError("--step", 0, 0,
                     "expected a step in 1.." + std::to_string(static_cast<int>(traj.size())) +
                         " (steps recorded in " + dir + "/trajectory.csv)");
  // Re-planning replays no scenario events (failed bodies, inserted robots, a moved goal) yet.
  std::int64_t first_event = s.max_steps + 1;
  for (const auto& ev : s.events)
    first_event = std::min(first_event, std::visit([](const auto& e) { return e.step; }, ev));
  if (first_event <= step)
    throw InputError("--step", 0, 0,
                     "expected a step before the first scenario event (step " +
                         std::to_string(first_event) + "): explain does not replay events yet");
  const std::vector<Vec<D>>& pos = traj[static_cast<std::size_t>(step - 1)].positions;
  WorldEnvironment<D> env(world, s.robots.radius, s.radius);
  auto h = scenario_heuristic<D>(s, env, scenario_point<D>(s.goal.position));
  Planner<D> planner(planner_def(s), RobotDef{s.robots.radius, s.robots.max_speed}, env);
  planner.set_heuristic(h.get());
  StepPlan<D> plan = planner.plan(pos, true);
  // The times `ripsnav run` gives the plan's moves (planner.motion).
  Scheduler<D>().set_times(pos, plan.moves, s.robots.radius, s.robots.max_speed,
                           s.planner.motion == MotionMode::Concurrent);

  std::ostringstream out;
  out << "step " << step << ": planned on the positions after step " << step - 1 << ", "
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
  out << "\n";
  // Later pushes are planned on the positions the earlier ones leave, from unmoved robots only
  // (README, "Several pushes per step"); their candidates follow, one table per push.
  const int tables = plan.records.empty() ? 1 : plan.records.back().push + 1;
  for (int j = 0; j < tables; ++j) {
    if (j > 0) out << "push " << j << " (planned on the positions after push " << j - 1 << "):\n";
    print_candidates<D>(out, plan, j, limit);
  }
  print_result<D>(out, plan);
  if (plan.motion_components > 1) print_stranded<D>(out, plan, pos, env, s.robots.radius, 8);
  return out.str();
}

}  // namespace

std::string explain_step(const std::string& dir, int step, int limit) {
  const Scenario s = load_scenario(dir + "/scenario.resolved.yaml");
  const AnyWorld w = read_world_json(dir + "/world.json");
  if (s.dim == 2) return explain_dim<2>(dir, step, limit, s, std::get<World2>(w));
  return explain_dim<3>(dir, step, limit, s, std::get<World3>(w));
}

}  // namespace ripsnav
