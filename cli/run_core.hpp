// The command line of `ripsnav run`, shared by the two executables that run missions: `ripsnav`
// (in-process planners) and `ripsnav-world` (the DDS mode's world, which links no planner). The
// mission itself is the library's (coordination/mission/session.hpp); this only turns options
// into a Session, drives it with a progress line and prints the result.
#pragma once
#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <optional>
#include <string>

#include "cli/dds_mode.hpp"
#include "coordination/mission/session.hpp"
#include "maps/scenario.hpp"

namespace CLI {
class App;
}

namespace ripsnav::cli {

struct RunOptions {
  std::string scenario;
  std::optional<std::int64_t> robots;
  std::optional<std::uint64_t> seed, map_seed;
  std::optional<std::int64_t> max_steps;
  std::string heuristic;
  std::string pushes;  // overrides planner.pushes: auto | N
  std::string motion;  // overrides planner.motion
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

// The run folder of the options (--out, else runs/<scenario>-s<seed>-<UTC time>).
std::string run_dir(const RunOptions& opt, const Scenario& s);
// The session options of the run options (warnings on stderr unless --quiet, SIGINT flag).
SessionOptions session_options(const RunOptions& opt, const Scenario& s);

// SIGINT during a mission: the mission ends `interrupted`.
std::atomic<bool>& run_interrupt();

// What a mode adds around the session: the DDS world starts and stops its agent processes.
struct RunHooks {
  // Before the first step (e.g. starts processes).
  std::function<void()> start;
  // A step threw: an exit code when this side explains the error (one stderr line).
  std::function<std::optional<int>(std::exception_ptr)> failed;
  // After the mission: an error line (exit 1), or "".
  std::function<std::string()> finish;
};

// Runs the session to its end with the progress line, prints the final line and the run folder,
// renders with --render. The exit code: 1 for a violation or a hook's error, else 0.
int drive_session(Session& session, const RunOptions& opt, const RunHooks& hooks = {});

}  // namespace ripsnav::cli
