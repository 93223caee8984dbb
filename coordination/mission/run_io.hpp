// Run-folder CSVs: trajectory.csv (positions and states per step) and paths.csv (the moves of the
// sequential push per step). Writers stream and flush after every step, so a run folder of an
// interrupted mission is readable up to its last complete step.
//
// trajectory.csv   step,robot,x,y[,z],state
//   Every step lists robots 0..N-1 in ascending order; steps are 0,1,2,... without gaps; N never
//   decreases (robots inserted at step s are listed from step s on, with the next ids; failed
//   robots stay, with state `failed`). state is `active` or `failed`. Step 0 is the initial
//   configuration.
// paths.csv        step,push,order,robot,from_x,from_y[,from_z],to_x,to_y[,to_z],t_start,t_end
//   The moves of step s (s >= 1) lead from trajectory step s-1 to trajectory step s. Rows come in
//   the sequential order: push 0, 1, ... without gaps, and within a push `order` 0, 1, ... (head
//   first, tail last). The robot stands at `from` until t_start (seconds from the step's start),
//   moves at constant speed and stands at `to` from t_end on. Steps appear in ascending order; a
//   step without moves has no rows.
// Doubles are written as %.17g (locale independent), so they read back bit-identical.
// Readers accept LF or CRLF, a UTF-8 BOM and blank lines; numbers are parsed strictly (finite,
// whole field). Every problem is an InputError with the 1-based line.
#pragma once
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include "coordination/mission/move.hpp"
#include "geometry/types.hpp"

namespace ripsnav {

enum class RobotState : std::uint8_t { Active, Failed };

template <int D>
struct TrajectoryStep {
  int step = 0;
  int line = 0;  // line of the step's first row (for error messages)
  std::vector<Vec<D>> positions;
  std::vector<RobotState> state;
};

template <int D>
struct StepMoves {
  int step = 0;
  std::vector<Move<D>> moves;  // in sequential order, with push and times
  std::vector<int> lines;      // line of each move's row
};

// 2 or 3 from the header of trajectory.csv or paths.csv; InputError if it is neither format.
int run_csv_dimension(const std::string& path);

namespace detail {
// Line source shared by the readers: BOM, CRLF and blank lines handled, line numbers tracked.
class CsvLines {
 public:
  explicit CsvLines(const std::string& path);
  bool next(std::string& line);  // false at end of file
  int line_no() const { return line_no_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ifstream in_;
  int line_no_ = 0;
};
}  // namespace detail

template <int D>
class TrajectoryReader {
 public:
  // Opens the file and checks the header; InputError if missing or malformed.
  explicit TrajectoryReader(const std::string& path);
  // Reads the next complete step; false at end of file. InputError on malformed rows.
  bool next(TrajectoryStep<D>& out);
  int num_robots() const { return num_robots_; }  // of the last step read, else -1

 private:
  bool read_row();  // fills pending_; false at end of file
  struct Row {
    int step = 0, robot = 0, line = 0;
    Vec<D> p = Vec<D>::Zero();
    RobotState state = RobotState::Active;
  };
  detail::CsvLines lines_;
  Row pending_;
  bool has_pending_ = false;
  bool done_ = false;
  int next_step_ = 0;
  int num_robots_ = -1;
};

template <int D>
class PathsReader {
 public:
  explicit PathsReader(const std::string& path);
  // Reads all rows of the next step that has moves; false at end of file.
  bool next(StepMoves<D>& out);

 private:
  bool read_row();
  struct Row {
    int step = 0, order = 0, line = 0;
    Move<D> move;
  };
  detail::CsvLines lines_;
  Row pending_;
  bool has_pending_ = false;
  int last_step_ = 0;
};

// Whole-file convenience readers.
template <int D>
std::vector<TrajectoryStep<D>> read_trajectory(const std::string& path);
template <int D>
std::vector<StepMoves<D>> read_paths(const std::string& path);

// Streaming writers; the constructor writes the header (InputError if the file cannot be
// created). write_step() writes one step and flushes. Steps must be written in the documented
// order (RIPSNAV_ASSERT): trajectory steps 0,1,2,...; paths steps ascending and >= 1.
template <int D>
class TrajectoryWriter {
 public:
  explicit TrajectoryWriter(const std::string& path);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;
  void write_step(int step, std::span<const Vec<D>> positions, std::span<const RobotState> state);

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
  int next_step_ = 0;
  int num_robots_ = -1;
};

template <int D>
class PathsWriter {
 public:
  explicit PathsWriter(const std::string& path);
  ~PathsWriter();
  PathsWriter(const PathsWriter&) = delete;
  PathsWriter& operator=(const PathsWriter&) = delete;
  void write_step(int step, std::span<const Move<D>> moves);

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
  int last_step_ = 0;
};

}  // namespace ripsnav
