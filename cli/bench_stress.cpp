// ripsnav bench stress [--missions 1000] [--dims 2,3] [--jobs 2] [--seed S] [--out DIR]
//                      [--max-robots 200] [--max-steps 600] [--keep]
//
// Seeded random missions, each certified at every step. Mission k (1-based) draws from
// Rng(Rng::mix(S, k)), in this order: a dimension from --dims, a built-in map of that dimension
// (2D thesis-free/thesis-sparse/thesis-dense, 3D 3d-free/3d-sparse/3d-window/3d-dense), a map
// seed and a robot seed in 1..1e6, N in 10..--max-robots (3D: at most 80, since 3D steps cost
// several times more), the heuristic (geodesic or euclidean), then the mode (centralized or
// decentralized), a message loss in {0, 0.05, 0.1, 0.2}, a duplication in {0, 0.05} and a
// decentralized N in 10..min(--max-robots, 60) (3D 40: a decentralized step simulates every
// message and costs far more) that replaces the first N (these three drawn always, used by
// decentralized missions only, so that the stream does not depend on the mode), and whether the
// mission gets a failure (probability 1/3) with its step S in 1..max(1, 0.3 max_steps) and its
// count K in 1..3: `fail: {step: S, count: K}`. Every mission
// has max_steps --max-steps (600: long enough for the thesis maps at these N, short enough that
// one mission stays within seconds). A failure that splits the team ends the mission
// `partitioned`: a legitimate outcome, not a failure of the bench.
//
// Missions run as child `ripsnav run` processes (OMP_NUM_THREADS=1, --jobs at a time). Each
// run folder is read (summary.json, steps.csv for missing minima) and deleted unless the mission
// had a violation, failed to run, or --keep; a violating mission's folder keeps violation.json
// and violation_positions.csv and gets repro.yaml, a one-step scenario from the positions before
// the violating step (robots failed by then fail at its step 0), and repro.cmd, the command lines
// of both (the network flags are `ripsnav run` options, not scenario keys). DIR/stress.csv has
// one row per mission in mission order. Insertions and goal changes are not drawn.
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
#include <set>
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
    "mission,dim,map,map_seed,robots,seed,heuristic,mode,loss,dup,fail_step,fail_count,status,"
    "steps,violations,min_separation,min_clearance,cancelled_steps";
constexpr std::int64_t kMinRobots = 10;
constexpr std::int64_t kMaxRobots2 = 200;
constexpr std::int64_t kMaxRobots3 = 80;
constexpr std::uint64_t kMaxSeed = 1'000'000;
// Fixed lists rather than builtin_maps(), so that mission k of seed S stays the same mission
// when a map is added.
const std::vector<std::string> kMaps2{"thesis-free", "thesis-sparse", "thesis-dense"};
const std::vector<std::string> kMaps3{"3d-free", "3d-sparse", "3d-window", "3d-dense"};
const std::vector<double> kLosses{0.0, 0.05, 0.1, 0.2};
const std::vector<double> kDups{0.0, 0.05};
constexpr std::int64_t kMaxFailures = 3;
// A decentralized step simulates every agent's messages: about 20x a centralized step at N = 200
// (bench scale), so decentralized missions draw a smaller team to keep the CI stress in minutes.
constexpr std::int64_t kMaxRobotsDec2 = 60;
constexpr std::int64_t kMaxRobotsDec3 = 40;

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
  bool decentralized = false;
  double loss = 0, dup = 0;  // decentralized only (0 otherwise)
  std::int64_t fail_step = 0, fail_count = 0;  // fail_count 0: no failure event
  std::string name() const { return "mission-" + std::to_string(k); }
  std::string mode() const { return decentralized ? "decentralized" : "centralized"; }
  std::string describe() const {
    std::string d = std::to_string(dim) + "D " + map + " map seed " + std::to_string(map_seed) +
                    ", " + std::to_string(robots) + " robots seed " + std::to_string(seed) + ", " +
                    heuristic + ", " + mode();
    if (decentralized) d += " loss " + fmt(loss) + " dup " + fmt(dup);
    if (fail_count > 0)
      d += ", " + std::to_string(fail_count) + " fail at step " + std::to_string(fail_step);
    return d;
  }
  // The `ripsnav run` flags beyond the scenario: the network of a decentralized mission.
  std::vector<std::string> run_flags() const {
    if (!decentralized) return {};
    return {"--loss", fmt(loss), "--dup", fmt(dup)};
  }
};

struct Outcome {
  std::string status;  // "failed" when the child left no summary
  std::string steps, violations, min_separation, min_clearance, cancelled_steps;
};

