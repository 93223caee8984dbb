// ripsnav bench doors [--maps rooms,maze] [--seeds 1-30] [--robots 35,100] [--robot-seed 1]
//                     [--mode centralized] [--door 3] [--corridor 3] [--pushes auto|N]
//                     [--max-steps 5000] [--jobs 2] [--out DIR] [--keep]
//
// Issue 18's sweep: every grid map (maps/generators_grid.hpp) x map seed x robot count x mode,
// each mission a certified child `ripsnav run` (OMP_NUM_THREADS=1, --jobs at a time), as in
// bench stress. The team starts in the lower-left room (hall): robots.density is the larger of 8
// and the density whose placement disc (radius R sqrt(N / density)) stays r inside the start
// room's free square, so that every robot starts in it. With both modes in --mode, each
// decentralized mission's trajectory.csv is compared byte by byte with its centralized twin's
// (equal decisions need one push per step: give --pushes 1, the decentralized runtime's).
// DIR/results.csv: one row per mission in plan order; the run folders of missions that reached
// the goal are deleted unless --keep (those that did not, violated or failed stay, for
// `ripsnav explain`). Prints a table per map, robot count and mode: reached/total, median steps
// of the reached ones, the other outcomes, violations.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cli/bench_cmds.hpp"
#include "cli/bench_support.hpp"
#include "cli/commands.hpp"
#include "maps/generators.hpp"
#include "maps/generators_grid.hpp"
#include "maps/input_error.hpp"

