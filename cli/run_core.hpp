// The mission part of `ripsnav run`, shared by the two executables that run missions: `ripsnav`
// (centralized and in-process decentralized planners) and `ripsnav-world` (the DDS mode's world,
// which links no planner). Each plugs its planner side in through a Mode (run_dim).
#pragma once
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "cli/commands.hpp"
#include "cli/dds_mode.hpp"
#include "cli/run_support.hpp"
#include "coordination/mission/certificate.hpp"
#include "coordination/mission/mission.hpp"
#include "coordination/mission/placement.hpp"
#include "coordination/mission/run_folder.hpp"
#include "coordination/mission/world_env.hpp"
#include "maps/input_error.hpp"
#include "maps/scenario.hpp"
#include "maps/world_json.hpp"
#include "cli/version.hpp"

namespace ripsnav::cli {

struct RunOptions {
  std::string scenario;
  std::optional<std::int64_t> robots;
  std::optional<std::uint64_t> seed, map_seed;
  std::optional<std::int64_t> max_steps;
  std::string heuristic;
  std::string out;
  bool no_certify = false;
  int trajectory_every = 1;  // RunMeta::trajectory_every
  std::string progress = "auto";
  bool quiet = false;
  bool render = false;
  std::string video;
  std::string mode;  // overrides the scenario's mode
  std::string latency = "uniform:0.1:1.0";
  double loss = 0.0, dup = 0.0;
  std::string consensus = "tree";  // decentralized: tree | flood
  DdsRunOptions dds;
};

// Adds the options of `run` to app (both executables accept the same command line).
void add_run_options(CLI::App* app, RunOptions& opt);
// The scenario of the options, with the overrides applied and the mode checked.
Scenario run_scenario(const RunOptions& opt);

// SIGINT during a mission: the mission ends `interrupted`.
std::atomic<bool>& run_interrupt();
extern "C" void on_run_sigint(int);

// The planner side of a run.
template <int D>
struct RunSide {
  std::string mode;     // summary.json "mode"
  std::string network;  // summary.json "network" ("" for none)
  // Before the mission, once the run folder exists (e.g. starts processes).
  std::function<void(const std::string& dir)> start;
  // The mission threw: an exit code when this side explains the error (one stderr line).
  std::function<std::optional<int>(std::exception_ptr, const std::string& dir)> failed;
  // After the mission: an error line (exit 1), or "".
  std::function<std::string()> finish;
};

// Progress on stderr (TTY only unless forced) and warnings (unless --quiet), forwarding
// everything to the run folder.
template <int D>
class ProgressSink final : public MissionSink<D> {
 public:
  ProgressSink(MissionSink<D>& inner, bool show, bool quiet)
      : inner_(inner), show_(show), quiet_(quiet), t0_(std::chrono::steady_clock::now()) {}
  void begin(std::span<const Vec<D>> p, std::span<const RobotState> state) override {
    inner_.begin(p, state);
  }
  void step(const StepPlan<D>& plan, const StepStats& st, std::span<const Vec<D>> pos,
            std::span<const RobotState> state) override {
    inner_.step(plan, st, pos, state);
    if (!show_) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(250)) return;
    last_ = now;
    const double secs = std::chrono::duration<double>(now - t0_).count();
    std::fprintf(stderr, "\rstep %d  %s  %d/%d near goal  %.1f steps/s   ", st.step,
                 to_string(plan.kind), st.near_goal, st.active, secs > 0 ? st.step / secs : 0.0);
  }
  void event(const std::string& e) override { inner_.event(e); }
  void warning(const std::string& w) override {
    if (!quiet_) std::fprintf(stderr, "%swarning: %s\n", show_ ? "\n" : "", w.c_str());
    inner_.warning(w);
  }
  void violation(int s, const CertifyResult<D>& v, std::span<const Vec<D>> b,
                 std::span<const Vec<D>> a) override {
    inner_.violation(s, v, b, a);
  }
  void finish(const MissionSummary& s) override {
    if (show_) std::fprintf(stderr, "\n");
    inner_.finish(s);
  }