StressMission draw(std::uint64_t seed, std::int64_t k, const std::vector<std::int64_t>& dims,
                   std::int64_t max_robots, std::int64_t max_steps) {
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
  // Drawn after the fields above, so that those stay what they were before modes and failures.
  m.decentralized = r.below(2) == 1;
  const double loss = kLosses[r.below(kLosses.size())];
  const double dup = kDups[r.below(kDups.size())];
  const std::int64_t hi_dec = std::min(hi, m.dim == 2 ? kMaxRobotsDec2 : kMaxRobotsDec3);
  const std::int64_t n_dec =
      kMinRobots +
      static_cast<std::int64_t>(r.below(static_cast<std::uint64_t>(hi_dec - kMinRobots + 1)));
  if (m.decentralized) {
    m.loss = loss;
    m.dup = dup;
    m.robots = n_dec;
  }
  const bool fails = r.below(3) == 0;
  // Early failures (first ~30% of the steps) while the team is still travelling.
  const auto last = std::max<std::int64_t>(1, max_steps * 3 / 10);
  const auto step = 1 + static_cast<std::int64_t>(r.below(static_cast<std::uint64_t>(last)));
  const auto count = 1 + static_cast<std::int64_t>(r.below(kMaxFailures));
  if (fails) {
    m.fail_step = std::min(step, max_steps);
    m.fail_count = count;
  }
  return m;
}

// The mission's scenario; with `positions` the robots start there instead and `failed` (ids)
// fail at step 0 (the repro scenario, which has no other events).
std::string scenario_text(const StressMission& m, std::int64_t max_steps,
                          const std::string& positions = "",
                          const std::vector<std::string>& failed = {}) {
  const bool repro = !positions.empty();
  const std::string robots = !repro ? "{count: " + std::to_string(m.robots) +
                                          ", seed: " + std::to_string(m.seed) + "}"
                                    : "{positions: " + positions + "}";
  std::string events;
  if (!repro && m.fail_count > 0)
    events = "events:\n  - fail: {step: " + std::to_string(m.fail_step) +
             ", count: " + std::to_string(m.fail_count) + "}\n";
  if (repro && !failed.empty())
    events = "events:\n  - fail: {step: 0, robots: [" + join(failed) + "]}\n";
  return "dim: " + std::to_string(m.dim) + "\nmap: {builtin: " + m.map +
         ", seed: " + std::to_string(m.map_seed) + "}\nrobots: " + robots +
         "\nheuristic: " + m.heuristic + "\nmode: " + m.mode() +
         "\nmax_steps: " + std::to_string(max_steps) + "\n" + events;
}

// The ids of the robots that are `failed` in trajectory.csv up to `step`, the violating step:
// failed robots stay failed, and that step's row (when written) has its own failures too.
std::vector<std::string> failed_by(const std::string& run, std::int64_t step) {
  std::vector<std::string> out;
  const auto traj = read_csv(run + "/trajectory.csv");
  if (!traj || traj->col("step") < 0 || traj->col("robot") < 0 || traj->col("state") < 0)
    return out;
  const auto s = static_cast<std::size_t>(traj->col("step"));
  const auto id = static_cast<std::size_t>(traj->col("robot"));
  const auto st = static_cast<std::size_t>(traj->col("state"));
  std::set<std::int64_t> ids;
  for (const auto& row : traj->rows) {
    const auto at = to_double(row[s]);
    if (at && *at <= static_cast<double>(step) && row[st] == "failed")
      ids.insert(static_cast<std::int64_t>(*to_double(row[id])));
  }
  for (const auto i : ids) out.push_back(std::to_string(i));
  return out;
}

