// ripsnav run: runs the mission of a scenario (or the built-in thesis-dense preset) through the
// mission API (coordination/mission/session.hpp, centralized or decentralized in process), with
// the certificate after every step, and writes the run folder. --mode dds runs the world as its own executable,
// ripsnav-world, which links no planner; this process waits for it and renders.
#include <CLI/CLI.hpp>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>

#include "cli/commands.hpp"
#include "cli/dds_mode.hpp"
#include "cli/run_core.hpp"
#include "cli/run_support.hpp"
#include "coordination/decentralized/sim_network.hpp"  // parse_latency
#include "coordination/mission/run_folder.hpp"       // fmt_double
#include "coordination/modes/local_planners.hpp"
#include "maps/input_error.hpp"

namespace ripsnav::cli {
namespace {

std::atomic<pid_t> g_world{-1};
// A SIGINT to this process alone (not its group) must reach the world too.
extern "C" void forward_sigint(int) {
  const pid_t w = g_world.load();
  if (w > 0) ::kill(w, SIGINT);
}

// The options of the world's command line: this one's, without rendering.
std::vector<std::string> world_args(const RunOptions& opt, const std::string& dir) {
  std::vector<std::string> a{"run"};
  if (!opt.scenario.empty()) a.push_back(opt.scenario);
  if (opt.robots) a.insert(a.end(), {"--robots", std::to_string(*opt.robots)});
  if (opt.seed) a.insert(a.end(), {"--seed", std::to_string(*opt.seed)});
  if (opt.map_seed) a.insert(a.end(), {"--map-seed", std::to_string(*opt.map_seed)});
  if (opt.max_steps) a.insert(a.end(), {"--max-steps", std::to_string(*opt.max_steps)});
  if (!opt.heuristic.empty()) a.insert(a.end(), {"--heuristic", opt.heuristic});
  if (!opt.pushes.empty()) a.insert(a.end(), {"--pushes", opt.pushes});
  if (!opt.motion.empty()) a.insert(a.end(), {"--motion", opt.motion});
  if (opt.no_certify) a.push_back("--no-certify");
  if (opt.trajectory_every != 1) a.insert(a.end(), {"--trajectory-every", std::to_string(opt.trajectory_every)});
  if (opt.quiet) a.push_back("--quiet");
  a.insert(a.end(), {"--out", dir, "--progress", opt.progress, "--mode", "dds", "--processes",
                     std::to_string(opt.dds.processes), "--dds-domain", std::to_string(opt.dds.domain),
                     "--window-ms", fmt_double(opt.dds.window_ms), "--step-timeout",
                     fmt_double(opt.dds.step_timeout_s), "--dds-discovery", opt.dds.discovery,
                     "--parent-pid", std::to_string(getpid())});
  if (!opt.dds.config.empty()) a.insert(a.end(), {"--dds-config", opt.dds.config});
  if (!opt.dds.inject_delay.empty()) a.insert(a.end(), {"--dds-inject-delay", opt.dds.inject_delay});
  return a;
}

// --mode dds: ripsnav-world runs the mission (its stdout and stderr are ours); its exit code is
// ours. Then --render, as the other modes do.
int run_dds(const RunOptions& opt, const Scenario& s) {
  require_dds("--mode");
  if (!opt.dds.inject_delay.empty()) parse_latency(opt.dds.inject_delay, "--dds-inject-delay");
  // The agent processes run the tree convergecast (the flooding consensus is in-process only).
  if (opt.consensus != "tree") throw InputError("--consensus", "mode dds supports only --consensus tree");
  // The folder is named here so that the renderer knows it.
  const std::string dir = run_dir(opt, s);
  std::vector<std::string> all{sibling_binary("ripsnav-world")};
  for (const std::string& a : world_args(opt, dir)) all.push_back(a);
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  auto prev = std::signal(SIGINT, forward_sigint);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, all[0].c_str(), nullptr, nullptr, argv.data(), environ);
  if (rc != 0) {
    std::signal(SIGINT, prev);
    throw std::runtime_error("cannot start " + all[0] + ": " + std::strerror(rc));
  }
  g_world.store(pid);
  int status = 0;
  pid_t got = -1;
  do {
    got = waitpid(pid, &status, 0);
  } while (got < 0 && errno == EINTR);
  g_world.store(-1);
  std::signal(SIGINT, prev);
  if (!WIFEXITED(status)) {
    std::fprintf(stderr, "ripsnav: the world process (pid %d) was killed by signal %d\n",
                 static_cast<int>(pid), WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    return 1;
  }
  const int code = WEXITSTATUS(status);
  if (code == 0 && opt.render) render_run(dir, opt.video);
  return code;
}

}  // namespace

Command register_run(CLI::App& parent) {
  auto opt = std::make_shared<RunOptions>();
  CLI::App* app = parent.add_subcommand("run", "Run a mission and write its run folder");
  add_run_options(app, *opt);
  return {app, [opt]() {
            const Scenario s = run_scenario(*opt);
            if (opt->mode == "dds") return run_dds(*opt, s);
            const NetworkOptions net{opt->latency, opt->loss, opt->dup, opt->consensus};
            Session session = open_session(s, session_options(*opt, s), net);
            return drive_session(session, *opt);
          }};
}

}  // namespace ripsnav::cli
