// ripsnav-world: the world process of `ripsnav run --mode dds` (started by it, same options). It
// owns the physics and the run folder and runs the mission with DdsPlanner, whose agents live in
// `ripsnav agent` processes that it starts. It links no Planner and no Agent
// (ripsnav::mission and ripsnav::dds_world only; tests/cli/dds_run_cli_test.cpp checks the symbols).
#include <CLI/CLI.hpp>
#include <signal.h>
#include <csignal>
#include <sys/prctl.h>
#include <unistd.h>

#include <memory>

#include "cli/cli_main.hpp"
#include "cli/dds_mode.hpp"
#include "cli/run_core.hpp"
#include "coordination/dds/dds_planner.hpp"
#include "coordination/mission/run_folder.hpp"  // fmt_double
#include "maps/input_error.hpp"

namespace ripsnav::cli {
namespace {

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

// The planner side of the world: DdsPlanner, and the agent processes it needs. They are stopped
// and reaped on every path (AgentProcesses' destructor kills what is left).
struct DdsWorldMode {
  AgentProcesses agents;
  int generation = 0;

  template <int D>
  PlannerFactory<D> factory(const DdsRunDef& rd) {
    return [rd](const PlannerDef& pd, const RobotDef& r, Environment<D>& e) -> std::unique_ptr<StepPlanner<D>> {
      return std::make_unique<DdsPlanner<D>>(pd, r, e, rd);
    };
  }

  PlannerSource source(const Scenario& s, const RunOptions& opt, const std::string& dir) {
    PlannerSource out;
    out.mode = "dds";
    out.max_pushes = 1;  // until the agents plan several pushes per epoch
    out.network = "dds domain " + std::to_string(opt.dds.domain) + " processes " +
                  std::to_string(opt.dds.processes) + " window " + fmt_double(opt.dds.window_ms) + " ms";
    out.validate = [opt](int team) {
      if (opt.dds.processes < 1 || opt.dds.processes > std::min(team, 49))
        throw InputError("--processes", "expected an integer in 1.." + std::to_string(std::min(team, 49)) +
                                            " (at most one process per robot), got " +
                                            std::to_string(opt.dds.processes));
    };
    DdsRunDef rd;
    rd.domain_id = opt.dds.domain;
    rd.config_file = opt.dds.config;
    rd.processes = opt.dds.processes;
    rd.step_timeout_ms = opt.dds.step_timeout_s * 1000.0;
    for (int d = 0; d < s.dim; ++d) rd.goal[static_cast<std::size_t>(d)] = s.goal.position[static_cast<std::size_t>(d)];
    // Each planner (a new one after every team change) starts its own team of agent
    // processes; the previous team got QUIT from its planner and is reaped first.
    rd.launch = [this, opt, dir](int n, DdsRunDef& r) {
      agents.retire(5000);
      const int g = generation++;
      r.processes = std::min(opt.dds.processes, n);
      // One partition per run and team: teams on the same domain never hear each other.
      r.partition = "ripsnav-" + std::to_string(getpid()) + (g > 0 ? "-" + std::to_string(g) : "");
      spawn_agents(opt, dir, n, r.processes, r.partition, g, agents);
    };
    // A child's death or SIGINT cancels the waiting step; the mission then ends `interrupted`.
    rd.abort = [this] {
      if (agents.poll()) {
        agents.mark_lost();
        run_interrupt().store(true);
      }
      return run_interrupt().load();
    };
    out.make2 = factory<2>(rd);
    out.make3 = factory<3>(rd);
    return out;
  }

  RunHooks hooks(const std::string& dir) {
    RunHooks h;
    // The team never came up: say which child failed (its log has its own error line).
    h.failed = [this, dir](std::exception_ptr e) -> std::optional<int> {
      try {
        std::rethrow_exception(e);
      } catch (const DdsStartError& err) {
        agents.poll();
        const std::string who =
            agents.died().empty() ? "" : " (" + agents.died() + "; see its log in " + dir + ")";
        std::fprintf(stderr, "ripsnav: DDS team: %s%s\n", err.what(), who.c_str());
        return 1;
      } catch (...) {
        return std::nullopt;
      }
    };
    h.finish = [this]() {
      // Only a death the mission noticed: after the last step the agents exit on our QUIT.
      const std::string error = agents.lost() ? agents.died() + " during the mission; its step was cancelled" : "";
      agents.stop(5000);
      return error;
    };
    return h;
  }
};

struct WorldOptions {
  RunOptions run;
  std::int64_t parent_pid = 0;
};

Command register_world_run(CLI::App& parent) {
  auto opt = std::make_shared<WorldOptions>();
  CLI::App* app = parent.add_subcommand("run", "The world process of run --mode dds (started by ripsnav run)");
  add_run_options(app, opt->run);
  app->add_option("--parent-pid", opt->parent_pid, "Exit when this parent process is gone");
  return {app, [opt]() {
            if (opt->parent_pid > 0) {
              // Started by `ripsnav run`: die with it (the agents die with us in turn).
              prctl(PR_SET_PDEATHSIG, SIGKILL);
              if (getppid() != static_cast<pid_t>(opt->parent_pid)) return 1;
              // A terminal's Ctrl-C reaches us twice, from the group and forwarded by `ripsnav
              // run`. The mission acts on the first; a late second must not kill us after it.
              std::signal(SIGINT, SIG_IGN);
            }
            RunOptions run = opt->run;
            run.mode = "dds";
            run.render = false;  // ripsnav run renders once the world is done
            const Scenario s = run_scenario(run);
            DdsWorldMode mode;
            const SessionOptions so = session_options(run, s);
            Session session(s, so, mode.source(s, run, so.out));
            return drive_session(session, run, mode.hooks(so.out));
          }};
}

constexpr RegisterFn kCommands[] = {register_world_run};

}  // namespace
}  // namespace ripsnav::cli

int main(int argc, char** argv) {
  return ripsnav::cli::cli_main(argc, argv, "ripsnav-world: the world process of ripsnav run --mode dds",
                                ripsnav::cli::kCommands);
}
