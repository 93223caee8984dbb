#include "render/run_reader.hpp"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>
#include <unordered_map>

#include "maps/input_error.hpp"
#include "maps/points_csv.hpp"

namespace ripsnav::render {
namespace {

namespace fs = std::filesystem;

std::string quote(std::string_view s) {
  std::string out = "'";
  for (const char c : s.substr(0, 60)) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 32 || u == 127) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  if (s.size() > 60) out += "...";
  return out + "'";
}

std::string fmt_g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t p = s.find(sep, start);
    out.push_back(trim(s.substr(start, p == std::string_view::npos ? p : p - start)));
    if (p == std::string_view::npos) return out;
    start = p + 1;
  }
}

std::optional<long long> parse_int(std::string_view s) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  long long v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

// Line source: BOM, CRLF and blank lines handled, 1-based line numbers.
class CsvFile {
 public:
  CsvFile(const std::string& path, const std::string& label) : label_(label), in_(path) {
    if (!fs::exists(path)) throw InputError(label, "missing file (every run folder has it)");
    if (!in_) throw InputError(label, "cannot open file");
  }
  bool next(std::string& line) {
    while (std::getline(in_, line)) {
      ++line_no_;
      if (line_no_ == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (trim(line).empty()) continue;
      return true;
    }
    if (in_.bad()) throw InputError(label_, line_no_, "read failed");
    return false;
  }
  int line() const { return line_no_; }
  const std::string& label() const { return label_; }

  [[noreturn]] void fail(const std::string& msg) const { throw InputError(label_, line_no_, msg); }

 private:
  std::string label_;
  std::ifstream in_;
  int line_no_ = 0;
};

// Header columns by name; `required` must all be present.
class Columns {
 public:
  Columns(CsvFile& f, const std::vector<std::string>& required, const std::string& expected) {
    std::string header;
    if (!f.next(header))
      throw InputError(f.label(), 1, "empty file, expected the header " + expected);
    const auto names = split(header, ',');
    for (std::size_t i = 0; i < names.size(); ++i) index_[std::string(names[i])] = int(i);
    for (const auto& r : required) {
      if (!index_.count(r)) f.fail("expected the header " + expected + " (no column '" + r + "')");
    }
  }
  bool has(const std::string& name) const { return index_.count(name) > 0; }
  int operator[](const std::string& name) const { return index_.at(name); }