namespace ripsnav::cli::bench {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDoorsHeader =
    "map,seed,robots,robot_seed,mode,status,steps,violations,wall_s,final_mean_distance,"
    "frontier_x,frontier_y,frontier_cell,same_trajectory";
constexpr double kMinDensity = 8.0;  // the scenario default

struct DoorsOptions {
  std::string maps = "rooms,maze";
  std::string seeds = "1-30";
  std::string robots = "35,100";
  std::int64_t robot_seed = 1;
  std::string mode = "centralized";
  std::int64_t door = 3;
  std::int64_t corridor = 3;
  std::string pushes = "auto";
  std::string passage = "on";  // on | plain | off (planner.passage, planner.passage_relay)
  std::int64_t max_steps = 5000;
  std::int64_t jobs = 2;
  std::string out = "bench-out/doors";
  bool keep = false;
};

struct DoorsMission {
  std::string map;
  std::int64_t seed = 1, robots = 0, robot_seed = 1;
  std::string mode;
  double density = kMinDensity;
  int pitch = 0;              // room or maze cell pitch, for frontier_cell
  std::string pair() const {  // the missions of both modes share it
    return map + "-s" + std::to_string(seed) + "-n" + std::to_string(robots);
  }
  std::string name() const { return pair() + "-" + mode; }
};

struct DoorsOutcome {
  std::string status = "failed", steps, violations, final_mean, fx, fy, cell, same;
  double wall_s = 0.0;
};

// "1-30" or "1,4,9": map seeds.
std::vector<std::int64_t> parse_seeds(const std::string& text) {
  const auto dash = text.find('-');
  if (dash == std::string::npos || text.find(',') != std::string::npos)
    return parse_int_list("--seeds", text, 1, 1'000'000'000);
  const auto ends = parse_int_list("--seeds", text.substr(0, dash) + "," + text.substr(dash + 1), 1,
                                   1'000'000'000);
  if (ends[0] > ends[1] || ends[1] - ends[0] >= 100000)
    throw InputError("--seeds",
                     "expected a range A-B with A <= B (at most 100000 seeds), got '" + text + "'");
  std::vector<std::int64_t> out;
  for (std::int64_t s = ends[0]; s <= ends[1]; ++s) out.push_back(s);
  return out;
}

GeneratorDef def_of(const std::string& map, std::int64_t seed, const DoorsOptions& o) {
  GeneratorDef d;
  d.name = map;
  d.seed = static_cast<std::uint64_t>(seed);
  d.door = static_cast<int>(o.door);
  d.corridor = static_cast<int>(o.corridor);
  return d;
}

std::string scenario_text(const DoorsMission& m, const DoorsOptions& o) {
  const std::string width = m.map == "rooms" ? "door: " + std::to_string(o.door)
                                             : "corridor: " + std::to_string(o.corridor);
  return "dim: 2\nmap: {builtin: " + m.map + ", seed: " + std::to_string(m.seed) + ", " + width +
         "}\nrobots: {count: " + std::to_string(m.robots) +
         ", seed: " + std::to_string(m.robot_seed) + ", density: " + fmt(m.density) +
         "}\nmode: " + m.mode + "\nmax_steps: " + std::to_string(o.max_steps) +
         "\nplanner: {pushes: " + o.pushes +
         (o.passage == "off" ? ", passage: false" : o.passage == "plain" ? ", passage_relay: false" : "") + "}\n";
}

// The smallest density >= 8 whose placement disc stays r inside the start room (one decimal).
double start_density(const BuiltinFrame& f, std::int64_t n) {
  const double rho = f.start_clear - f.r;
  const double need = static_cast<double>(n) * f.R * f.R / (rho * rho);
  return std::max(kMinDensity, std::ceil(need * 10.0) / 10.0);
}

std::string cell_of(const std::string& x, const std::string& y, int pitch) {
  const auto a = to_double(x), b = to_double(y);
  if (!a || !b || pitch <= 0) return "";
  return std::to_string(static_cast<long long>(std::floor(*a / pitch))) + ";" +
         std::to_string(static_cast<long long>(std::floor(*b / pitch)));
}

DoorsOutcome read_doors_outcome(const DoorsMission& m, const std::string& run) {
  DoorsOutcome o;
  const auto s = read_summary_fields(run + "/summary.json");
  auto get = [&](const std::string& k) {
    const auto it = s.find(k);
    return it == s.end() ? std::string() : it->second;
  };
  if (get("status").empty()) return o;
  o.status = get("status");
  o.steps = get("steps");
  o.violations = get("violations");
  o.final_mean = fmt(to_double(get("final_mean_distance")));
  // Where the team was heading last: the frontier of the last planned step.
  if (const auto st = read_csv(run + "/steps.csv"); st && !st->rows.empty()) {
    const int cx = st->col("frontier_x"), cy = st->col("frontier_y");
    if (cx >= 0 && cy >= 0) {
      o.fx = st->rows.back()[static_cast<std::size_t>(cx)];
      o.fy = st->rows.back()[static_cast<std::size_t>(cy)];
      o.cell = cell_of(o.fx, o.fy, m.pitch);
    }
  }
  return o;
}

bool same_file(const std::string& a, const std::string& b) {
  std::ifstream fa(a, std::ios::binary), fb(b, std::ios::binary);
  if (!fa || !fb) return false;
  return std::equal(std::istreambuf_iterator<char>(fa), std::istreambuf_iterator<char>(),
                    std::istreambuf_iterator<char>(fb), std::istreambuf_iterator<char>());
}

bool keep_run(const DoorsOutcome& o, bool keep) {
  const auto v = to_double(o.violations);
  return keep || o.status != "reached" || (v && *v > 0);
}

std::vector<DoorsMission> plan(const DoorsOptions& o) {
  check_range("--jobs", o.jobs, 1, 256);
  check_range("--max-steps", o.max_steps, 1, 100'000'000);
  check_range("--robot-seed", o.robot_seed, 0, 1'000'000'000);
  const auto maps = parse_name_list("--maps", o.maps);
  for (const auto& m : maps)
    if (!is_grid_map(m))
      throw InputError("--maps", "expected grid maps (rooms, maze), got '" + m + "'");
  const auto seeds = parse_seeds(o.seeds);
  const auto counts = parse_int_list("--robots", o.robots, 1, 100000);
  const auto modes = parse_name_list("--mode", o.mode);
  for (const auto& m : modes)
    if (m != "centralized" && m != "decentralized")
      throw InputError("--mode", "expected centralized and/or decentralized, got '" + m + "'");
  check_pushes("--pushes", o.pushes);
  std::vector<DoorsMission> out;
  for (const auto& map : maps) {
    for (const auto seed : seeds) {
      const GeneratorDef def = def_of(map, seed, o);
      if (const auto problem = grid_def_problem(def))
        throw InputError(map == "rooms" ? "--door" : "--corridor", *problem);
      const BuiltinFrame f = builtin_frame(def);
      for (const auto n : counts)
        for (const auto& mode : modes) {
          DoorsMission m{map, seed, n, o.robot_seed, mode, start_density(f, n), 0};
          m.pitch = map == "rooms" ? def.room : def.corridor + 1;
          out.push_back(m);
        }
    }
  }
  return out;
}

std::map<std::size_t, DoorsOutcome> run_missions(const DoorsOptions& opt,
                                                 const std::vector<DoorsMission>& missions,
                                                 const fs::path& runs) {
  using clock = std::chrono::steady_clock;
  Progress progress(isatty(STDERR_FILENO) != 0);
  std::map<pid_t, std::pair<std::size_t, clock::time_point>> running;
  std::map<std::size_t, DoorsOutcome> done;
  std::map<std::string, std::size_t> index;  // name -> mission
  for (std::size_t i = 0; i < missions.size(); ++i) index[missions[i].name()] = i;
  std::size_t next = 0;
  int reached = 0;
  auto cleanup = [&](std::size_t i) {
    const std::string base = (runs / missions[i].name()).string();
    if (keep_run(done[i], opt.keep)) return;
    fs::remove_all(base);
    fs::remove(base + ".yaml");
    fs::remove(base + ".log");
  };
  while (!running.empty() || (next < missions.size() && !stop_requested())) {
    while (next < missions.size() && !stop_requested() &&
           static_cast<std::int64_t>(running.size()) < opt.jobs) {
      const std::string base = (runs / missions[next].name()).string();
      fs::remove_all(base);
      const std::vector<std::string> args{"run",     base + ".yaml", "--out", base,
                                          "--quiet", "--progress",   "never"};
      running.emplace(spawn_self(args, base + ".log", {"OMP_NUM_THREADS=1"}),
                      std::make_pair(next, clock::now()));
      ++next;
    }
    progress.line("bench doors: " + std::to_string(done.size()) + "/" +
                  std::to_string(missions.size()) + " missions done (" + std::to_string(reached) +
                  " reached), " + std::to_string(running.size()) + " running");
    const ChildExit ex = wait_child(-1);
    const auto it = running.find(ex.pid);
    if (it == running.end()) continue;
    const auto [i, t0] = it->second;
    running.erase(it);
    const DoorsMission& m = missions[i];
    const std::string base = (runs / m.name()).string();
    DoorsOutcome o;
    if (ex.exit_code == 0 || ex.exit_code == 1) o = read_doors_outcome(m, base);
    o.wall_s = std::chrono::duration<double>(clock::now() - t0).count();
    if (o.status == "interrupted") continue;
    reached += o.status == "reached";
    done[i] = o;
    // A pair is compared when its second mission ends; then both folders may go.
    const std::string other =
        m.pair() + (m.mode == "centralized" ? "-decentralized" : "-centralized");
    const auto twin = index.find(other);
    if (twin == index.end()) {
      cleanup(i);
    } else if (done.count(twin->second)) {
      const std::size_t dec = m.mode == "decentralized" ? i : twin->second;
      const std::size_t cen = m.mode == "decentralized" ? twin->second : i;
      done[dec].same = same_file((runs / missions[dec].name()).string() + "/trajectory.csv",
                                 (runs / missions[cen].name()).string() + "/trajectory.csv")
                           ? "yes"
                           : "no";
      cleanup(dec);
      cleanup(cen);
    }
  }
  progress.done();
  return done;
}

struct Group {
  int total = 0, reached = 0, same = 0, compared = 0;
  std::vector<double> steps;
  std::map<std::string, int> others;  // status -> count (not reached)
  std::int64_t violations = 0;
};

std::string table(const std::map<std::string, Group>& groups) {
  std::string t = "map    robots mode           reached  median_steps  violations  not reached\n";
  char line[300];
  for (const auto& [key, g] : groups) {
    std::string others;
    for (const auto& [status, n] : g.others)
      others += (others.empty() ? "" : ", ") + status + " " + std::to_string(n);
    if (g.compared > 0)
      others += std::string(others.empty() ? "" : "; ") + "same trajectory " +
                std::to_string(g.same) + "/" + std::to_string(g.compared);
    const std::string med = g.steps.empty() ? "-" : fmt(quantile(g.steps, 0.5));
    std::snprintf(line, sizeof line, "%-28s %4d/%-4d %12s %11lld  %s\n", key.c_str(), g.reached,
                  g.total, med.c_str(), static_cast<long long>(g.violations),
                  others.empty() ? "-" : others.c_str());
    t += line;
  }
  return t;
}

int run_doors(const DoorsOptions& opt) {
  const auto missions = plan(opt);
  const fs::path dir(opt.out);
  const fs::path runs = dir / "runs";
  fs::create_directories(runs);
  for (const auto& m : missions)
    write_scenario((runs / (m.name() + ".yaml")).string(), scenario_text(m, opt));
  const auto t0 = std::chrono::steady_clock::now();
  SigintGuard guard;
  const auto done = run_missions(opt, missions, runs);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::string csv = std::string(kDoorsHeader) + "\n";
  std::map<std::string, Group> groups;
  int failed = 0, mismatched = 0;
  std::int64_t violating = 0;
  for (const auto& [i, o] : done) {
    const DoorsMission& m = missions[i];
    char wall[32];
    std::snprintf(wall, sizeof wall, "%.3f", o.wall_s);
    csv += join({m.map, std::to_string(m.seed), std::to_string(m.robots),
                 std::to_string(m.robot_seed), m.mode, o.status, o.steps, o.violations, wall,
                 o.final_mean, o.fx, o.fy, o.cell, o.same}) +
           "\n";
    char key[64];
    std::snprintf(key, sizeof key, "%-6s %6lld %-14s", m.map.c_str(),
                  static_cast<long long>(m.robots), m.mode.c_str());
    Group& g = groups[key];
    ++g.total;
    if (o.status == "reached") {
      ++g.reached;
      if (const auto s = to_double(o.steps)) g.steps.push_back(*s);
    } else {
      ++g.others[o.status];
    }
    const auto v = to_double(o.violations);
    if (v) g.violations += static_cast<std::int64_t>(*v);
    violating += v && *v > 0;
    failed += o.status == "failed";
    if (!o.same.empty()) {
      ++g.compared;
      g.same += o.same == "yes";
      mismatched += o.same == "no";
    }
  }
  const std::string csv_path = (dir / "results.csv").string();
  {
    std::ofstream f(csv_path);
    f << csv;
    if (!f) throw InputError(csv_path, "cannot write file");
  }
  char head[300];
  std::snprintf(head, sizeof head,
                "bench doors: %zu of %zu missions (door %lld, corridor %lld, robot seed %lld, "
                "pushes %s), certified every step, %.1f s\n",
                done.size(), missions.size(), static_cast<long long>(opt.door),
                static_cast<long long>(opt.corridor), static_cast<long long>(opt.robot_seed),
                opt.pushes.c_str(), seconds);
  write_stdout(std::string(head) + table(groups) + "run folders of the missions not reached: " +
               runs.string() + "\n" + csv_path + "\n");
  if (stop_requested()) {
    std::fprintf(stderr, "bench: interrupted; results.csv holds the missions that finished\n");
    return kExitInterrupted;
  }
  return violating > 0 || failed > 0 || mismatched > 0 ? 1 : 0;
}

}  // namespace

std::function<int()> add_doors(CLI::App& bench) {
  auto o = std::make_shared<DoorsOptions>();
  CLI::App* s = bench.add_subcommand(
      "doors",
      "Issue 18's sweep: grid maps (rooms, maze) x map seeds x robot counts, certified; "
      "reach rate and steps");
  s->add_option("--maps", o->maps, "Grid maps, comma-separated (rooms, maze)")
      ->capture_default_str();
  s->add_option("--seeds", o->seeds, "Map seeds: a range A-B or a comma-separated list")
      ->capture_default_str();
  s->add_option("--robots", o->robots, "Robot counts, comma-separated")->capture_default_str();
  s->add_option("--robot-seed", o->robot_seed, "Placement seed of every mission")
      ->capture_default_str();
  s->add_option("--mode", o->mode,
                "centralized | decentralized | centralized,decentralized (trajectories compared)")
      ->capture_default_str();
  s->add_option("--door", o->door, "rooms: door width (3 = 3r)")->capture_default_str();
  s->add_option("--corridor", o->corridor, "maze: corridor width (3 = 3r)")->capture_default_str();
  s->add_option("--pushes", o->pushes, "planner.pushes of every mission: auto | N")
      ->capture_default_str();
  s->add_option("--passage", o->passage,
                "on: the passage pass with relay (the defaults) | plain: without planner.passage_relay | off: without the pass")
      ->check(CLI::IsMember({"on", "plain", "off"}))
      ->capture_default_str();
  s->add_option("--max-steps", o->max_steps, "Step limit per mission")->capture_default_str();
  s->add_option("--jobs", o->jobs, "Missions at a time")->capture_default_str();
  s->add_option("--out", o->out, "Output folder")->capture_default_str();
  s->add_flag("--keep", o->keep, "Keep every run folder (default: those not reached)");
  return [o] { return run_doors(*o); };
}

}  // namespace ripsnav::cli::bench
