#include "cli/run_core.hpp"

#include <CLI/CLI.hpp>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>

#include "cli/commands.hpp"
#include "cli/run_support.hpp"
#include "cli/version.hpp"
#include "maps/input_error.hpp"

namespace ripsnav::cli {

std::atomic<bool>& run_interrupt() {
  static std::atomic<bool> flag{false};
  return flag;
}

namespace {

extern "C" void on_run_sigint(int) { run_interrupt().store(true); }

bool show_progress(const RunOptions& opt) {
  return !opt.quiet && (opt.progress == "always" || (opt.progress == "auto" && isatty(STDERR_FILENO)));
}

// The progress line on stderr, at most four times a second.
class Progress {
 public:
  explicit Progress(bool show) : show_(show), t0_(std::chrono::steady_clock::now()) {}
  void step(const StepResult& r) {
    if (!show_ || !r.recorded) return;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ < std::chrono::milliseconds(250)) return;
    last_ = now;
    const double secs = std::chrono::duration<double>(now - t0_).count();
    std::fprintf(stderr, "\rstep %d  %s  %d/%d near goal  %.1f steps/s   ", r.step, to_string(r.kind),
                 r.stats.near_goal, r.stats.active, secs > 0 ? r.step / secs : 0.0);
  }
  void end() const {
    if (show_) std::fprintf(stderr, "\n");
  }

 private:
  bool show_;
  std::chrono::steady_clock::time_point t0_, last_{};
};

}  // namespace

std::string run_dir(const RunOptions& opt, const Scenario& s) {
  return opt.out.empty() ? default_run_dir(s, opt.seed.value_or(s.robots.seed)) : opt.out;
}

SessionOptions session_options(const RunOptions& opt, const Scenario& s) {
  SessionOptions o;
  o.out = run_dir(opt, s);
  o.certify = !opt.no_certify;
  o.trajectory_every = opt.trajectory_every;
  o.version = cli::version();
  o.interrupt = &run_interrupt();
  if (!opt.quiet) {
    const bool show = show_progress(opt);
    o.on_warning = [show](const std::string& w) {
      std::fprintf(stderr, "%swarning: %s\n", show ? "\n" : "", w.c_str());
    };
  }
  return o;
}

int drive_session(Session& session, const RunOptions& opt, const RunHooks& hooks) {
  run_interrupt().store(false);
  auto prev = std::signal(SIGINT, on_run_sigint);
  Progress progress(show_progress(opt));
  if (hooks.start) hooks.start();
  MissionSummary sum;
  try {
    while (!session.done()) progress.step(session.step());
    progress.end();
    sum = session.finish();
  } catch (...) {
    std::signal(SIGINT, prev);
    if (hooks.failed)
      if (const std::optional<int> code = hooks.failed(std::current_exception())) return *code;
    throw;
  }
  std::signal(SIGINT, prev);
  const std::string side_error = hooks.finish ? hooks.finish() : "";
  if (!opt.quiet)
    std::fprintf(stderr, "%s after %d steps, %d robots, mean %s distance to goal %.2f (goal radius %.2f)\n",
                 to_string(sum.status), sum.steps, sum.robots,
                 sum.goal_region == GoalRegion::Geodesic ? "geodesic" : "straight",
                 sum.final_mean_goal_distance, session.goal_radius());
  if (opt.render) render_run(session.dir(), opt.video);
  write_stdout(session.dir() + "\n");
  if (!side_error.empty()) {
    std::fprintf(stderr, "ripsnav: %s\n", side_error.c_str());
    return 1;
  }
  return sum.status == MissionStatus::Violation ? 1 : 0;
}

void add_run_options(CLI::App* app, RunOptions& o) {
  RunOptions* opt = &o;  // as the options bind in register_run
  app->add_option("scenario", opt->scenario, "Scenario YAML (default: built-in thesis-dense, 35 robots)");
  app->add_option("--robots", opt->robots, "Number of robots (overrides robots.count)");
  app->add_option("--seed", opt->seed, "Robot placement seed (robots.seed)");
  app->add_option("--map-seed", opt->map_seed, "Built-in map seed (map.seed)");
  app->add_option("--max-steps", opt->max_steps, "Step limit (max_steps)");
  app->add_option("--heuristic", opt->heuristic, "geodesic | euclidean")
      ->check(CLI::IsMember({"geodesic", "euclidean"}));
  app->add_option("--pushes", opt->pushes, "Pushes per step, auto | N (planner.pushes)");
  app->add_option("--motion", opt->motion, "concurrent | sequential (planner.motion)")
      ->check(CLI::IsMember({"concurrent", "sequential"}));
  app->add_option("--out", opt->out, "Run folder (default runs/<scenario>-s<seed>-<UTC time>/)");
  app->add_flag("--no-certify", opt->no_certify, "Skip the per-step certificate (benchmarks)");
  app->add_option("--trajectory-every", opt->trajectory_every,
                  "Write step 0, every K-th step and the last one to trajectory.csv (0: first and "
                  "last only; `check` and `render` need 1)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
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
  app->add_option("--consensus", opt->consensus,
                  "Decentralized: frontier agreement by tree convergecast, or by the thesis's flooding")
      ->check(CLI::IsMember({"tree", "flood"}))->capture_default_str();
}

Scenario run_scenario(const RunOptions& opt) {
  Scenario s = opt.scenario.empty() ? default_scenario() : load_scenario(opt.scenario);
  apply_overrides(s, opt.robots, opt.seed, opt.map_seed, opt.max_steps, opt.heuristic);
  apply_planner_overrides(s, opt.pushes, opt.motion);
  if (opt.mode == "dds") require_dds("--mode");
  if (!opt.mode.empty())
    s.mode = opt.mode == "centralized" ? PlannerMode::Centralized : PlannerMode::Decentralized;
  check_mode(s);
  return s;
}

}  // namespace ripsnav::cli