 private:
  std::unordered_map<std::string, int> index_;
};

std::string_view field(const CsvFile& f, const std::vector<std::string_view>& row, int col,
                       const char* name) {
  if (col >= int(row.size())) {
    f.fail("expected a value for " + std::string(name) + " (row has " + std::to_string(row.size()) +
           " fields)");
  }
  return row[std::size_t(col)];
}

double number(const CsvFile& f, const std::vector<std::string_view>& row, int col,
              const char* name) {
  const std::string_view s = field(f, row, col, name);
  const ParsedNumber n = parse_number(s);
  if (!n.ok()) f.fail(std::string("expected a finite number for ") + name + ", got " + quote(s));
  return n.value;
}

long long integer(const CsvFile& f, const std::vector<std::string_view>& row, int col,
                  const char* name) {
  const std::string_view s = field(f, row, col, name);
  const auto v = parse_int(s);
  if (!v) f.fail(std::string("expected an integer for ") + name + ", got " + quote(s));
  return *v;
}

std::vector<int> id_list(const CsvFile& f, const std::vector<std::string_view>& row, int col,
                         const char* name, int n) {
  std::vector<int> out;
  const std::string_view s = field(f, row, col, name);
  if (s.empty()) return out;
  for (const std::string_view part : split(s, ';')) {
    const auto v = parse_int(part);
    if (!v || *v < 0 || *v >= n) {
      f.fail(std::string("expected robot ids in 0..") + std::to_string(n - 1) +
             " joined by ';' for " + name + ", got " + quote(part));
    }
    out.push_back(int(*v));
  }
  return out;
}

std::string join(const std::string& dir, const char* name) {
  return (fs::path(dir) / name).string();
}

// --- summary.json ------------------------------------------------------------------------------

const nlohmann::json& need(const nlohmann::json& j, const std::string& label, const char* key,
                           const char* what) {
  const auto it = j.find(key);
  if (it == j.end())
    throw InputError(label, std::string("expected key '") + key + "' (" + what + ")");
  return *it;
}

double need_number(const nlohmann::json& j, const std::string& label, const char* key,
                   const char* what) {
  const nlohmann::json& v = need(j, label, key, what);
  if (!v.is_number()) throw InputError(label, std::string("expected '") + key + "' to be " + what);
  return v.get<double>();
}

RunSummary read_summary(const std::string& path, const std::string& label, int world_dim) {
  if (!fs::exists(path)) {
    throw InputError(label,
                     "missing file (it is written when the mission ends; did the run finish?)");
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    const std::size_t pos = std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
    const int line = 1 + int(std::count(text.begin(), text.begin() + std::ptrdiff_t(pos), '\n'));
    throw InputError(label, line, "expected valid JSON (" + std::string(e.what()) + ")");
  }
  if (!j.is_object()) throw InputError(label, 1, "expected a JSON object");
  RunSummary s;
  const nlohmann::json& dim = need(j, label, "dim", "2 or 3");
  if (!dim.is_number_integer() || (dim.get<int>() != 2 && dim.get<int>() != 3)) {
    throw InputError(label, "expected 'dim' to be 2 or 3");
  }
  s.dim = dim.get<int>();
  if (s.dim != world_dim) {
    throw InputError(label, "expected dim " + std::to_string(world_dim) +
                                " (as in world.json), got " + std::to_string(s.dim));
  }
  s.R = need_number(j, label, "radius", "a number > 0");
  if (!(s.R > 0)) throw InputError(label, "expected 'radius' to be a number > 0");
  s.r = need_number(j, label, "robot_radius", "a number >= 0");
  if (!(s.r >= 0)) throw InputError(label, "expected 'robot_radius' to be a number >= 0");
  s.delta = need_number(j, label, "delta", "a number in (0, radius/2)");
  if (!(s.delta > 0 && s.delta < s.R / 2)) {
    throw InputError(label, "expected 'delta' to be a number in (0, radius/2)");
  }
  const nlohmann::json& goal = need(j, label, "goal", "an array of dim numbers");
  if (!goal.is_array() || int(goal.size()) != s.dim ||
      !std::all_of(goal.begin(), goal.end(), [](const auto& v) { return v.is_number(); })) {
    throw InputError(label,
                     "expected 'goal' to be an array of " + std::to_string(s.dim) + " numbers");
  }
  for (int i = 0; i < s.dim; ++i) s.goal[i] = goal[std::size_t(i)].get<double>();
  if (j.contains("goal_radius")) {
    s.goal_radius = need_number(j, label, "goal_radius", "a number >= 0");
    if (!(s.goal_radius >= 0))
      throw InputError(label, "expected 'goal_radius' to be a number >= 0");
  }
  if (j.contains("steps") && j["steps"].is_number_integer()) s.steps = j["steps"].get<int>();
  if (j.contains("status") && j["status"].is_string()) s.status = j["status"].get<std::string>();
  if (j.contains("mode") && j["mode"].is_string()) s.mode = j["mode"].get<std::string>();
  if (j.contains("trajectory_every")) {
    const auto& e = j["trajectory_every"];
    if (!e.is_number_integer() || e.get<int>() < 0)
      throw InputError(label, "expected 'trajectory_every' to be an integer >= 0");
    s.trajectory_every = e.get<int>();
  }
  return s;
}

// --- trajectory.csv -----------------------------------------------------------------------------

bool selected(int step, const StepSelection& sel) {
  return step >= sel.from && (!sel.to || step <= *sel.to) && (step - sel.from) % sel.every == 0;
}

// The step that may follow `prev` in trajectory.csv (-1: none yet).
bool next_step_ok(const RunSummary& s, int prev, long long step) {
  const int k = s.trajectory_every;
  if (k == 1 || prev < 0) return step == prev + 1;
  return step > prev && ((k > 0 && step % k == 0) || (s.steps && step == *s.steps));
}

void read_trajectory(RunData& run, const StepSelection& sel) {
  const std::string label = join(run.dir, "trajectory.csv");
  CsvFile f(label, label);
  const bool three = run.dim == 3;
  const std::string expected = three ? "step,robot,x,y,z,state" : "step,robot,x,y,state";
  std::vector<std::string> req = {"step", "robot", "x", "y", "state"};
  if (three) req.push_back("z");
  const Columns cols(f, req, expected);
  if (!three && cols.has("z"))
    f.fail("expected the header " + expected + " (world.json is 2D, got a z column)");
  const int c_step = cols["step"], c_robot = cols["robot"], c_x = cols["x"], c_y = cols["y"],
            c_state = cols["state"], c_z = three ? cols["z"] : -1;

  std::string line;
  RobotFrame cur;
  cur.step = -1;
  int n = -1;      // robots of the previous step (inserted robots append ids: never fewer)
  int expect = 0;  // next robot id in the current step
  int step_line = 0;
  auto finish_step = [&](bool complete) {
    if (cur.step < 0) return;
    if (n < 0) n = expect;
    if (expect < n) {
      if (!complete) return;  // an interrupted run may end inside a step: drop it
      throw InputError(label, step_line,
                       "expected " + std::to_string(n) + " robots in step " +
                           std::to_string(cur.step) + ", got " + std::to_string(expect));
    }
    n = expect;
    run.last_step = cur.step;
    if (selected(cur.step, sel)) run.frames.push_back(cur);
  };
  while (f.next(line)) {
    const auto row = split(line, ',');
    const long long step = integer(f, row, c_step, "step");
    const long long robot = integer(f, row, c_robot, "robot");
    if (step != cur.step) {
      if (!next_step_ok(run.summary, cur.step, step)) {
        f.fail(run.summary.trajectory_every == 1
                   ? "expected step " + std::to_string(cur.step + 1) +
                         " (steps run 0,1,2,... without gaps), got " + std::to_string(step)
                   : "expected step 0, a multiple of trajectory_every (" +
                         std::to_string(run.summary.trajectory_every) +
                         ") or the last step after " + std::to_string(cur.step) + ", got " +
                         std::to_string(step));
      }
      finish_step(true);
      if (sel.to && step > *sel.to) {
        cur.step = -1;
        break;  // nothing later is shown
      }
      cur.step = int(step);
      cur.pos.clear();
      cur.failed.clear();
      expect = 0;
      step_line = f.line();
    }
    if (robot != expect) {
      f.fail("expected robot " + std::to_string(expect) + " (every step lists robots 0.." +
             (n >= 0 ? std::to_string(n - 1) : std::string("N-1")) + " in order), got " +
             std::to_string(robot));
    }
    ++expect;
    Vec3 p(number(f, row, c_x, "x"), number(f, row, c_y, "y"),
           three ? number(f, row, c_z, "z") : 0.0);
    const std::string_view st = field(f, row, c_state, "state");
    if (st != "active" && st != "failed")
      f.fail("expected state 'active' or 'failed', got " + quote(st));
    cur.pos.push_back(p);
    cur.failed.push_back(st == "failed");
  }
  finish_step(false);
  if (n <= 0) throw InputError(label, f.line(), "expected at least one complete step with robots");
  run.num_robots = n;
}

// --- steps.csv and pushes.csv ---------------------------------------------------------------

// The push columns of a steps.csv or pushes.csv row.
PushRow read_push(const CsvFile& f, const std::vector<std::string_view>& row, const Columns& cols,
                  int dim, int n) {
  PushRow p;
  p.frontier_kind = std::string(field(f, row, cols["frontier_kind"], "frontier_kind"));
  Vec3 fr = Vec3::Zero();
  bool finite = true;
  const char* names[] = {"frontier_x", "frontier_y", "frontier_z"};
  for (int d = 0; d < dim; ++d) {
    const std::string_view s = field(f, row, cols[names[d]], names[d]);
    const ParsedNumber v = parse_number(s);
    if (v.ok()) {
      fr[d] = v.value;
    } else if (s.empty() || v.status == NumberStatus::NotFinite) {
      finite = false;  // no frontier this step
    } else {
      f.fail(std::string("expected a number (or empty) for ") + names[d] + ", got " + quote(s));
    }
  }
  if (finite) p.frontier = fr;
  const long long tail = integer(f, row, cols["tail"], "tail");
  if (tail < -1 || tail >= n)
    f.fail("expected tail in -1.." + std::to_string(n - 1) + ", got " + std::to_string(tail));
  p.tail = int(tail);
  p.fence = id_list(f, row, cols["fence"], "fence", n);
  p.viewers = id_list(f, row, cols["viewers"], "viewers", n);
  p.path = id_list(f, row, cols["path"], "path", n);
  return p;
}

std::vector<std::string> push_columns(int dim, std::vector<std::string> cols) {
  for (const char* c :
       {"frontier_kind", "frontier_x", "frontier_y", "tail", "fence", "viewers", "path"})
    cols.push_back(c);
  if (dim == 3) cols.push_back("frontier_z");
  return cols;
}

void read_steps(RunData& run, const std::vector<int>& wanted) {
  const std::string label = join(run.dir, "steps.csv");
  CsvFile f(label, label);
  const bool three = run.dim == 3;
  const Columns cols(
      f, push_columns(run.dim, {"step", "duration_s"}),
      three
          ? "step,frontier_kind,frontier_x,frontier_y,frontier_z,tail,...,duration_s,...,fence,"
            "viewers,path"
          : "step,frontier_kind,frontier_x,frontier_y,tail,...,duration_s,...,fence,viewers,path");
  std::string line;
  long long prev = 0;
  double clock = 0;  // schedule time at the start of this row's step
  std::size_t next_frame = 0;
  while (f.next(line)) {
    const auto row = split(line, ',');
    const long long step = integer(f, row, cols["step"], "step");
    if (step <= prev)
      f.fail("expected steps ascending from 1, got " + std::to_string(step) + " after " +
             std::to_string(prev));
    prev = step;
    const double duration = number(f, row, cols["duration_s"], "duration_s");
    if (!(duration >= 0))
      f.fail("expected duration_s >= 0, got " + quote(row[std::size_t(cols["duration_s"])]));
    // Frames of the steps before this row end at the current clock.
    for (; next_frame < run.frames.size() && run.frames[next_frame].step < step; ++next_frame)
      run.frames[next_frame].clock_s = clock;
    const double start = clock;
    clock += duration;
    if (!std::binary_search(wanted.begin(), wanted.end(), int(step))) {
      if (!wanted.empty() && step > wanted.back()) break;
      continue;
    }
    PlanRow p;
    static_cast<PushRow&>(p) = read_push(f, row, cols, run.dim, run.num_robots);
    p.step = int(step);
    p.start_s = start;
    p.duration_s = duration;
    run.plans[p.step] = std::move(p);
  }
  for (; next_frame < run.frames.size(); ++next_frame) run.frames[next_frame].clock_s = clock;
}

// Pushes 1, 2, ... of the kept plans. Optional: without the file every step has push 0 only.
void read_pushes(RunData& run, const std::vector<int>& wanted) {
  const std::string label = join(run.dir, "pushes.csv");
  if (!fs::exists(label)) return;
  CsvFile f(label, label);
  const Columns cols(f, push_columns(run.dim, {"step", "push"}),
                     run.dim == 3 ? "step,push,frontier_kind,frontier_x,frontier_y,frontier_z,"
                                    "tail,path_length,fence,viewers,path"
                                  : "step,push,frontier_kind,frontier_x,frontier_y,tail,"
                                    "path_length,fence,viewers,path");
  std::string line;
  long long prev_step = 0, prev_push = -1;
  while (f.next(line)) {
    const auto row = split(line, ',');
    const long long step = integer(f, row, cols["step"], "step");
    const long long push = integer(f, row, cols["push"], "push");
    if (step < prev_step || step < 1)
      f.fail("expected steps ascending from 1, got " + std::to_string(step));
    if (step != prev_step) prev_push = -1;
    if (push != prev_push + 1) {
      f.fail("expected push " + std::to_string(prev_push + 1) + " (0,1,2,... within a step), got " +
             std::to_string(push));
    }
    prev_step = step;
    prev_push = push;
    if (!std::binary_search(wanted.begin(), wanted.end(), int(step))) {
      if (!wanted.empty() && step > wanted.back()) break;
      continue;
    }
    const auto it = run.plans.find(int(step));
    if (it == run.plans.end())
      f.fail("expected a step that steps.csv has a row for, got " + std::to_string(step));
    PushRow p = read_push(f, row, cols, run.dim, run.num_robots);
    if (push > 0) it->second.later.push_back(std::move(p));  // push 0 is steps.csv's row
  }
}

// --- paths.csv ----------------------------------------------------------------------------------

void read_paths(RunData& run, const std::vector<int>& wanted) {
  const std::string label = join(run.dir, "paths.csv");
  CsvFile f(label, label);
  const bool three = run.dim == 3;
  std::vector<std::string> req = {"step",   "push", "order", "robot",   "from_x",
                                  "from_y", "to_x", "to_y",  "t_start", "t_end"};
  if (three) {
    req.push_back("from_z");
    req.push_back("to_z");
  }
  // Run folders from before timed schedules have no push, t_start and t_end columns.
  const Columns cols(f, req,
                     three ? "step,push,order,robot,from_x,from_y,from_z,to_x,to_y,to_z,t_start,"
                             "t_end"
                           : "step,push,order,robot,from_x,from_y,to_x,to_y,t_start,t_end");
  std::string line;
  long long prev_step = 0, prev_push = 0, prev_order = -1;
  while (f.next(line)) {
    const auto row = split(line, ',');
    const long long step = integer(f, row, cols["step"], "step");
    const long long push = integer(f, row, cols["push"], "push");
    const long long order = integer(f, row, cols["order"], "order");
    if (step < prev_step || step < 1)
      f.fail("expected steps ascending from 1, got " + std::to_string(step));
    if (step != prev_step) {
      prev_push = 0;
      prev_order = -1;
    }
    // Sequential order: push 0, 1, ... without gaps, order 0, 1, ... within each push.
    const bool next_push = push == prev_push + 1 && prev_order >= 0 && order == 0;
    if (!next_push && (push != prev_push || order != prev_order + 1)) {
      f.fail("expected push " + std::to_string(prev_push) + " order " +
             std::to_string(prev_order + 1) +
             (prev_order >= 0 ? " or push " + std::to_string(prev_push + 1) + " order 0" : "") +
             " (pushes 0,1,2,... and orders 0,1,2,... within each), got push " +
             std::to_string(push) + " order " + std::to_string(order));
    }
    prev_step = step;
    prev_push = push;
    prev_order = order;
    if (!std::binary_search(wanted.begin(), wanted.end(), int(step))) {
      if (!wanted.empty() && step > wanted.back()) break;
      continue;
    }
    MoveRow m;
    m.push = int(push);
    m.order = int(order);
    const long long robot = integer(f, row, cols["robot"], "robot");
    if (robot < 0 || robot >= run.num_robots) {
      f.fail("expected robot in 0.." + std::to_string(run.num_robots - 1) + ", got " +
             std::to_string(robot));
    }
    m.robot = int(robot);
    m.from =
        Vec3(number(f, row, cols["from_x"], "from_x"), number(f, row, cols["from_y"], "from_y"),
             three ? number(f, row, cols["from_z"], "from_z") : 0.0);
    m.to = Vec3(number(f, row, cols["to_x"], "to_x"), number(f, row, cols["to_y"], "to_y"),
                three ? number(f, row, cols["to_z"], "to_z") : 0.0);
    m.t_start = number(f, row, cols["t_start"], "t_start");
    m.t_end = number(f, row, cols["t_end"], "t_end");
    if (!(m.t_start >= 0 && m.t_end >= m.t_start)) {
      f.fail("expected 0 <= t_start <= t_end, got t_start " +
             quote(row[std::size_t(cols["t_start"])]) + " and t_end " +
             quote(row[std::size_t(cols["t_end"])]));
    }
    // Frames sample the step over [0, duration_s]: a later move would be cut short.
    const auto plan = run.plans.find(int(step));
    if (plan != run.plans.end() && m.t_end > plan->second.duration_s) {
      f.fail("expected t_end <= the step's duration_s in steps.csv (" +
             fmt_g(plan->second.duration_s) + "), got " + quote(row[std::size_t(cols["t_end"])]));
    }
    run.moves[int(step)].push_back(m);
  }
}

}  // namespace

