// ripsnav bench: the thesis's experiments as grids of missions.
//
//   bench fig6.2  every map x robot count x trial (trial t = robots.seed t, map seed 1), each
//                 mission a child `ripsnav run` with OMP_NUM_THREADS=1, --jobs at a time;
//                 results.csv (completion order), summary.csv, slopes.csv, fig6_2.png.
//                 --mode decentralized (with --latency/--loss/--dup for every mission) fills the
//                 messages per robot per step; rows are keyed by mode for --resume. Each run's
//                 makespan ratio (summary.json makespan_ratio: makespan over its lower bound) is
//                 averaged over the missions that reached the goal, as the steps are; the pushes
//                 per step (pushes_total / steps) over every mission, as the compute time is.
//   bench scale   one mission per robot count (and per mode of --mode) on a scaled sparse map,
//                 uncertified unless --certify, for per-step and per-push planning time, peak
//                 memory and, decentralized, the median messages per robot per step: scale.csv.
//   bench fig6.1  (cli/bench_fig61.cpp) eight snapshots of the thesis-dense mission, one montage.
//   bench stress  (cli/bench_stress.cpp) seeded random certified missions: stress.csv.
//   bench doors   (cli/bench_doors.cpp) issue 18's sweep over the grid maps: results.csv.
//
// Missions run as child processes rather than in-process so that one mission's crash or memory
// growth cannot spoil the others and peak RSS is measured per mission (wait4's ru_maxrss).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "cli/bench_cmds.hpp"
#include "cli/bench_support.hpp"
#include "cli/commands.hpp"
#include "coordination/decentralized/sim_network.hpp"
#include "maps/generators.hpp"
#include "maps/input_error.hpp"
#include "maps/scenario.hpp"

