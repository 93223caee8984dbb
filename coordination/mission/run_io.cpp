#include "coordination/mission/run_io.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <string_view>

#include "geometry/assert.hpp"
#include "maps/input_error.hpp"
#include "maps/points_csv.hpp"

namespace ripsnav {
namespace {

bool is_blank(char c) { return c == ' ' || c == '\t'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

// Quoted, printable-ASCII, truncated echo of user text for one-line messages.
std::string echo(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  for (std::size_t i = 0; i < s.size() && i < kMax; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  if (s.size() > kMax) out += "...";
  return out + "'";
}

struct Field {
  std::string_view text;  // trimmed
  int col = 0;            // 1-based column of the untrimmed field start
};

std::vector<Field> split_fields(std::string_view line) {
  std::vector<Field> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
    out.push_back({trim(line.substr(start, end - start)), static_cast<int>(start) + 1});
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? "," : "") + names[i];
  return s;
}

std::vector<std::string> trajectory_columns(int dim) {
  std::vector<std::string> c = {"step", "robot", "x", "y"};
  if (dim == 3) c.push_back("z");
  c.push_back("state");
  return c;
}

std::vector<std::string> paths_columns(int dim) {
  static constexpr std::array<const char*, 3> kAxis = {"x", "y", "z"};
  std::vector<std::string> c = {"step", "push", "order", "robot"};
  for (const char* end : {"from_", "to_"}) {
    for (int i = 0; i < dim; ++i) c.push_back(std::string(end) + kAxis[i]);
  }
  c.push_back("t_start");
  c.push_back("t_end");
  return c;
}

bool header_is(std::string_view line, const std::vector<std::string>& cols) {
  const auto fields = split_fields(line);
  if (fields.size() != cols.size()) return false;
  for (std::size_t i = 0; i < cols.size(); ++i) {
    if (fields[i].text != cols[i]) return false;
  }
  return true;
}

// Reads the header line and checks it against `cols`; `what` names the format in the message.
void expect_header(detail::CsvLines& lines, const std::vector<std::string>& cols, int dim) {
  std::string line;
  if (!lines.next(line)) {
    throw InputError(lines.path(), "empty file, expected header '" + join(cols) + "'");
  }
  if (!header_is(line, cols)) {
    throw InputError(
        lines.path(), lines.line_no(),
        "expected header '" + join(cols) + "' (" + std::to_string(dim) + "D), got " + echo(line));
  }
}

// Non-negative decimal integer, whole field.
int parse_index(const Field& f, const char* name, const detail::CsvLines& lines) {
  int v = -1;
  const char* b = f.text.data();
  const char* e = b + f.text.size();
  const auto [ptr, ec] = std::from_chars(b, e, v);
  if (f.text.empty() || ec != std::errc() || ptr != e || v < 0) {
    throw InputError(
        lines.path(), lines.line_no(), f.col,
        std::string("expected a non-negative integer for ") + name + ", got " + echo(f.text));
  }
  return v;
}

double parse_coord(const Field& f, const std::string& name, const detail::CsvLines& lines) {
  const ParsedNumber n = parse_number(f.text);
  if (!n.ok() || std::abs(n.value) > kMaxAbsCoordinate) {
    const char* why = !n.ok() && n.status == NumberStatus::NotFinite ? "a finite number"
                      : n.ok()                                       ? "a number within 1e12"
                                                                     : "a number";
    throw InputError(lines.path(), lines.line_no(), f.col,
                     std::string("expected ") + why + " for " + name + ", got " + echo(f.text));
  }
  return n.value;
}

std::vector<Field> row_fields(const std::string& line, const std::vector<std::string>& cols,
                              const detail::CsvLines& lines) {
  auto fields = split_fields(line);
  if (fields.size() != cols.size()) {
    throw InputError(lines.path(), lines.line_no(),
                     "expected " + std::to_string(cols.size()) + " fields (" + join(cols) +
                         "), got " + std::to_string(fields.size()));
  }
  return fields;
}

void append_double(std::string& out, double v) {
  RIPSNAV_ASSERT(std::isfinite(v), "run_io writes finite coordinates only");
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 17);
  out.append(buf, r.ptr);
}

std::FILE* open_for_writing(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw InputError(path, "cannot create file");
  return f;
}

void write_flush(std::FILE* f, const std::string& text, const std::string& path) {
  if (std::fwrite(text.data(), 1, text.size(), f) != text.size() || std::fflush(f) != 0) {
    throw InputError(path, "write failed");
  }
}

}  // namespace

namespace detail {

CsvLines::CsvLines(const std::string& path) : path_(path), in_(path, std::ios::binary) {
  if (!in_) throw InputError(path, "cannot open file");
}

bool CsvLines::next(std::string& line) {
  while (std::getline(in_, line)) {
    ++line_no_;
    if (line_no_ == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!trim(line).empty()) return true;
  }
  if (in_.bad()) throw InputError(path_, line_no_, "read failed");
  return false;
}

}  // namespace detail

int run_csv_dimension(const std::string& path) {
  detail::CsvLines lines(path);
  std::string line;
  if (!lines.next(line)) throw InputError(path, "empty file, expected a header");
  for (int d : {2, 3}) {
    if (header_is(line, trajectory_columns(d)) || header_is(line, paths_columns(d))) return d;
  }
  throw InputError(path, lines.line_no(),
                   "expected header '" + join(trajectory_columns(2)) + "' or '" +
                       join(paths_columns(2)) + "' (or their 3D forms), got " + echo(line));
}

// ---- trajectory.csv ----

template <int D>
TrajectoryReader<D>::TrajectoryReader(const std::string& path) : lines_(path) {
  expect_header(lines_, trajectory_columns(D), D);
}

template <int D>
bool TrajectoryReader<D>::read_row() {
  static const auto cols = trajectory_columns(D);
  std::string line;
  has_pending_ = lines_.next(line);
  if (!has_pending_) return false;
  const auto f = row_fields(line, cols, lines_);
  pending_.line = lines_.line_no();
  pending_.step = parse_index(f[0], "step", lines_);
  pending_.robot = parse_index(f[1], "robot", lines_);
  for (int i = 0; i < D; ++i) pending_.p[i] = parse_coord(f[2 + i], cols[2 + i], lines_);
  const Field& s = f[2 + D];
  if (s.text == "active") {
    pending_.state = RobotState::Active;
  } else if (s.text == "failed") {
    pending_.state = RobotState::Failed;
  } else {
    throw InputError(lines_.path(), pending_.line, s.col,
                     "expected state 'active' or 'failed', got " + echo(s.text));
  }
  return true;
}

template <int D>
bool TrajectoryReader<D>::next(TrajectoryStep<D>& out) {
  if (done_) return false;
  if (!has_pending_ && !read_row()) {
    if (next_step_ == 0) throw InputError(lines_.path(), "expected at least one step, got none");
    done_ = true;
    return false;
  }
  const std::string& path = lines_.path();
  if (pending_.step != next_step_) {
    throw InputError(path, pending_.line,
                     "expected step " + std::to_string(next_step_) + ", got step " +
                         std::to_string(pending_.step));
  }
  out.step = next_step_;
  out.line = pending_.line;
  out.positions.clear();
  out.state.clear();
  int last_line = pending_.line;
  while (has_pending_ && pending_.step == next_step_) {
    // Robots that join (insert events) take the next ids, so a step may list more robots.
    const int expected = static_cast<int>(out.positions.size());
    if (pending_.robot != expected) {
      throw InputError(path, pending_.line,
                       "expected robot " + std::to_string(expected) + ", got robot " +
                           std::to_string(pending_.robot));
    }
    out.positions.push_back(pending_.p);
    out.state.push_back(pending_.state);
    last_line = pending_.line;
    read_row();
  }
  if (num_robots_ >= 0 && static_cast<int>(out.positions.size()) < num_robots_) {
    throw InputError(path, last_line,
                     "step " + std::to_string(next_step_) + " ends after " +
                         std::to_string(out.positions.size()) + " robots, expected at least " +
                         std::to_string(num_robots_) + " (robots never leave a trajectory)");
  }
  num_robots_ = static_cast<int>(out.positions.size());
  ++next_step_;
  return true;
}

template <int D>
std::vector<TrajectoryStep<D>> read_trajectory(const std::string& path) {
  TrajectoryReader<D> reader(path);
  std::vector<TrajectoryStep<D>> out;
  TrajectoryStep<D> s;
  while (reader.next(s)) out.push_back(s);
  return out;
}

template <int D>
TrajectoryWriter<D>::TrajectoryWriter(const std::string& path)
    : path_(path), f_(open_for_writing(path)) {
  write_flush(f_, join(trajectory_columns(D)) + "\n", path_);
}

template <int D>
TrajectoryWriter<D>::~TrajectoryWriter() {
  if (f_) std::fclose(f_);
}

template <int D>
void TrajectoryWriter<D>::write_step(int step, std::span<const Vec<D>> positions,
                                     std::span<const RobotState> state) {
  RIPSNAV_ASSERT(step >= next_step_, "trajectory steps are written in increasing order");
  RIPSNAV_ASSERT(positions.size() == state.size() && !positions.empty(),
                 "one state per robot, at least one robot");
  RIPSNAV_ASSERT(static_cast<int>(positions.size()) >= num_robots_,
                 "robots never leave a trajectory (inserted ones are appended)");
  num_robots_ = static_cast<int>(positions.size());
  std::string text;
  const std::string prefix = std::to_string(step) + ",";
  for (std::size_t i = 0; i < positions.size(); ++i) {
    text += prefix;
    text += std::to_string(i);
    for (int k = 0; k < D; ++k) {
      text += ',';
      append_double(text, positions[i][k]);
    }
    text += state[i] == RobotState::Active ? ",active\n" : ",failed\n";
  }
  write_flush(f_, text, path_);
  ++next_step_;
}

// ---- paths.csv ----

template <int D>
PathsReader<D>::PathsReader(const std::string& path) : lines_(path) {
  expect_header(lines_, paths_columns(D), D);
}

template <int D>
bool PathsReader<D>::read_row() {
  static const auto cols = paths_columns(D);
  std::string line;
  has_pending_ = lines_.next(line);
  if (!has_pending_) return false;
  const auto f = row_fields(line, cols, lines_);
  pending_.line = lines_.line_no();
  pending_.step = parse_index(f[0], "step", lines_);
  pending_.move.push = parse_index(f[1], "push", lines_);
  pending_.order = parse_index(f[2], "order", lines_);
  pending_.move.robot = parse_index(f[3], "robot", lines_);
  for (int i = 0; i < D; ++i) {
    pending_.move.from[i] = parse_coord(f[4 + i], cols[4 + i], lines_);
    pending_.move.to[i] = parse_coord(f[4 + D + i], cols[4 + D + i], lines_);
  }
  pending_.move.t_start = parse_coord(f[4 + 2 * D], "t_start", lines_);
  pending_.move.t_end = parse_coord(f[5 + 2 * D], "t_end", lines_);
  if (pending_.step < 1) {
    throw InputError(lines_.path(), pending_.line, f[0].col,
                     "expected step >= 1 (moves of step s lead from step s-1 to s), got 0");
  }
  return true;
}

template <int D>
bool PathsReader<D>::next(StepMoves<D>& out) {
  if (!has_pending_ && !read_row()) return false;
  if (pending_.step <= last_step_) {
    throw InputError(lines_.path(), pending_.line,
                     "expected step > " + std::to_string(last_step_) +
                         " (steps ascend, each step's rows together), got step " +
                         std::to_string(pending_.step));
  }
  out.step = pending_.step;
  out.moves.clear();
  out.lines.clear();
  int push = 0, order = 0;  // the next row's expected push and order
  while (has_pending_ && pending_.step == out.step) {
    if (!out.moves.empty() && pending_.move.push == push + 1) {
      ++push;  // the next push starts
      order = 0;
    }
    if (pending_.move.push != push || pending_.order != order) {
      throw InputError(lines_.path(), pending_.line,
                       "expected push " + std::to_string(push) + " order " + std::to_string(order) +
                           (order > 0 ? " (or push " + std::to_string(push + 1) + " order 0)" : "") +
                           ", got push " + std::to_string(pending_.move.push) + " order " +
                           std::to_string(pending_.order));
    }
    ++order;
    out.moves.push_back(pending_.move);
    out.lines.push_back(pending_.line);
    read_row();
  }
  last_step_ = out.step;
  return true;
}

template <int D>
std::vector<StepMoves<D>> read_paths(const std::string& path) {
  PathsReader<D> reader(path);
  std::vector<StepMoves<D>> out;
  StepMoves<D> s;
  while (reader.next(s)) out.push_back(s);
  return out;
}

template <int D>
PathsWriter<D>::PathsWriter(const std::string& path) : path_(path), f_(open_for_writing(path)) {
  write_flush(f_, join(paths_columns(D)) + "\n", path_);
}

template <int D>
PathsWriter<D>::~PathsWriter() {
  if (f_) std::fclose(f_);
}

template <int D>
void PathsWriter<D>::write_step(int step, std::span<const Move<D>> moves) {
  RIPSNAV_ASSERT(step > last_step_, "paths steps ascend and start at 1");
  std::string text;
  int order = 0;
  for (std::size_t i = 0; i < moves.size(); ++i) {
    RIPSNAV_ASSERT(moves[i].robot >= 0, "move of a valid robot");
    if (i > 0 && moves[i].push != moves[i - 1].push) {
      RIPSNAV_ASSERT(moves[i].push == moves[i - 1].push + 1, "pushes ascend without gaps");
      order = 0;
    }
    text += std::to_string(step) + ',' + std::to_string(moves[i].push) + ',' +
            std::to_string(order++) + ',' + std::to_string(moves[i].robot);
    for (const Vec<D>* p : {&moves[i].from, &moves[i].to}) {
      for (int k = 0; k < D; ++k) {
        text += ',';
        append_double(text, (*p)[k]);
      }
    }
    for (const double t : {moves[i].t_start, moves[i].t_end}) {
      text += ',';
      append_double(text, t);
    }
    text += '\n';
  }
  write_flush(f_, text, path_);
  last_step_ = step;
}

template class TrajectoryReader<2>;
template class TrajectoryReader<3>;
template class TrajectoryWriter<2>;
template class TrajectoryWriter<3>;
template class PathsReader<2>;
template class PathsReader<3>;
template class PathsWriter<2>;
template class PathsWriter<3>;
template std::vector<TrajectoryStep<2>> read_trajectory<2>(const std::string&);
template std::vector<TrajectoryStep<3>> read_trajectory<3>(const std::string&);
template std::vector<StepMoves<2>> read_paths<2>(const std::string&);
template std::vector<StepMoves<3>> read_paths<3>(const std::string&);

}  // namespace ripsnav