 private:
  MissionSink<D>& inner_;
  bool show_, quiet_;
  std::chrono::steady_clock::time_point t0_, last_{};
};

// The scenario's events in the mission's terms. A fail id that can never name a robot (beyond
// the initial team plus every insertion before that step) is an input error; one that names a
// robot which may not exist (a refused insertion) is left to the mission, which ignores it with a
// warning.
template <int D>
std::vector<MissionEvent<D>> mission_events(const Scenario& s, std::int64_t initial) {
  std::vector<MissionEvent<D>> out;
  for (std::size_t i = 0; i < s.events.size(); ++i) {
    MissionEvent<D> m;
    if (const auto* f = std::get_if<FailEvent>(&s.events[i])) {
      m.kind = MissionEventKind::Fail;
      m.step = static_cast<int>(f->step);
      m.count = static_cast<int>(f->count);
      std::int64_t possible = initial;
      for (const auto& other : s.events)
        if (const auto* in = std::get_if<InsertEvent>(&other); in && in->step <= f->step)
          possible +=
              in->positions.empty() ? in->count : static_cast<std::int64_t>(in->positions.size());
      for (const std::int64_t id : f->robots) {
        if (id >= possible)
          throw scenario_error(s, "events[" + std::to_string(i) + "]",
                               "events[" + std::to_string(i) + "].fail.robots: robot " +
                                   std::to_string(id) + " does not exist at step " +
                                   std::to_string(f->step) + " (at most " +
                                   std::to_string(possible) + " robots, ids from 0)");
        m.robots.push_back(static_cast<int>(id));
      }
    } else if (const auto* in = std::get_if<InsertEvent>(&s.events[i])) {
      m.kind = MissionEventKind::Insert;
      m.step = static_cast<int>(in->step);
      m.count = static_cast<int>(in->count);
      for (const auto& p : in->positions) m.positions.push_back(to_vec<D>(p));
    } else {
      const auto& g = std::get<GoalEvent>(s.events[i]);
      m.kind = MissionEventKind::Goal;
      m.step = static_cast<int>(g.step);
      m.goal = to_vec<D>(g.position);
    }
    out.push_back(std::move(m));
  }
  return out;
}

