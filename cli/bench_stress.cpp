// ripsnav bench stress [--missions 1000] [--dims 2,3] [--jobs 2] [--seed S] [--out DIR]
//                      [--max-robots 200] [--max-steps 600] [--keep]
//
// Seeded random centralized missions, each certified at every step. Mission k (1-based) draws
// from Rng(Rng::mix(S, k)), in this order: a dimension from --dims, a built-in map of that
// dimension (2D thesis-free/thesis-sparse/thesis-dense, 3D 3d-free/3d-sparse/3d-window/3d-dense),
// a map seed and a robot seed in 1..1e6, N in 10..--max-robots (3D: at most 80, since 3D steps
// cost several times more) and the heuristic (geodesic or euclidean). Every mission has
// max_steps --max-steps (600: long enough for the thesis maps at these N, short enough that one
// mission stays within seconds).
//
// Missions run as child `ripsnav run` processes (OMP_NUM_THREADS=1, --jobs at a time). Each
// run folder is read (summary.json, steps.csv for missing minima) and deleted unless the mission
// had a violation, failed to run, or --keep; a violating mission's folder keeps violation.json
// and violation_positions.csv and gets repro.yaml, a one-step scenario from the positions before
// the violating step. DIR/stress.csv has one row per mission in mission order.
//
// Message loss is not exercised (it belongs to the decentralized runtime, which does not exist
// yet), and the missions have no scenario events (failures, insertions): this is the fault-free
// centralized planner.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/bench_cmds.hpp"
#include "cli/bench_support.hpp"
#include "cli/commands.hpp"
#include "geometry/rng.hpp"
#include "maps/input_error.hpp"

