#include "cli/run_support.hpp"
#include "cli/version.hpp"

#include <spawn.h>
#include <sys/wait.h>

#include <ctime>
#include <filesystem>
#include <fstream>
#include <charconv>
#include <vector>

extern char** environ;

namespace ripsnav::cli {

void apply_overrides(Scenario& s, std::optional<std::int64_t> robots,
                     std::optional<std::uint64_t> seed, std::optional<std::uint64_t> map_seed,
                     std::optional<std::int64_t> max_steps, const std::string& heuristic) {
  if (robots) {
    if (*robots < 1 || *robots > kMaxScenarioRobots)
      throw InputError("--robots", 0, 0, "expected a robot count in 1..1000000");
    if (s.robots.count == 0)
      throw InputError("--robots", 0, 0, "the scenario gives robots.positions; a count cannot apply");
    s.robots.count = *robots;
  }
  if (seed) s.robots.seed = *seed;
  if (map_seed) {
    if (s.map.source != MapSource::Builtin)
      throw InputError("--map-seed", 0, 0, "only built-in maps have a seed");
    s.map.seed = *map_seed;
  }
  if (max_steps) {
    if (*max_steps < 1 || *max_steps > kMaxScenarioSteps)
      throw InputError("--max-steps", 0, 0, "expected a step limit in 1..100000000");
    s.max_steps = *max_steps;
  }
  if (heuristic == "geodesic") s.heuristic = Heuristic::Geodesic;
  if (heuristic == "euclidean") s.heuristic = Heuristic::Euclidean;
}

void apply_planner_overrides(Scenario& s, const std::string& pushes, const std::string& motion) {
  if (pushes == "auto") {
    s.planner.pushes = 0;
  } else if (!pushes.empty()) {
    std::int64_t n = 0;
    const auto [end, ec] = std::from_chars(pushes.data(), pushes.data() + pushes.size(), n);
    if (ec != std::errc{} || end != pushes.data() + pushes.size() || n < 1 || n > 100000)
      throw InputError("--pushes", 0, 0, "expected auto or an integer in [1, 100000], got '" + pushes + "'");
    s.planner.pushes = n;
  }
  if (motion == "concurrent") s.planner.motion = MotionMode::Concurrent;
  if (motion == "sequential") s.planner.motion = MotionMode::Sequential;
}

void render_run(const std::string& dir, const std::string& video) {
  std::vector<std::string> args{"/proc/self/exe", "render", dir};
  if (!video.empty()) {
    // A relative video path lands inside the run folder, next to the frames.
    const std::filesystem::path v(video);
    args.push_back("--video");
    args.push_back(v.is_absolute() ? video : (std::filesystem::path(dir) / v).string());
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  // The child's stdout (frame locations) goes to stderr: our stdout's last line is the run folder.
  posix_spawn_file_actions_adddup2(&fa, STDERR_FILENO, STDOUT_FILENO);
  const int rc = posix_spawn(&pid, "/proc/self/exe", &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw InputError(dir, 0, 0, "cannot start the renderer");
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw InputError(dir, 0, 0, "rendering the run failed (see the message above)");
}

}  // namespace ripsnav::cli