// "ripsnav run FILE FLAGS..." for the summary and repro.cmd.
std::string command_line(const std::string& scenario, const std::vector<std::string>& flags) {
  std::string c = "ripsnav run " + scenario;
  for (const auto& f : flags) c += " " + f;
  return c;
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
  o.cancelled_steps = get("cancelled_steps");  // decentralized summaries only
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

// Writes repro.yaml (one step from the positions before the violating step) and repro.cmd (the
// command lines of it and of the whole mission) into a violating mission's run folder.
void write_repro(const StressMission& m, const std::string& base) {
  std::ifstream in(base + "/violation.json");
  const std::string vj((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = vj.find("\"step\":");
  const std::int64_t step = at == std::string::npos ? 0 : std::atoll(vj.c_str() + at + 7);
  write_scenario(base + "/repro.yaml",
                 scenario_text(m, 1, "violation_positions.csv", failed_by(base, step)));
  std::ofstream cmd(base + "/repro.cmd");
  cmd << command_line(base + "/repro.yaml", m.run_flags()) << "\n"
      << command_line(base + ".yaml", m.run_flags()) << "\n";
  if (!cmd) throw InputError(base + "/repro.cmd", "cannot write file");
}

// Runs the missions, --jobs at a time; the outcome of each that was not interrupted.
std::map<std::size_t, Outcome> run_all(const StressOptions& opt,
                                       const std::vector<StressMission>& missions,
                                       const fs::path& runs) {
  Progress progress(isatty(STDERR_FILENO) != 0);
  std::map<pid_t, std::size_t> running;
  std::map<std::size_t, Outcome> done;
  std::size_t next = 0;
  std::int64_t n_violating = 0;
  while (!running.empty() || (next < missions.size() && !stop_requested())) {
    while (next < missions.size() && !stop_requested() &&
           static_cast<std::int64_t>(running.size()) < opt.jobs) {
      const std::string base = (runs / missions[next].name()).string();
      fs::remove_all(base);  // a stale summary.json must not pass for this run's
      std::vector<std::string> args{"run",     base + ".yaml", "--out", base,
                                    "--quiet", "--progress",   "never"};
      const auto flags = missions[next].run_flags();
      args.insert(args.end(), flags.begin(), flags.end());
      running.emplace(spawn_self(args, base + ".log", {"OMP_NUM_THREADS=1"}), next);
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
      write_repro(m, base);
    }
    if (!keep) {
      fs::remove_all(base);
      fs::remove(base + ".yaml");
      fs::remove(base + ".log");
    }
    done[i] = o;
  }
  progress.done();
  return done;
}

std::string stress_row(const StressMission& m, const Outcome& o) {
  return join({std::to_string(m.k), std::to_string(m.dim), m.map, std::to_string(m.map_seed),
               std::to_string(m.robots), std::to_string(m.seed), m.heuristic, m.mode(),
               fmt(m.loss), fmt(m.dup), m.fail_count ? std::to_string(m.fail_step) : "",
               std::to_string(m.fail_count), o.status, o.steps, o.violations, o.min_separation,
               o.min_clearance, o.cancelled_steps});
}

// What a failed or violating mission's summary lines say about it ("" for the others).
std::string detail(const StressMission& m, const Outcome& o, const fs::path& runs) {
  const std::string base = (runs / m.name()).string();
  if (o.status == "failed")
    return "failed: " + m.name() + " (" + m.describe() + "): " + last_line(base + ".log") +
           "\n  log " + base + ".log; rerun: " + command_line(base + ".yaml", m.run_flags());
  if (!violated(o)) return "";
  std::ifstream in(base + "/violation.json");
  std::string vj((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return "violation: " + m.name() + " (" + m.describe() + "), step " + o.steps + ", " +
         json_string(vj, "kind") + "\n  " + base + "/violation.json, " + base +
         "/violation_positions.csv\n  one step: " +
         command_line(base + "/repro.yaml", m.run_flags()) +
         "\n  whole mission: " + command_line(base + ".yaml", m.run_flags()) + "\n  (both in " +
         base + "/repro.cmd)";
}

// "status: a 3, b 2" of a status count (statuses in name order).
std::string counts_text(const std::map<std::string, int>& by_status) {
  std::string t;
  for (const auto& [status, n] : by_status)
    t += (t.empty() ? "" : ", ") + status + " " + std::to_string(n);
  return t;
}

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
    missions.push_back(
        draw(static_cast<std::uint64_t>(opt.seed), k, dims, opt.max_robots, opt.max_steps));
    write_scenario((runs / (missions.back().name() + ".yaml")).string(),
                   scenario_text(missions.back(), opt.max_steps));
  }

  const auto t0 = std::chrono::steady_clock::now();
  SigintGuard guard;
  const auto done = run_all(opt, missions, runs);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::string csv = std::string(kStressHeader) + "\n";
  std::map<std::string, int> by_status;
  std::map<std::string, std::map<std::string, int>> by_mode;  // mode -> status -> count
  std::int64_t total_violations = 0, n_violating = 0;
  int with_failure = 0;
  NearMiss sep, clear;
  std::vector<std::string> details;
  for (const auto& [i, o] : done) {
    const StressMission& m = missions[i];
    csv += stress_row(m, o) + "\n";
    ++by_status[o.status];
    ++by_mode[m.mode()][o.status];
    with_failure += m.fail_count > 0;
    n_violating += violated(o);
    if (const auto v = to_double(o.violations)) total_violations += static_cast<std::int64_t>(*v);
    sep.offer(o.min_separation, m.k);
    clear.offer(o.min_clearance, m.k);
    if (const auto d = detail(m, o, runs); !d.empty()) details.push_back(d);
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
  text += "status: " + counts_text(by_status) + "\n";
  for (const auto& [mode, counts] : by_mode) {
    int n = 0;
    for (const auto& [status, c] : counts) n += c;
    text += "mode " + mode + ": " + std::to_string(n) + " (" + counts_text(counts) + ")\n";
  }
  text += "with a robot failure event: " + std::to_string(with_failure) + "\n";
  text += "violations: " + std::to_string(total_violations) +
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
  // `partitioned` (a failure split the team) is an outcome like any other.
  return n_violating > 0 || by_status.count("failed") ? 1 : 0;
}

}  // namespace

std::function<int()> add_stress(CLI::App& bench) {
  auto o = std::make_shared<StressOptions>();
  CLI::App* s = bench.add_subcommand(
      "stress",
      "Seeded random missions (maps, N, seeds, heuristic, mode, message loss, robot failures), "
      "certified at every step");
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
      "Each mission draws its mode; decentralized ones draw a message loss in {0, 0.05, 0.1, 0.2} "
      "and a duplication in {0, 0.05}; about a third get a fail event of 1-3 robots in the first "
      "30% of the steps (ending `partitioned` when it splits the team is a valid outcome). "
      "Insertions and goal changes are not drawn.");
  return [o] { return run_stress(*o); };
}

}  // namespace ripsnav::cli::bench