namespace ripsnav::cli::bench {
namespace {

namespace fs = std::filesystem;

constexpr const char* kStressHeader =
    "mission,dim,map,map_seed,robots,seed,heuristic,status,steps,violations,min_separation,"
    "min_clearance";
constexpr std::int64_t kMinRobots = 10;
constexpr std::int64_t kMaxRobots2 = 200;
constexpr std::int64_t kMaxRobots3 = 80;
constexpr std::uint64_t kMaxSeed = 1'000'000;
// Fixed lists rather than builtin_maps(), so that mission k of seed S stays the same mission
// when a map is added.
const std::vector<std::string> kMaps2{"thesis-free", "thesis-sparse", "thesis-dense"};
const std::vector<std::string> kMaps3{"3d-free", "3d-sparse", "3d-window", "3d-dense"};

struct StressOptions {
  std::int64_t missions = 1000;
  std::string dims = "2,3";
  std::int64_t jobs = 2;
  std::int64_t seed = 1;
  std::string out = "bench-out/stress";
  std::int64_t max_robots = kMaxRobots2;
  std::int64_t max_steps = 600;
  bool keep = false;
};

struct StressMission {
  std::int64_t k = 0;
  int dim = 2;
  std::string map;
  std::uint64_t map_seed = 1;
  std::int64_t robots = 0;
  std::uint64_t seed = 1;
  std::string heuristic;
  std::string name() const { return "mission-" + std::to_string(k); }
  std::string describe() const {
    return std::to_string(dim) + "D " + map + " map seed " + std::to_string(map_seed) + ", " +
           std::to_string(robots) + " robots seed " + std::to_string(seed) + ", " + heuristic;
  }
};

struct Outcome {
  std::string status;  // "failed" when the child left no summary
  std::string steps, violations, min_separation, min_clearance;
};

StressMission draw(std::uint64_t seed, std::int64_t k, const std::vector<std::int64_t>& dims,
                   std::int64_t max_robots) {
  Rng r(Rng::mix(seed, static_cast<std::uint64_t>(k)));
  StressMission m;
  m.k = k;
  m.dim = static_cast<int>(dims[r.below(dims.size())]);
  const auto& maps = m.dim == 2 ? kMaps2 : kMaps3;
  m.map = maps[r.below(maps.size())];
  m.map_seed = 1 + r.below(kMaxSeed);
  const std::int64_t hi = m.dim == 2 ? max_robots : std::min(max_robots, kMaxRobots3);
  m.robots = kMinRobots +
             static_cast<std::int64_t>(r.below(static_cast<std::uint64_t>(hi - kMinRobots + 1)));
  m.seed = 1 + r.below(kMaxSeed);
  m.heuristic = r.below(2) == 0 ? "geodesic" : "euclidean";
  return m;
}

// The mission's scenario; with `positions` the robots start there instead (the repro scenario).
std::string scenario_text(const StressMission& m, std::int64_t max_steps,
                          const std::string& positions = "") {
  const std::string robots = positions.empty() ? "{count: " + std::to_string(m.robots) +
                                                     ", seed: " + std::to_string(m.seed) + "}"
                                               : "{positions: " + positions + "}";
  return "dim: " + std::to_string(m.dim) + "\nmap: {builtin: " + m.map +
         ", seed: " + std::to_string(m.map_seed) + "}\nrobots: " + robots +
         "\nheuristic: " + m.heuristic +
         "\nmode: centralized\nmax_steps: " + std::to_string(max_steps) + "\n";
}

// The string value of "key" in a one-line JSON object ("" when absent).
std::string json_string(const std::string& text, const std::string& key) {
  const std::string pat = "\"" + key + "\":\"";
  const auto at = text.find(pat);
  if (at == std::string::npos) return "";
  const auto end = text.find('"', at + pat.size());
  return end == std::string::npos ? "" : text.substr(at + pat.size(), end - at - pat.size());
}

Outcome read_outcome(const std::string& run) {
  const auto s = read_summary_fields(run + "/summary.json");
  auto get = [&](const std::string& k) {
    const auto it = s.find(k);
    return it == s.end() ? std::string() : it->second;
  };
  Outcome o;
  o.status = get("status");
  if (o.status.empty()) {
    o.status = "failed";
    return o;
  }
  o.steps = get("steps");
  o.violations = get("violations");
  o.min_separation = s.count("min_separation") ? get("min_separation")
                                               : column_min(run + "/steps.csv", "min_separation");
  o.min_clearance = s.count("min_clearance") ? get("min_clearance")
                                             : column_min(run + "/steps.csv", "min_clearance");
  // Summaries print the minima with 17 digits; the CSV keeps fmt()'s 9.
  o.min_separation = fmt(to_double(o.min_separation));
  o.min_clearance = fmt(to_double(o.min_clearance));
  return o;
}

bool violated(const Outcome& o) {
  const auto v = to_double(o.violations);
  return o.status == "violation" || (v && *v > 0);
}

struct NearMiss {
  std::optional<double> value;
  std::int64_t mission = 0;
  void offer(const std::string& text, std::int64_t k) {
    const auto v = to_double(text);
    if (v && (!value || *v < *value)) {
      value = v;
      mission = k;
    }
  }
};

int run_stress(const StressOptions& opt) {
  check_range("--missions", opt.missions, 1, 1'000'000);
  check_range("--seed", opt.seed, 0, std::numeric_limits<std::int64_t>::max());
  check_range("--jobs", opt.jobs, 1, 256);
  check_range("--max-robots", opt.max_robots, kMinRobots, kMaxRobots2);
  check_range("--max-steps", opt.max_steps, 1, 1'000'000);
  const auto dims = parse_int_list("--dims", opt.dims, 2, 3);

  const fs::path dir(opt.out);
  const fs::path runs = dir / "runs";
  fs::create_directories(runs);
  std::vector<StressMission> missions;
  for (std::int64_t k = 1; k <= opt.missions; ++k) {
    missions.push_back(draw(static_cast<std::uint64_t>(opt.seed), k, dims, opt.max_robots));
    write_scenario((runs / (missions.back().name() + ".yaml")).string(),
                   scenario_text(missions.back(), opt.max_steps));
  }

  const auto t0 = std::chrono::steady_clock::now();
  Progress progress(isatty(STDERR_FILENO) != 0);
  SigintGuard guard;
  std::map<pid_t, std::size_t> running;
  std::map<std::size_t, Outcome> done;
  std::size_t next = 0;
  std::int64_t n_violating = 0;
  while (!running.empty() || (next < missions.size() && !stop_requested())) {
    while (next < missions.size() && !stop_requested() &&
           static_cast<std::int64_t>(running.size()) < opt.jobs) {
      const std::string base = (runs / missions[next].name()).string();
      fs::remove_all(base);  // a stale summary.json must not pass for this run's
      running.emplace(
          spawn_self({"run", base + ".yaml", "--out", base, "--quiet", "--progress", "never"},
                     base + ".log", {"OMP_NUM_THREADS=1"}),
          next);
      ++next;
    }
    progress.line("bench stress: " + std::to_string(done.size()) + "/" +
                  std::to_string(missions.size()) + " missions done, " +
                  std::to_string(running.size()) + " running, " + std::to_string(n_violating) +
                  " with violations");
    const ChildExit ex = wait_child(-1);
    const auto it = running.find(ex.pid);
    if (it == running.end()) continue;
    const std::size_t i = it->second;
    running.erase(it);
    const StressMission& m = missions[i];
    const std::string base = (runs / m.name()).string();
    Outcome o;
    o.status = "failed";
    if (ex.exit_code == 0 || ex.exit_code == 1) o = read_outcome(base);
    // An interrupted mission is not a result; the summary says the bench was interrupted.
    if (o.status == "interrupted") continue;
    const bool keep = opt.keep || o.status == "failed" || violated(o);
    if (violated(o)) {
      ++n_violating;
      write_scenario(base + "/repro.yaml", scenario_text(m, 1, "violation_positions.csv"));
    }
    if (!keep) {
      fs::remove_all(base);
      fs::remove(base + ".yaml");
      fs::remove(base + ".log");
    }
    done[i] = o;
  }
  progress.done();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::string csv = std::string(kStressHeader) + "\n";
  std::map<std::string, int> by_status;
  std::int64_t total_violations = 0;
  NearMiss sep, clear;
  std::vector<std::string> details;
  for (const auto& [i, o] : done) {
    const StressMission& m = missions[i];
    csv += join({std::to_string(m.k), std::to_string(m.dim), m.map, std::to_string(m.map_seed),
                 std::to_string(m.robots), std::to_string(m.seed), m.heuristic, o.status, o.steps,
                 o.violations, o.min_separation, o.min_clearance}) +
           "\n";
    ++by_status[o.status];
    if (const auto v = to_double(o.violations)) total_violations += static_cast<std::int64_t>(*v);
    sep.offer(o.min_separation, m.k);
    clear.offer(o.min_clearance, m.k);
    const std::string base = (runs / m.name()).string();
    if (o.status == "failed") {
      details.push_back("failed: " + m.name() + " (" + m.describe() +
                        "): " + last_line(base + ".log") + "\n  log " + base + ".log, scenario " +
                        base + ".yaml");
    } else if (violated(o)) {
      std::ifstream in(base + "/violation.json");
      std::string vj((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      details.push_back("violation: " + m.name() + " (" + m.describe() + "), step " + o.steps +
                        ", " + json_string(vj, "kind") + "\n  " + base + "/violation.json, " +
                        base + "/violation_positions.csv\n  one step: " + "ripsnav run " + base +
                        "/repro.yaml\n  whole mission: ripsnav run " + base + ".yaml");
    }
  }
  const std::string csv_path = (dir / "stress.csv").string();
  {
    std::ofstream f(csv_path);
    f << csv;
    if (!f) throw InputError(csv_path, "cannot write file");
  }

  char line[400];
  std::string text;
  std::snprintf(line, sizeof line,
                "bench stress: %zu of %zu missions (dims %s, seed %llu, N %lld..%lld, 3D at most "
                "%lld, max_steps %lld), certified every step, %.1f s\n",
                done.size(), missions.size(), opt.dims.c_str(),
                static_cast<unsigned long long>(opt.seed), static_cast<long long>(kMinRobots),
                static_cast<long long>(opt.max_robots),
                static_cast<long long>(std::min(opt.max_robots, kMaxRobots3)),
                static_cast<long long>(opt.max_steps), seconds);
  text += line;
  text += "status:";
  for (const auto& [status, n] : by_status) text += " " + status + " " + std::to_string(n) + ",";
  if (text.back() == ',') text.pop_back();
  text += "\nviolations: " + std::to_string(total_violations) +
          " (missions with one: " + std::to_string(n_violating) + ")\n";
  auto near = [&](const char* what, const NearMiss& n) {
    if (!n.value) return std::string("near miss ") + what + ": -\n";
    const StressMission& m = missions[static_cast<std::size_t>(n.mission - 1)];
    return std::string("near miss ") + what + ": " + fmt(n.value) + " (" + m.name() + ": " +
           m.describe() + ")\n";
  };
  text += near("min_separation", sep) + near("min_clearance", clear);
  for (const auto& d : details) text += d + "\n";
  write_stdout(text + dir.string() + "\n");
  if (stop_requested()) {
    std::fprintf(stderr, "bench: interrupted; stress.csv holds the missions that finished\n");
    return kExitInterrupted;
  }
  return n_violating > 0 || by_status.count("failed") ? 1 : 0;
}

}  // namespace

std::function<int()> add_stress(CLI::App& bench) {
  auto o = std::make_shared<StressOptions>();
  CLI::App* s = bench.add_subcommand(
      "stress", "Seeded random missions (maps, N, seeds, heuristic), certified at every step");
  s->add_option("--missions", o->missions, "Number of missions")->capture_default_str();
  s->add_option("--dims", o->dims, "Dimensions to draw from, comma-separated (2, 3)")
      ->capture_default_str();
  s->add_option("--jobs", o->jobs, "Missions at a time")->capture_default_str();
  s->add_option("--seed", o->seed, "Seed of the mission draws")->capture_default_str();
  s->add_option("--out", o->out, "Output folder")->capture_default_str();
  s->add_option("--max-robots", o->max_robots, "Largest N (10..200; 3D missions at most 80)")
      ->capture_default_str();
  s->add_option("--max-steps", o->max_steps, "Step limit per mission")->capture_default_str();
  s->add_flag("--keep", o->keep, "Keep every run folder (default: only violating or failed ones)");
  s->footer(
      "Message loss is not exercised: it belongs to the decentralized runtime, which does not "
      "exist yet. The missions have no scenario events (robot failures, insertions).");
  return [o] { return run_stress(*o); };
}

}  // namespace ripsnav::cli::bench