namespace ripsnav::cli {
namespace {

namespace fs = std::filesystem;
using namespace bench;

constexpr const char* kResultsHeader =
    "map,robots,trial,seed,mode,status,steps,compute_ms_total,compute_ms_per_step,"
    "messages_per_robot_per_step,final_mean_distance,makespan_s,min_separation,min_clearance,"
    "violations,makespan_ratio,pushes_per_step";
constexpr const char* kSummaryHeader =
    "map,robots,trials,reached,violations,steps_mean,steps_std,compute_ms_per_step_mean,"
    "compute_ms_per_step_std,messages_per_robot_per_step_mean,messages_per_robot_per_step_std,"
    "makespan_ratio_mean,makespan_ratio_std,pushes_per_step_mean,pushes_per_step_std";
constexpr const char* kScaleHeader =
    "robots,dim,mode,steps,step_ms_median,step_ms_p90,peak_rss_mb,messages_per_robot_per_step,"
    "pushes_per_step,push_ms_median,certify_ms_median";

// The decentralized network of every mission (`ripsnav run --latency/--loss/--dup`); unset flags
// keep run's defaults.
struct NetOptions {
  std::optional<std::string> latency;
  std::optional<double> loss, dup;
  std::optional<std::string> consensus;  // tree | flood
};

struct Fig62Options {
  std::int64_t trials = 10;
  std::string robots = "20,35,50,100";
  std::string maps = "thesis-free,thesis-sparse,thesis-dense";
  std::string mode = "centralized";
  std::string heuristic = "geodesic";
  std::string region = "auto";  // goal.region
  std::int64_t jobs = 2;
  std::string out = "bench-out/fig6.2";
  bool resume = false;
  std::int64_t max_steps = 5000;
  NetOptions net;
};

struct ScaleOptions {
  std::string robots = "1000,10000";
  int dim = 2;
  std::int64_t steps = 200;
  std::string mode = "centralized";
  std::string consensus = "tree";  // decentralized missions: ripsnav run --consensus
  std::string pushes = "auto";      // planner.pushes of every mission
  bool certify = false;             // certify every step (certify_ms_median); off times the planner alone
  std::string out = "bench-out/scale";
};

void check_mode(const std::string& mode) {
  if (mode != "centralized" && mode != "decentralized")
    throw InputError("--mode", "expected centralized or decentralized, got '" + mode + "'");
}

// "centralized", "decentralized" or both, comma-separated, in the order given.
std::vector<std::string> parse_modes(const std::string& text) {
  if (text.empty()) throw InputError("--mode", "expected centralized and/or decentralized, got ''");
  const auto modes = parse_name_list("--mode", text);
  for (const auto& m : modes)
    if (m != "centralized" && m != "decentralized")
      throw InputError("--mode", "expected centralized and/or decentralized, got '" + m + "'");
  return modes;
}

void check_probability(const char* option, const std::optional<double>& p) {
  if (p && !(*p >= 0.0 && *p <= 1.0))
    throw InputError(option, "expected a probability in 0..1, got " + fmt(*p));
}

// The `ripsnav run` flags of the network options; checked here so that a bad value is one error
// before any mission starts. They mean nothing to centralized missions: an error there.
std::vector<std::string> net_flags(const NetOptions& net, bool decentralized) {
  const char* given = net.latency     ? "--latency"
                      : net.loss      ? "--loss"
                      : net.dup       ? "--dup"
                      : net.consensus ? "--consensus"
                                      : nullptr;
  if (!decentralized && given)
    throw InputError(given,
                     "only with --mode decentralized (centralized missions send no messages)");
  std::vector<std::string> out;
  if (net.latency) {
    (void)parse_latency(*net.latency, "--latency");
    out.insert(out.end(), {"--latency", *net.latency});
  }
  check_probability("--loss", net.loss);
  check_probability("--dup", net.dup);
  if (net.loss) out.insert(out.end(), {"--loss", fmt(*net.loss)});
  if (net.dup) out.insert(out.end(), {"--dup", fmt(*net.dup)});
  if (net.consensus) out.insert(out.end(), {"--consensus", *net.consensus});
  return out;
}

// --------------------------------------------------------------------------------- fig6.2

struct Mission {
  std::string map;
  std::int64_t robots = 0;
  std::int64_t trial = 0;
  std::string mode;
  // The mode is part of the key so that --resume never counts one mode's row for the other.
  std::string key() const {
    return map + "-" + std::to_string(robots) + "-" + std::to_string(trial) + "-" + mode;
  }
};

// The key of a results.csv row (map, robots, trial, mode columns).
std::string row_key(const std::vector<std::string>& row) {
  return row[0] + "-" + row[1] + "-" + row[2] + "-" + row[4];
}

std::string fig_scenario(const Mission& m, int dim, const Fig62Options& opt) {
  return "dim: " + std::to_string(dim) + "\nmap: {builtin: " + m.map + ", seed: 1}\n" +
         "robots: {count: " + std::to_string(m.robots) + ", seed: " + std::to_string(m.trial) +
         "}\ngoal: {region: " + opt.region + "}\nheuristic: " + opt.heuristic + "\nmode: " + m.mode +
         "\nmax_steps: " + std::to_string(opt.max_steps) + "\n";
}

// The results.csv row of a finished mission, or "" when its run folder has no summary.
std::string result_row(const Mission& m, const std::string& run_dir) {
  const auto s = read_summary_fields(run_dir + "/summary.json");
  if (s.find("status") == s.end()) return "";
  auto get = [&](const std::string& k) {
    const auto it = s.find(k);
    return it == s.end() ? std::string() : it->second;
  };
  std::string min_sep = get("min_separation"), min_clear = get("min_clearance");
  if (s.find("min_separation") == s.end())
    min_sep = column_min(run_dir + "/steps.csv", "min_separation");
  if (s.find("min_clearance") == s.end())
    min_clear = column_min(run_dir + "/steps.csv", "min_clearance");
  // Centralized missions exchange no messages: that column stays empty.
  const std::string messages =
      m.mode == "decentralized" ? fmt(to_double(get("messages_per_robot_per_step"))) : "";
  // makespan_ratio is null without a lower bound; both stay empty when unknown.
  const std::string ratio = to_double(get("makespan_ratio")) ? get("makespan_ratio") : "";
  const auto pushes = to_double(get("pushes_total")), steps = to_double(get("steps"));
  const std::string per_step = pushes && steps && *steps > 0 ? fmt(*pushes / *steps) : "";
  return join({m.map, std::to_string(m.robots), std::to_string(m.trial), std::to_string(m.trial),
               m.mode, get("status"), get("steps"), get("compute_ms_total"),
               get("compute_ms_per_step"), messages, get("final_mean_distance"), get("makespan_s"),
               min_sep, min_clear, get("violations"), ratio, per_step});
}

struct Cell {
  std::vector<double> steps_reached, ms_per_step, messages, ratio_reached, pushes_per_step;
  int trials = 0, reached = 0;
  std::int64_t violations = 0;
};

// Runs scripts/fig6_2.py with Debian's python3; a missing interpreter or matplotlib is a note,
// not an error (the CSVs are the result).
void draw_figure(const std::string& summary_csv, const std::string& png) {
  const char* py_env = std::getenv("RIPSNAV_PYTHON");  // tests point it at a missing file
  const std::string python = py_env ? py_env : "/usr/bin/python3";
  const std::string script = std::string(RIPSNAV_SCRIPTS_DIR) + "/fig6_2.py";
  if (access(python.c_str(), X_OK) != 0) {
    std::fprintf(stderr, "bench: note: %s not found; %s not drawn (install python3-matplotlib)\n",
                 python.c_str(), png.c_str());
    return;
  }
  const pid_t pid = spawn_program({python, script, summary_csv, png});
  const int rc = pid < 0 ? -1 : wait_child(pid).exit_code;
  // Exit code 3 is the script's own "no matplotlib" note, already printed.
  if (rc != 0 && rc != 3)
    std::fprintf(stderr, "bench: note: %s failed (exit %d); %s not drawn\n", script.c_str(), rc,
                 png.c_str());
}

// The grid of missions, and those still to run (all, unless --resume found some in results.csv);
// writes each mission's scenario.
struct Fig62Plan {
  std::vector<std::string> maps;
  std::vector<std::int64_t> counts;
  std::vector<Mission> grid, todo;
};

Fig62Plan plan_fig62(const Fig62Options& opt, const fs::path& dir, const std::string& results_path) {
  check_range("--trials", opt.trials, 1, 100000);
  check_range("--jobs", opt.jobs, 1, 256);
  check_range("--max-steps", opt.max_steps, 1, kMaxScenarioSteps);
  Fig62Plan plan;
  plan.counts = parse_int_list("--robots", opt.robots, 1, kMaxScenarioRobots);
  plan.maps = parse_name_list("--maps", opt.maps);
  std::map<std::string, int> dim_of;
  for (const auto& m : plan.maps) {
    const auto info = find_builtin(m);
    if (!info) {
      std::vector<std::string> names;
      for (const auto& b : builtin_maps()) names.emplace_back(b.name);
      std::string list;
      for (const auto& name : names) list += (list.empty() ? "" : ", ") + name;
      throw InputError("--maps", "expected built-in maps (" + list + "), got '" + m + "'");
    }
    dim_of[m] = info->dim;
  }

  fs::create_directories(dir / "runs");
  std::set<std::string> done;
  if (opt.resume) {
    if (const auto old = read_csv(results_path)) {
      if (join(old->header) != kResultsHeader)
        throw InputError(results_path, 1, "expected the header " + std::string(kResultsHeader));
      for (const auto& row : old->rows) done.insert(row_key(row));
    }
  }
  for (const auto& m : plan.maps)
    for (const auto n : plan.counts)
      for (std::int64_t t = 1; t <= opt.trials; ++t) plan.grid.push_back({m, n, t, opt.mode});
  for (const auto& m : plan.grid) {
    if (done.count(m.key())) continue;
    write_scenario((dir / "runs" / (m.key() + ".yaml")).string(),
                   fig_scenario(m, dim_of[m.map], opt));
    plan.todo.push_back(m);
  }
  return plan;
}

// Runs the missions to do as child processes, --jobs at a time, appending their rows to
// results.csv; false when interrupted.
bool run_fig62_missions(const Fig62Options& opt, const std::vector<std::string>& flags,
                        const fs::path& dir, const std::string& results_path,
                        const std::vector<Mission>& todo, std::vector<std::string>& failures) {
  // Fresh results unless resuming; rows are appended as missions end.
  const bool fresh = !opt.resume || !fs::exists(results_path);
  std::FILE* results = std::fopen(results_path.c_str(), fresh ? "w" : "a");
  if (!results) throw InputError(results_path, "cannot open file for writing");
  if (fresh) std::fprintf(results, "%s\n", kResultsHeader);
  std::fflush(results);

  Progress progress(isatty(STDERR_FILENO) != 0);
  SigintGuard guard;
  std::map<pid_t, Mission> running;
  std::size_t next = 0, finished = 0;
  auto show = [&](const std::string& last) {
    progress.line("bench fig6.2: " + std::to_string(finished) + "/" + std::to_string(todo.size()) +
                  " missions done, " + std::to_string(running.size()) + " running" +
                  (last.empty() ? "" : ", last " + last));
  };
  std::string last;
  while (running.size() > 0 || (next < todo.size() && !stop_requested())) {
    while (next < todo.size() && !stop_requested() &&
           static_cast<std::int64_t>(running.size()) < opt.jobs) {
      const Mission& m = todo[next++];
      const std::string base = (dir / "runs" / m.key()).string();
      fs::remove_all(base);  // a stale summary.json must not pass for this run's
      std::vector<std::string> args{"run",   base + ".yaml", "--out",      base,
                                    "--quiet", "--progress",   "never"};
      args.insert(args.end(), flags.begin(), flags.end());
      const pid_t pid = spawn_self(args, base + ".log", {"OMP_NUM_THREADS=1"});
      running.emplace(pid, m);
    }
    show(last);
    const ChildExit ex = wait_child(-1);
    const auto it = running.find(ex.pid);
    if (it == running.end()) continue;
    const Mission m = it->second;
    running.erase(it);
    ++finished;
    const std::string base = (dir / "runs" / m.key()).string();
    // Exit 0 or 1 (violation) with a summary is a mission that ran; anything else failed.
    const std::string row = (ex.exit_code == 0 || ex.exit_code == 1) ? result_row(m, base) : "";
    const bool interrupted = row.find(",interrupted,") != std::string::npos;
    if (row.empty()) {
      failures.push_back("bench: " + m.key() + " failed (exit " + std::to_string(ex.exit_code) +
                         "): " + last_line(base + ".log") + " (log: " + base + ".log)");
    } else if (!interrupted) {
      std::fprintf(results, "%s\n", row.c_str());
      std::fflush(results);
    }
    last = m.key();
    show(last);
  }
  std::fclose(results);
  progress.done();
  for (const auto& f : failures) std::fprintf(stderr, "%s\n", f.c_str());
  if (stop_requested()) {
    std::fprintf(stderr, "bench: interrupted; rerun with --resume to finish the grid\n");
    return false;
  }
  return true;
}

// summary.csv, slopes.csv and fig6_2.png of this grid; prints the slope table.
int summarize_fig62(const Fig62Options& opt, const fs::path& dir, const std::string& results_path,
                    const Fig62Plan& plan, const std::vector<std::string>& failures) {
  const auto& maps = plan.maps;
  const auto& counts = plan.counts;
  const auto& grid = plan.grid;
  // Summary over this grid only (results.csv may hold rows of a larger earlier grid).
  const auto all = read_csv(results_path);
  if (!all) throw InputError(results_path, "cannot read file");
  std::map<std::string, Cell> cells;
  std::set<std::string> in_grid;
  for (const auto& m : grid) in_grid.insert(m.key());
  std::set<std::string> seen;
  bool any_violation = false;
  for (const auto& row : all->rows) {
    const std::string key = row_key(row);
    if (!in_grid.count(key) || !seen.insert(key).second) continue;
    Cell& c = cells[row[0] + "-" + row[1]];
    ++c.trials;
    const auto v = to_double(row[14]);
    c.violations += v ? static_cast<std::int64_t>(*v) : 0;
    any_violation = any_violation || row[5] == "violation" || (v && *v > 0);
    // Steps count toward "steps to goal" only for missions that reached it.
    if (row[5] == "reached") {
      ++c.reached;
      if (const auto s = to_double(row[6])) c.steps_reached.push_back(*s);
      if (const auto ratio = to_double(row[15])) c.ratio_reached.push_back(*ratio);
    }
    if (const auto ms = to_double(row[8])) c.ms_per_step.push_back(*ms);
    if (const auto msg = to_double(row[9])) c.messages.push_back(*msg);
    if (const auto p = to_double(row[16])) c.pushes_per_step.push_back(*p);
  }
  auto mean_of = [](const std::vector<double>& v) {
    return v.empty() ? std::nullopt : std::optional<double>(mean(v));
  };
  std::string summary = std::string(kSummaryHeader) + "\n";
  std::map<std::string, std::vector<double>> xs, steps_y, ms_y, msg_x, msg_y;
  for (const auto& m : maps) {
    for (const auto n : counts) {
      Cell& c = cells[m + "-" + std::to_string(n)];
      // results.csv is in completion order; sorted values make the sums, and so summary.csv,
      // independent of it.
      for (auto* v :
           {&c.steps_reached, &c.ms_per_step, &c.messages, &c.ratio_reached, &c.pushes_per_step})
        std::sort(v->begin(), v->end());
      const auto steps_mean = mean_of(c.steps_reached), ms_mean = mean_of(c.ms_per_step);
      if (const auto msg_mean = mean_of(c.messages)) {
        msg_x[m].push_back(static_cast<double>(n));
        msg_y[m].push_back(*msg_mean);
      }
      summary +=
          join({m, std::to_string(n), std::to_string(c.trials), std::to_string(c.reached),
                std::to_string(c.violations), fmt(steps_mean), fmt(sample_std(c.steps_reached)),
                fmt(ms_mean), fmt(sample_std(c.ms_per_step)), fmt(mean_of(c.messages)),
                fmt(sample_std(c.messages)), fmt(mean_of(c.ratio_reached)),
                fmt(sample_std(c.ratio_reached)), fmt(mean_of(c.pushes_per_step)),
                fmt(sample_std(c.pushes_per_step))}) +
          "\n";
      if (steps_mean && ms_mean) {
        xs[m].push_back(static_cast<double>(n));
        steps_y[m].push_back(*steps_mean);
        ms_y[m].push_back(*ms_mean);
      }
    }
  }
  const std::string summary_path = (dir / "summary.csv").string();
  {
    std::ofstream f(summary_path);
    f << summary;
    if (!f) throw InputError(summary_path, "cannot write file");
  }

  std::string slopes = "map,quantity,slope\n";
  std::string table = "log-log slope against N (least squares)\n";
  char line[200];
  // Decentralized grids add the slope of the messages per robot per step.
  const bool dec = opt.mode == "decentralized";
  std::snprintf(line, sizeof line, "%-16s %10s %22s%s\n", "map", "steps", "compute_ms_per_step",
                dec ? "  messages_per_robot_per_step" : "");
  table += line;
  for (const auto& m : maps) {
    const auto s_steps = loglog_slope(xs[m], steps_y[m]);
    const auto s_ms = loglog_slope(xs[m], ms_y[m]);
    const auto s_msg = loglog_slope(msg_x[m], msg_y[m]);
    slopes += m + ",steps," + fmt(s_steps) + "\n" + m + ",compute_ms_per_step," + fmt(s_ms) + "\n";
    if (dec) slopes += m + ",messages_per_robot_per_step," + fmt(s_msg) + "\n";
    auto cell = [](std::optional<double> v) {
      char b[32];
      if (!v) return std::string("-");
      std::snprintf(b, sizeof b, "%.3f", *v);
      return std::string(b);
    };
    std::snprintf(line, sizeof line, "%-16s %10s %22s", m.c_str(), cell(s_steps).c_str(),
                  cell(s_ms).c_str());
    table += line;
    if (dec) {
      std::snprintf(line, sizeof line, " %28s", cell(s_msg).c_str());
      table += line;
    }
    table += "\n";
  }
  {
    std::ofstream f(dir / "slopes.csv");
    f << slopes;
    if (!f) throw InputError((dir / "slopes.csv").string(), "cannot write file");
  }
  draw_figure(summary_path, (dir / "fig6_2.png").string());
  write_stdout(table + dir.string() + "\n");
  if (!failures.empty()) return 1;
  return any_violation ? 1 : 0;
}

int run_fig62(const Fig62Options& opt) {
  check_mode(opt.mode);
  const auto flags = net_flags(opt.net, opt.mode == "decentralized");
  const fs::path dir(opt.out);
  const std::string results_path = (dir / "results.csv").string();
  const Fig62Plan plan = plan_fig62(opt, dir, results_path);
  std::vector<std::string> failures;
  if (!run_fig62_missions(opt, flags, dir, results_path, plan.todo, failures)) return kExitInterrupted;
  return summarize_fig62(opt, dir, results_path, plan, failures);
}

// ---------------------------------------------------------------------------------- scale

// Values of one numeric steps.csv column (empty when the column is missing).
std::vector<double> column_values(const std::optional<Csv>& csv, const std::string& name) {
  std::vector<double> out;
  if (!csv || csv->col(name) < 0) return out;
  const auto c = static_cast<std::size_t>(csv->col(name));
  for (const auto& row : csv->rows)
    if (const auto v = to_double(row[c])) out.push_back(v.value());
  return out;
}

struct ScaleRun {
  std::int64_t robots = 0;
  std::string mode, name;
};

// The scale.csv row of a finished mission, or {} when it failed (failure then says why).
std::vector<std::string> scale_row(const ScaleRun& run, int dim, bool certified,
                                   const std::string& base, const ChildExit& ex,
                                   std::string& failure) {
  const auto s = read_summary_fields(base + "/summary.json");
  const auto steps = read_csv(base + "/steps.csv");
  const auto ms = column_values(steps, "compute_ms");
  // Decentralized steps.csv has messages_per_robot per step; the median is robust to the few
  // steps that re-discover the team after a change.
  const auto msg = column_values(steps, "messages_per_robot");
  const auto pushes = column_values(steps, "pushes");
  const auto cert = column_values(steps, "certify_ms");
  // Per push: each step's planning time over its pushes (steps that pushed nothing left out).
  std::vector<double> per_push;
  for (std::size_t i = 0; i < ms.size() && i < pushes.size(); ++i)
    if (pushes[i] > 0) per_push.push_back(ms[i] / pushes[i]);
  const bool dec = run.mode == "decentralized";
  if (ex.exit_code != 0 || s.find("status") == s.end() || ms.empty() || (dec && msg.empty())) {
    failure = "bench: " + run.name + " failed (exit " + std::to_string(ex.exit_code) +
              "): " + last_line(base + ".log") + " (log: " + base + ".log)";
    return {};
  }
  return {std::to_string(run.robots),
          std::to_string(dim),
          run.mode,
          s.count("steps") ? s.at("steps") : "",
          fmt(quantile(ms, 0.5)),
          fmt(quantile(ms, 0.9)),
          fmt(static_cast<double>(ex.max_rss_kib) / 1024.0),
          dec ? fmt(quantile(msg, 0.5)) : "",
          pushes.empty() ? "" : fmt(mean(pushes)),
          per_push.empty() ? "" : fmt(quantile(per_push, 0.5)),
          certified && !cert.empty() ? fmt(quantile(cert, 0.5)) : ""};
}

// The printed table: the rows, the log-log slope of the median per mode, and with both modes
// the decentralized/centralized ratio of the median per N.
std::string scale_table(const std::vector<std::vector<std::string>>& rows) {
  std::string table;
  char line[200];
  const char* fmt_row = "%8s %4s %14s %6s %15s %12s %12s %28s %15s %15s %18s\n";
  std::snprintf(line, sizeof line, fmt_row, "robots", "dim", "mode", "steps", "step_ms_median",
                "step_ms_p90", "peak_rss_mb", "messages_per_robot_per_step", "pushes_per_step",
                "push_ms_median", "certify_ms_median");
  table += line;
  std::map<std::string, std::vector<double>> xs, medians;
  std::map<std::string, std::map<std::string, double>> by_n;  // robots -> mode -> median
  for (const auto& r : rows) {
    std::snprintf(line, sizeof line, fmt_row, r[0].c_str(), r[1].c_str(), r[2].c_str(),
                  r[3].c_str(), r[4].c_str(), r[5].c_str(), r[6].c_str(),
                  r[7].empty() ? "-" : r[7].c_str(), r[8].empty() ? "-" : r[8].c_str(),
                  r[9].empty() ? "-" : r[9].c_str(), r[10].empty() ? "-" : r[10].c_str());
    table += line;
    xs[r[2]].push_back(std::stod(r[0]));
    medians[r[2]].push_back(std::stod(r[4]));
    by_n[r[0]][r[2]] = std::stod(r[4]);
  }
  for (const auto& [mode, x] : xs) {
    if (const auto slope = loglog_slope(x, medians[mode])) {
      std::snprintf(line, sizeof line, "log-log slope of step_ms_median against N (%s): %.3f\n",
                    mode.c_str(), *slope);
      table += line;
    }
  }
  for (const auto& r : rows) {
    const auto& m = by_n[r[0]];
    if (r[2] != "decentralized" || !m.count("centralized") || m.at("centralized") <= 0) continue;
    std::snprintf(line, sizeof line, "N = %s: step_ms_median decentralized/centralized %.2f\n",
                  r[0].c_str(), m.at("decentralized") / m.at("centralized"));
    table += line;
  }
  return table;
}

int run_scale(const ScaleOptions& opt) {
  const auto modes = parse_modes(opt.mode);
  if (opt.dim != 2 && opt.dim != 3)
    throw InputError("--dim", "expected 2 or 3, got " + std::to_string(opt.dim));
  check_range("--steps", opt.steps, 1, kMaxScenarioSteps);
  const auto counts = parse_int_list("--robots", opt.robots, 1, kMaxScenarioRobots);
  check_pushes("--pushes", opt.pushes);
  const fs::path dir(opt.out);
  fs::create_directories(dir / "runs");

  // The map grows with the team so that the start region and the density stay thesis-like.
  auto scale_of = [&](std::int64_t n) {
    const double k = static_cast<double>(n);
    return opt.dim == 2 ? std::clamp(std::sqrt(k / 35.0), 1.0, kMaxGeneratorScale2)
                        : std::clamp(std::cbrt(k / 50.0), 1.0, kMaxGeneratorScale3);
  };
  const std::string map = opt.dim == 2 ? "thesis-sparse" : "3d-sparse";
  std::vector<ScaleRun> runs;
  for (const auto n : counts) {
    for (const auto& mode : modes) {
      const std::string name = std::to_string(opt.dim) + "d-" + std::to_string(n) + "-" + mode;
      char scale[40];
      std::snprintf(scale, sizeof scale, "%.17g", scale_of(n));
      write_scenario((dir / "runs" / (name + ".yaml")).string(),
                     "dim: " + std::to_string(opt.dim) + "\nmap: {builtin: " + map +
                         ", seed: 1, scale: " + scale + "}\nrobots: {count: " + std::to_string(n) +
                         ", seed: 1}\nheuristic: euclidean\nmode: " + mode +
                         "\nmax_steps: " + std::to_string(opt.steps) +
                         "\nplanner: {pushes: " + opt.pushes + "}\n");
      runs.push_back({n, mode, name});
    }
  }

  const std::string csv_path = (dir / "scale.csv").string();
  std::FILE* out = std::fopen(csv_path.c_str(), "w");
  if (!out) throw InputError(csv_path, "cannot open file for writing");
  std::fprintf(out, "%s\n", kScaleHeader);
  std::fflush(out);
  Progress progress(isatty(STDERR_FILENO) != 0);
  SigintGuard guard;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> failures;
  for (std::size_t i = 0; i < runs.size() && !stop_requested(); ++i) {
    const std::string base = (dir / "runs" / runs[i].name).string();
    progress.line("bench scale: N = " + std::to_string(runs[i].robots) + " " + runs[i].mode +
                  " (" + std::to_string(i + 1) + "/" + std::to_string(runs.size()) + ")");
    fs::remove_all(base);
    // One mission at a time: its timings and peak memory are its own.
    std::vector<std::string> args = {"run", base + ".yaml", "--out", base, "--quiet",
                                     "--progress", "never"};
    if (!opt.certify) args.push_back("--no-certify");
    if (runs[i].mode == "decentralized") args.insert(args.end(), {"--consensus", opt.consensus});
    const pid_t pid = spawn_self(args, base + ".log", {});
    const ChildExit ex = wait_child(pid);
    std::string failure;
    const auto row = scale_row(runs[i], opt.dim, opt.certify, base, ex, failure);
    if (row.empty()) {
      failures.push_back(failure);
      continue;
    }
    if (read_summary_fields(base + "/summary.json").at("status") == "interrupted") break;
    std::fprintf(out, "%s\n", join(row).c_str());
    std::fflush(out);
    rows.push_back(row);
  }
  std::fclose(out);
  progress.done();
  for (const auto& f : failures) std::fprintf(stderr, "%s\n", f.c_str());
  if (stop_requested()) {
    std::fprintf(stderr, "bench: interrupted\n");
    return kExitInterrupted;
  }
  write_stdout(scale_table(rows) + dir.string() + "\n");
  return failures.empty() ? 0 : 1;
}

}  // namespace

Command register_bench(CLI::App& parent) {
  auto fig = std::make_shared<Fig62Options>();
  auto sc = std::make_shared<ScaleOptions>();
  CLI::App* app = parent.add_subcommand("bench", "Run the thesis's experiment grids");
  app->require_subcommand(1);
  const auto fig61 = add_fig61(*app);  // listed first, as in the thesis

  CLI::App* f = app->add_subcommand(
      "fig6.2", "Thesis Fig. 6.2: maps x robot counts x trials; results, summary, slopes, figure");
  f->add_option("--trials", fig->trials, "Trials per map and count (robot seeds 1..T)")
      ->capture_default_str();
  f->add_option("--robots", fig->robots, "Robot counts, comma-separated")->capture_default_str();
  f->add_option("--maps", fig->maps, "Built-in maps, comma-separated")->capture_default_str();
  f->add_option("--mode", fig->mode, "centralized | decentralized")->capture_default_str();
  f->add_option("--latency", fig->net.latency,
                "Decentralized: message latency in simulated ms, const:MS | uniform:LO:HI | "
                "exp:MEAN (run's default uniform:0.1:1.0)");
  f->add_option("--loss", fig->net.loss,
                "Decentralized: probability that a message copy is lost (run's default 0)");
  f->add_option("--dup", fig->net.dup,
                "Decentralized: probability that a message copy arrives twice (run's default 0)");
  f->add_option("--consensus", fig->net.consensus,
                "Decentralized: tree (run's default) or flood (the thesis's scheme, for its "
                "messages panel); give each its own --out")
      ->check(CLI::IsMember({"tree", "flood"}));
  f->add_option("--heuristic", fig->heuristic, "geodesic | euclidean")
      ->check(CLI::IsMember({"geodesic", "euclidean"}))
      ->capture_default_str();
  f->add_option("--region", fig->region,
                "goal.region: auto (geodesic with the geodesic heuristic) | geodesic | ball")
      ->check(CLI::IsMember({"auto", "geodesic", "ball"}))
      ->capture_default_str();
  f->add_option("--jobs", fig->jobs, "Missions at a time")->capture_default_str();
  f->add_option("--out", fig->out, "Output folder")->capture_default_str();
  f->add_flag("--resume", fig->resume, "Skip missions that already have a row in results.csv");
  f->add_option("--max-steps", fig->max_steps, "Step limit per mission")->capture_default_str();

  CLI::App* s = app->add_subcommand(
      "scale", "Per-step planning time and peak memory of large teams on a scaled sparse map");
  s->add_option("--robots", sc->robots, "Robot counts, comma-separated")->capture_default_str();
  s->add_option("--dim", sc->dim, "2 (thesis-sparse) or 3 (3d-sparse)")->capture_default_str();
  s->add_option("--steps", sc->steps, "Steps per mission")->capture_default_str();
  s->add_option("--mode", sc->mode,
                "centralized | decentralized | centralized,decentralized (one row each)")
      ->capture_default_str();
  s->add_option("--consensus", sc->consensus,
                "Decentralized missions: tree convergecast or the thesis's flooding")
      ->check(CLI::IsMember({"tree", "flood"}))->capture_default_str();
  s->add_option("--pushes", sc->pushes, "planner.pushes of every mission: auto | N")
      ->capture_default_str();
  s->add_flag("--certify", sc->certify,
              "Certify every step and report the certificate's median (default: planner only)");
  s->add_option("--out", sc->out, "Output folder")->capture_default_str();

  const auto stress = add_stress(*app);
  const auto doors = add_doors(*app);
  CLI::App* f61 = app->get_subcommand("fig6.1");
  CLI::App* st = app->get_subcommand("stress");
  CLI::App* dr = app->get_subcommand("doors");
  return {app, [fig, sc, f, s, f61, st, dr, fig61, stress, doors]() {
            if (f->parsed()) return run_fig62(*fig);
            if (s->parsed()) return run_scale(*sc);
            if (f61->parsed()) return fig61();
            if (st->parsed()) return stress();
            if (dr->parsed()) return doors();
            return 2;  // require_subcommand(1) makes this unreachable
          }};
}

}  // namespace ripsnav::cli
