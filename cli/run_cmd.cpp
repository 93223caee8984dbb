// ripsnav run: loads a scenario (or the built-in thesis-dense preset), places the team, runs the
// centralized mission with the certificate after every step, and writes the run folder.
#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <unistd.h>

#include "cli/commands.hpp"
#include "cli/dds_mode.hpp"
#include "maps/input_error.hpp"
#include "cli/run_support.hpp"
#include "coordination/certificate.hpp"
#include "coordination/decentralized.hpp"
#include "coordination/mission.hpp"
#include "coordination/placement.hpp"
#include "coordination/run_folder.hpp"
#include "coordination/world_env.hpp"
#include "maps/scenario.hpp"
#include "maps/world_json.hpp"

#ifdef RIPSNAV_HAS_DDS
#include "coordination/dds/dds_planner.hpp"
#endif

namespace ripsnav::cli {
namespace {

std::atomic<bool> g_interrupt{false};
extern "C" void on_sigint(int) { g_interrupt.store(true); }

struct RunOptions {
  std::string scenario;
  std::optional<std::int64_t> robots;
  std::optional<std::uint64_t> seed, map_seed;
  std::optional<std::int64_t> max_steps;
  std::string heuristic;
  std::string out;
  bool no_certify = false;
  std::string progress = "auto";
  bool quiet = false;
  bool render = false;
  std::string video;
  std::string mode;  // overrides the scenario's mode
  std::string latency = "uniform:0.1:1.0";
  double loss = 0.0, dup = 0.0;
  DdsRunOptions dds;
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

template <int D>
Vec<D> to_vec(const std::vector<double>& v) {
  Vec<D> p;
  for (int d = 0; d < D; ++d) p[d] = v[static_cast<std::size_t>(d)];
  return p;
}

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

// Starts the k agent processes of a team of n robots (generation g of the run: logs
// agent-<p>.log for the first team, agent-<p>-<g>.log after team changes).
void spawn_agents(const RunOptions& opt, const std::string& dir, int n, int k,
                  const std::string& partition, int g, AgentProcesses& agents) {
  for (int p = 0; p < k; ++p) {
    std::vector<std::string> a{"agent"};
    if (!opt.scenario.empty()) a.insert(a.end(), {"--scenario", opt.scenario});
    if (opt.robots) a.insert(a.end(), {"--robots", std::to_string(*opt.robots)});
    if (opt.seed) a.insert(a.end(), {"--seed", std::to_string(*opt.seed)});
    if (opt.map_seed) a.insert(a.end(), {"--map-seed", std::to_string(*opt.map_seed)});
    if (!opt.heuristic.empty()) a.insert(a.end(), {"--heuristic", opt.heuristic});
    if (!opt.dds.config.empty()) a.insert(a.end(), {"--dds-config", opt.dds.config});
    if (!opt.dds.inject_delay.empty()) a.insert(a.end(), {"--dds-inject-delay", opt.dds.inject_delay});
    std::string ids;
    for (const int i : robots_of_process(n, k, p)) ids += (ids.empty() ? "" : ",") + std::to_string(i);
    a.insert(a.end(), {"--id", ids, "--team", std::to_string(n), "--processes", std::to_string(k),
                       "--process-index", std::to_string(p), "--dds-domain",
                       std::to_string(opt.dds.domain), "--partition", partition, "--window-ms",
                       fmt_double(opt.dds.window_ms), "--dds-discovery", opt.dds.discovery,
                       "--parent-pid", std::to_string(getpid())});
    agents.start(a, dir + "/agent-" + std::to_string(p) + (g > 0 ? "-" + std::to_string(g) : "") + ".log");
  }
}

// Plugs the world side (DdsPlanner) into the mission; it starts the agent processes.
template <int D>
void start_dds_team(MissionDef<D>& def, const RunOptions& opt, const std::string& dir,
                    AgentProcesses& agents) {
  require_dds("--mode");
#ifdef RIPSNAV_HAS_DDS
  // Each planner (a new one after every team change) starts its own team of agent processes;
  // the previous team got QUIT from its planner and is reaped first.
  auto gen = std::make_shared<int>(0);
  const auto launch = [&agents, opt, dir, gen](int n, DdsRunDef& rd) {
    agents.retire(5000);
    const int g = (*gen)++;
    rd.processes = std::min(opt.dds.processes, n);
    // One partition per run and team: teams on the same domain never hear each other.
    rd.partition = "ripsnav-" + std::to_string(getpid()) + (g > 0 ? "-" + std::to_string(g) : "");
    spawn_agents(opt, dir, n, rd.processes, rd.partition, g, agents);
  };
  DdsRunDef rd;
  rd.domain_id = opt.dds.domain;
  rd.config_file = opt.dds.config;
  rd.processes = opt.dds.processes;
  rd.step_timeout_ms = opt.dds.step_timeout_s * 1000.0;
  for (int d = 0; d < D; ++d) rd.goal[static_cast<std::size_t>(d)] = def.goal[d];
  rd.launch = launch;
  // A child's death or SIGINT cancels the waiting step; the mission then ends `interrupted`.
  rd.abort = [&agents] {
    if (agents.poll()) {
      agents.mark_lost();
      g_interrupt.store(true);
    }
    return g_interrupt.load();
  };
  def.make_planner = [&def, rd](Environment<D>& e) -> std::unique_ptr<StepPlanner<D>> {
    return std::make_unique<DdsPlanner<D>>(def.planner, def.robot, e, rd);
  };
#else
  (void)def, (void)opt, (void)dir, (void)agents;
#endif
}

template <int D>
int run_dim(const Scenario& s, const ScenarioWorld& sw, const RunOptions& opt) {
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
  DecentralizedDef dd;
  const bool dds = opt.mode == "dds";
  const bool decentralized = s.mode == PlannerMode::Decentralized && !dds;
  const int team = static_cast<int>(pos.size());
  if (dds && (opt.dds.processes < 1 || opt.dds.processes > std::min(team, 49)))
    throw InputError("--processes", "expected an integer in 1.." + std::to_string(std::min(team, 49)) +
                                        " (at most one process per robot), got " +
                                        std::to_string(opt.dds.processes));
  if (decentralized) {
    dd.net.latency = parse_latency(opt.latency, "--latency");
    dd.net.loss = opt.loss;
    dd.net.dup = opt.dup;
    dd.net.seed = s.robots.seed;
    def.make_planner = [&def, dd](Environment<D>& e) -> std::unique_ptr<StepPlanner<D>> {
      return std::make_unique<DecentralizedPlanner<D>>(def.planner, def.robot, e, dd);
    };
  }

  if (!dds && !decentralized)
    def.make_planner = [&def](Environment<D>& e) -> std::unique_ptr<StepPlanner<D>> {
      return std::make_unique<Planner<D>>(def.planner, def.robot, e);
    };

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
  meta.version = RIPSNAV_VERSION;
  meta.seed = s.robots.seed;
  meta.map_seed = s.map.seed;
  meta.R = R;
  meta.r = r;
  meta.delta = s.delta;
  meta.goal_radius = def.goal_radius;
  meta.goal = s.goal.position;
  meta.heuristic = to_string(s.heuristic);
  meta.mode = dds ? "dds" : to_string(s.mode);
  if (dds)
    meta.network = "dds domain " + std::to_string(opt.dds.domain) + " processes " +
                   std::to_string(opt.dds.processes) + " window " + fmt_double(opt.dds.window_ms) + " ms";
  if (decentralized)
    meta.network = "latency " + to_string(dd.net.latency) + " loss " + fmt_double(dd.net.loss) +
                   " dup " + fmt_double(dd.net.dup);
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

  g_interrupt.store(false);
  auto prev = std::signal(SIGINT, on_sigint);
  // DDS mode: this process is the world; the agents run in children, stopped and reaped on
  // every path (AgentProcesses' destructor kills what is left).
  AgentProcesses agents;
  if (dds) start_dds_team<D>(def, opt, dir, agents);
  MissionSummary sum;
  try {
    sum = run_mission<D>(def, env, *h, std::move(pos), certify, sink, &g_interrupt, heuristic_for);
  } catch (...) {
    std::signal(SIGINT, prev);
#ifdef RIPSNAV_HAS_DDS
    // The team never came up: say which child failed (its log has its own error line).
    try {
      throw;
    } catch (const DdsStartError& e) {
      agents.poll();
      const std::string who = agents.died().empty() ? "" : " (" + agents.died() + "; see its log in " + dir + ")";
      std::fprintf(stderr, "ripsnav: DDS team: %s%s\n", e.what(), who.c_str());
      return 1;
    }
#endif
    throw;
  }
  std::signal(SIGINT, prev);
  std::string child_error;
  if (dds) {
    // Only a death the mission noticed: after the last step the agents exit on our QUIT.
    if (agents.lost()) child_error = agents.died();
    agents.stop(5000);
  }
  if (!opt.quiet)
    std::fprintf(stderr, "%s after %d steps, %d robots, mean distance to goal %.2f (goal radius %.2f)\n",
                 to_string(sum.status), sum.steps, sum.robots, sum.final_mean_distance, def.goal_radius);
  if (opt.render) render_run(dir, opt.video);
  write_stdout(dir + "\n");
  if (!child_error.empty()) {
    std::fprintf(stderr, "ripsnav: %s during the mission; its step was cancelled\n", child_error.c_str());
    return 1;
  }
  return sum.status == MissionStatus::Violation ? 1 : 0;
}

}  // namespace

Command register_run(CLI::App& parent) {
  auto opt = std::make_shared<RunOptions>();
  CLI::App* app = parent.add_subcommand("run", "Run a mission and write its run folder");
  app->add_option("scenario", opt->scenario, "Scenario YAML (default: built-in thesis-dense, 35 robots)");
  app->add_option("--robots", opt->robots, "Number of robots (overrides robots.count)");
  app->add_option("--seed", opt->seed, "Robot placement seed (robots.seed)");
  app->add_option("--map-seed", opt->map_seed, "Built-in map seed (map.seed)");
  app->add_option("--max-steps", opt->max_steps, "Step limit (max_steps)");
  app->add_option("--heuristic", opt->heuristic, "geodesic | euclidean")
      ->check(CLI::IsMember({"geodesic", "euclidean"}));
  app->add_option("--out", opt->out, "Run folder (default runs/<scenario>-s<seed>-<UTC time>/)");
  app->add_flag("--no-certify", opt->no_certify, "Skip the per-step certificate (benchmarks)");
  app->add_option("--progress", opt->progress, "auto | always | never")
      ->check(CLI::IsMember({"auto", "always", "never"}));
  app->add_flag("--quiet", opt->quiet, "Print only the run folder");
  app->add_flag("--render", opt->render, "Render the run's frames after the mission");
  app->add_option("--video", opt->video, "With --render: also encode FILE.mp4 or FILE.gif");
  app->add_option("--mode", opt->mode,
                  "centralized | decentralized | dds (overrides the scenario's mode; dds: agent "
                  "processes over Cyclone DDS)")
      ->check(CLI::IsMember({"centralized", "decentralized", "dds"}));
  app->add_option("--processes", opt->dds.processes, "DDS: agent processes (robots round-robin)")
      ->capture_default_str();
  app->add_option("--dds-domain", opt->dds.domain, "DDS: domain id")->check(CLI::Range(0, 230))
      ->capture_default_str();
  app->add_option("--dds-config", opt->dds.config,
                  "DDS: Cyclone XML config (default: built-in, loopback only)");
  app->add_option("--window-ms", opt->dds.window_ms, "DDS: agents' discovery window in wall ms")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app->add_option("--step-timeout", opt->dds.step_timeout_s,
                  "DDS: seconds without a decision before a step is cancelled")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app->add_option("--dds-inject-delay", opt->dds.inject_delay,
                  "DDS: extra random delay per message in the agent processes, wall ms "
                  "(const:MS | uniform:LO:HI | exp:MEAN; seeded)");
  app->add_option("--dds-discovery", opt->dds.discovery,
                  "DDS: wait (the window closes once every robot in range was heard) | window "
                  "(wall time only: a late HELLO refuses the step)")
      ->check(CLI::IsMember({"wait", "window"}))->capture_default_str();
  app->add_option("--latency", opt->latency,
                  "Decentralized: message latency in simulated ms, const:MS | uniform:LO:HI | exp:MEAN")
      ->capture_default_str();
  app->add_option("--loss", opt->loss, "Decentralized: probability that a message copy is lost")
      ->check(CLI::Range(0.0, 1.0));
  app->add_option("--dup", opt->dup, "Decentralized: probability that a message copy arrives twice")
      ->check(CLI::Range(0.0, 1.0));
  return {app, [opt]() {
            Scenario s = opt->scenario.empty() ? default_scenario() : load_scenario(opt->scenario);
            apply_overrides(s, opt->robots, opt->seed, opt->map_seed, opt->max_steps, opt->heuristic);
            if (opt->mode == "dds") require_dds("--mode");
            if (!opt->dds.inject_delay.empty()) parse_latency(opt->dds.inject_delay, "--dds-inject-delay");
            if (!opt->mode.empty())
              s.mode = opt->mode == "centralized" ? PlannerMode::Centralized : PlannerMode::Decentralized;
            if (s.mode == PlannerMode::Decentralized && s.planner.tail == TailRule::Naive)
              throw scenario_error(s, "planner.tail",
                                   "tail: naive (the Fig. 4.4 counterexample) exists only in mode: centralized");

            const ScenarioWorld sw = load_world(s);
            check_against_world(s, sw);
            return s.dim == 2 ? run_dim<2>(s, sw, *opt) : run_dim<3>(s, sw, *opt);
          }};
}

}  // namespace ripsnav::cli