// Runs the mission of a loaded scenario and writes its run folder. Mode supplies the planner side:
// `Mode::template side<D>(s, opt, team, def)` returns its RunSide<D>.
template <int D, class Mode>
int run_dim(const Scenario& s, const ScenarioWorld& sw, const RunOptions& opt, Mode& mode) {
  const auto& world = std::get<WorldOf<D>>(sw.world);
  const double R = s.radius, r = s.robots.radius;
  WorldEnvironment<D> env(world, r, R);
  RobotDef robot{r, s.robots.max_speed};
  std::vector<Vec<D>> pos;
  if (s.robots.count > 0) {
    PlacementDef pd;
    pd.count = static_cast<int>(s.robots.count);
    pd.density = s.robots.density;
    pd.seed = s.robots.seed;
    try {
      pos = place_robots<D>(pd, to_vec<D>(s.robots.start), R, robot, env);
    } catch (const PlacementError& e) {
      throw scenario_error(s, "robots.start", e.what());
    }
  } else {
    for (const auto& p : load_robot_positions(s)) pos.push_back(to_vec<D>(p));
  }
  MissionDef<D> def;
  def.planner.R = R;
  def.planner.delta = s.delta;
  def.planner.eta = s.planner.eta;
  def.planner.tail = s.planner.tail;
  def.planner.max_candidates = static_cast<int>(s.planner.max_candidates);
  def.robot = robot;
  def.goal = to_vec<D>(s.goal.position);
  def.events = mission_events<D>(s, static_cast<std::int64_t>(pos.size()));
  def.event_seed = s.robots.seed;
  // An auto goal region holds the team at its largest: the initial robots and every insertion.
  std::int64_t team_max = static_cast<std::int64_t>(pos.size());
  for (const auto& e : def.events)
    if (e.kind == MissionEventKind::Insert)
      team_max += e.positions.empty() ? e.count : static_cast<std::int64_t>(e.positions.size());
  def.goal_radius = goal_radius(s, team_max);
  def.max_steps = static_cast<int>(s.max_steps);
  def.certify = !opt.no_certify;
  RunSide<D> planner_side = mode.template side<D>(s, opt, static_cast<int>(pos.size()), def);

  const HeuristicFn<D> heuristic_for = [&env, &s, r](const Vec<D>& goal) {
    return s.heuristic == Heuristic::Geodesic ? make_geodesic<D>(env, goal, {}, r)
                                              : make_euclidean<D>(goal);
  };
  std::unique_ptr<GoalHeuristic<D>> h = heuristic_for(def.goal);
  const std::string dir = opt.out.empty() ? default_run_dir(s, opt.seed.value_or(s.robots.seed)) : opt.out;
  std::filesystem::create_directories(dir);
  write_resolved_scenario(dir + "/scenario.resolved.yaml", s);
  write_world_json(dir + "/world.json", world);
  if (!sw.warnings.empty() && !opt.quiet)
    for (const auto& w : sw.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());

  RunMeta meta;
  meta.scenario = scenario_name(s);
  meta.version = cli::version();
  meta.seed = s.robots.seed;
  meta.map_seed = s.map.seed;
  meta.R = R;
  meta.r = r;
  meta.delta = s.delta;
  meta.goal_radius = def.goal_radius;
  meta.goal = s.goal.position;
  meta.heuristic = to_string(s.heuristic);
  meta.mode = planner_side.mode;
  meta.network = planner_side.network;
  meta.trajectory_every = opt.trajectory_every;
  RunFolderSink<D> folder(dir, meta);
  const bool tty = isatty(STDERR_FILENO);
  const bool show = !opt.quiet && (opt.progress == "always" || (opt.progress == "auto" && tty));
  ProgressSink<D> sink(folder, show, opt.quiet);

  Certifier<D> cert(world, CertDef{R, r});
  const CertifyFn<D> certify = [&cert](int step, std::span<const Vec<D>> before,
                                       std::span<const Move<D>> moves,
                                       std::span<const Vec<D>> after, const TeamFlags& team) {
    CertifyResult<D> out;
    const CertificateResult res = cert.step(step, before, moves, after, team);
    if (!res.ok()) {
      out.ok = false;
      out.kind = to_string(res.violation.kind);
      out.robots = res.violation.robots;
      out.detail = res.violation.detail;
    }
    return out;
  };
  const CertificateResult initial = cert.configuration(0, pos);
  if (!initial.ok())
    throw scenario_error(s, "robots.positions",
                         std::string("the initial configuration violates the certificate: ") +
                             initial.violation.detail);

  run_interrupt().store(false);
  auto prev = std::signal(SIGINT, on_run_sigint);
  if (planner_side.start) planner_side.start(dir);
  MissionSummary sum;
  try {
    sum = run_mission<D>(def, env, *h, std::move(pos), certify, sink, &run_interrupt(), heuristic_for);
  } catch (...) {
    std::signal(SIGINT, prev);
    if (planner_side.failed)
      if (const std::optional<int> code = planner_side.failed(std::current_exception(), dir)) return *code;
    throw;
  }
  std::signal(SIGINT, prev);
  const std::string side_error = planner_side.finish ? planner_side.finish() : "";
  if (!opt.quiet)
    std::fprintf(stderr, "%s after %d steps, %d robots, mean distance to goal %.2f (goal radius %.2f)\n",
                 to_string(sum.status), sum.steps, sum.robots, sum.final_mean_distance, def.goal_radius);
  if (opt.render) render_run(dir, opt.video);
  write_stdout(dir + "\n");
  if (!side_error.empty()) {
    std::fprintf(stderr, "ripsnav: %s\n", side_error.c_str());
    return 1;
  }
  return sum.status == MissionStatus::Violation ? 1 : 0;
}

}  // namespace ripsnav::cli