RunData read_run(const std::string& dir, const StepSelection& sel) {
  if (sel.every < 1)
    throw InputError("--every", "expected an integer >= 1, got " + std::to_string(sel.every));
  if (sel.from < 0)
    throw InputError("--from", "expected a step >= 0, got " + std::to_string(sel.from));
  if (sel.to && *sel.to < sel.from) {
    throw InputError("--to", "expected a step >= --from (" + std::to_string(sel.from) + "), got " +
                                 std::to_string(*sel.to));
  }
  if (!fs::is_directory(dir)) throw InputError(dir, "expected a run folder (directory not found)");
  RunData run;
  run.dir = dir;
  const std::string world_path = join(dir, "world.json");
  if (!fs::exists(world_path))
    throw InputError(world_path, "missing file (every run folder has it)");
  run.world = read_world_json(world_path);
  run.dim = std::holds_alternative<World2>(*run.world) ? 2 : 3;
  run.summary = read_summary(join(dir, "summary.json"), join(dir, "summary.json"), run.dim);
  read_trajectory(run, sel);
  if (run.frames.empty()) {
    throw InputError(sel.from > run.last_step ? "--from" : "--to",
                     "expected a step range that meets the trajectory's steps 0.." +
                         std::to_string(run.last_step));
  }
  std::vector<int> wanted;
  for (const RobotFrame& fr : run.frames) wanted.push_back(fr.step + 1);
  read_steps(run, wanted);
  read_pushes(run, wanted);
  read_paths(run, wanted);
  return run;
}

}  // namespace ripsnav::render
