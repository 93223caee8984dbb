// ripsnav agent: one process of a DDS team (see cli/dds_mode.hpp); the world starts it
// (cli/dds_children.cpp).
#include "cli/dds_mode.hpp"

#include <CLI/CLI.hpp>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <thread>

#include "cli/bench_support.hpp"
#include "cli/commands.hpp"
#include "cli/run_support.hpp"
#include "maps/input_error.hpp"

#ifdef RIPSNAV_HAS_DDS
#include "coordination/dds/dds_agent_host.hpp"
#include "coordination/dds/dds_transport.hpp"
#include "coordination/decentralized/sim_network.hpp"
#endif

namespace ripsnav::cli {

// ---- ripsnav agent ---------------------------------------------------------------------------

namespace {

std::atomic<bool> g_agent_stop{false};
extern "C" void on_agent_signal(int) { g_agent_stop.store(true); }

struct AgentOptions {
  std::string scenario;
  std::string ids;
  std::optional<std::int64_t> robots;
  std::optional<std::uint64_t> seed, map_seed;
  std::string heuristic;
  int processes = 1, process_index = 0, domain = 0;
  std::string partition = "ripsnav";
  std::string config;
  double window_ms = 100.0;
  std::int64_t parent_pid = 0;
  std::optional<std::int64_t> team;  // robots of the team (events change it); default: the scenario's
  std::string inject_delay;           // e.g. uniform:0:2 (wall ms)
  std::string discovery = "wait";
};

#ifdef RIPSNAV_HAS_DDS
// The host's options of this command line (the scenario supplies the rest).
AgentHostDef host_def(const AgentOptions& opt, int team, const std::vector<int>& ids) {
  AgentHostDef def;
  def.domain_id = opt.domain;
  def.partition = opt.partition;
  def.config_file = opt.config;
  def.processes = opt.processes;
  def.process_index = opt.process_index;
  def.team = team;
  def.robots = ids;
  def.agent.latency_bound_ms = opt.window_ms;
  def.agent.hello_repeats = 1;  // the topic is reliable
  def.wait_for_hellos = opt.discovery == "wait";
  if (!opt.inject_delay.empty()) def.inject_delay = parse_latency(opt.inject_delay, "--dds-inject-delay");
  const pid_t parent = static_cast<pid_t>(opt.parent_pid);
  def.stop = [parent] { return g_agent_stop.load() || (parent > 0 && getppid() != parent); };
  return def;
}
#endif

int run_agent(const AgentOptions& opt) {
  require_dds("agent");
#ifdef RIPSNAV_HAS_DDS
  if (opt.parent_pid > 0) {
    // Started by `ripsnav run`: die with it (no orphan even if it is SIGKILLed).
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != static_cast<pid_t>(opt.parent_pid)) return 1;  // it died before prctl
  }
  Scenario s = opt.scenario.empty() ? default_scenario() : load_scenario(opt.scenario);
  apply_overrides(s, opt.robots, opt.seed, opt.map_seed, std::nullopt, opt.heuristic);
  const int team = opt.team ? static_cast<int>(*opt.team)
                   : s.robots.count > 0 ? static_cast<int>(s.robots.count)
                                        : static_cast<int>(load_robot_positions(s).size());
  if (team < 1) throw InputError("--team", "expected a positive number of robots");
  bench::check_range("--processes", opt.processes, 1, 49);
  bench::check_range("--process-index", opt.process_index, 0, opt.processes - 1);
  bench::check_range("--dds-domain", opt.domain, 0, 230);
  if (!(opt.window_ms > 0)) throw InputError("--window-ms", "expected a positive number of ms");
  std::vector<int> ids;
  for (const std::int64_t i : bench::parse_int_list("--id", opt.ids, 0, team - 1))
    ids.push_back(static_cast<int>(i));
  std::sort(ids.begin(), ids.end());
  const AgentHostDef def = host_def(opt, team, ids);
  g_agent_stop.store(false);
  // Under `ripsnav run` a terminal's Ctrl-C reaches the whole process group: the world stops
  // the team (QUIT), so that the run ends `interrupted` rather than with "an agent died".
  std::signal(SIGINT, opt.parent_pid > 0 ? SIG_IGN : on_agent_signal);
  std::signal(SIGTERM, on_agent_signal);
  return run_scenario_agents(s, def) == HostExit::Quit ? 0 : bench::kExitInterrupted;
#else
  return 2;
#endif
}

}  // namespace

Command register_agent(CLI::App& parent) {
  auto opt = std::make_shared<AgentOptions>();
  CLI::App* app = parent.add_subcommand(
      "agent", "Run robots' agents of a DDS team as one process (started by run --mode dds)");
  app->add_option("--scenario", opt->scenario, "Scenario YAML (default: built-in thesis-dense)");
  app->add_option("--id", opt->ids, "Robot ids hosted by this process, e.g. 0 or 0,2,4")->required();
  app->add_option("--robots", opt->robots, "Number of robots (overrides robots.count)");
  app->add_option("--seed", opt->seed, "Robot placement seed (robots.seed)");
  app->add_option("--map-seed", opt->map_seed, "Built-in map seed (map.seed)");
  app->add_option("--heuristic", opt->heuristic, "geodesic | euclidean")
      ->check(CLI::IsMember({"geodesic", "euclidean"}));
  app->add_option("--processes", opt->processes, "Agent processes of the team")->capture_default_str();
  app->add_option("--process-index", opt->process_index, "This process's index, 0 .. processes-1")
      ->capture_default_str();
  app->add_option("--dds-domain", opt->domain, "DDS domain id (0 .. 230)")->capture_default_str();
  app->add_option("--partition", opt->partition, "DDS partition of the team")->capture_default_str();
  app->add_option("--dds-config", opt->config, "Cyclone DDS XML config (default: built-in loopback-only)");
  app->add_option("--window-ms", opt->window_ms, "Discovery window in wall ms")->capture_default_str();
  app->add_option("--parent-pid", opt->parent_pid, "Exit when this parent process is gone");
  app->add_option("--team", opt->team, "Robots of the team, ids 0..N-1 (default: the scenario's)");
  app->add_option("--dds-inject-delay", opt->inject_delay,
                  "Extra random delay per received message in wall ms: const:MS | uniform:LO:HI | exp:MEAN");
  app->add_option("--dds-discovery", opt->discovery,
                  "wait: the window closes once every robot in range was heard; window: wall time only")
      ->check(CLI::IsMember({"wait", "window"}))->capture_default_str();
  return {app, [opt]() { return run_agent(*opt); }};
}

}  // namespace ripsnav::cli
