#include <CLI/CLI.hpp>

#include "cli/run_core.hpp"

namespace ripsnav::cli {

std::atomic<bool>& run_interrupt() {
  static std::atomic<bool> flag{false};
  return flag;
}
extern "C" void on_run_sigint(int) { run_interrupt().store(true); }

void add_run_options(CLI::App* app, RunOptions& o) {
  RunOptions* opt = &o;  // as the options bind in register_run
  app->add_option("scenario", opt->scenario, "Scenario YAML (default: built-in thesis-dense, 35 robots)");
  app->add_option("--robots", opt->robots, "Number of robots (overrides robots.count)");
  app->add_option("--seed", opt->seed, "Robot placement seed (robots.seed)");
  app->add_option("--map-seed", opt->map_seed, "Built-in map seed (map.seed)");
  app->add_option("--max-steps", opt->max_steps, "Step limit (max_steps)");
  app->add_option("--heuristic", opt->heuristic, "geodesic | euclidean")
      ->check(CLI::IsMember({"geodesic", "euclidean"}));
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
  if (opt.mode == "dds") require_dds("--mode");
  if (!opt.mode.empty())
    s.mode = opt.mode == "centralized" ? PlannerMode::Centralized : PlannerMode::Decentralized;
  if (s.mode == PlannerMode::Decentralized && s.planner.tail == TailRule::Naive)
    throw scenario_error(s, "planner.tail",
                         "tail: naive (the Fig. 4.4 counterexample) exists only in mode: centralized");
  return s;
}

}  // namespace ripsnav::cli
