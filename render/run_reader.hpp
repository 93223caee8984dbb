// Reads a run folder (written by the mission runner) for rendering: world.json, summary.json,
// trajectory.csv, steps.csv, paths.csv and, when present, pushes.csv (every push of a step; without
// it only push 0, from steps.csv, is known). Only the selected trajectory steps and the plans and
// moves that their frames show are kept, so long runs stream through in bounded memory.
//
// Columns are found by header name (unknown extra columns are ignored). Readers accept LF or
// CRLF, a UTF-8 BOM and blank lines; numbers are parsed strictly. Every problem is an InputError
// naming the file and, where it applies, the 1-based line: "RUN/steps.csv:7: expected ...".
#pragma once
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "geometry/types.hpp"
#include "maps/world_json.hpp"

namespace ripsnav::render {

struct StepSelection {
  int from = 0;
  std::optional<int> to;  // inclusive; default: the last step
  int every = 1;          // >= 1
};

struct RunSummary {
  std::string status;  // e.g. "reached"; "" when absent
  std::string mode;    // e.g. "centralized"
  int dim = 2;
  double R = 0;  // communication radius
  double r = 0;  // robot body radius
  double delta = 0;
  Vec3 goal = Vec3::Zero();  // z = 0 in 2D
  double goal_radius = 0;
  std::optional<int> steps;  // planning steps of the whole run, when recorded
  int trajectory_every =
      1;  // trajectory.csv: step 0, multiples of it, the last step (0: first, last)
};

// One trajectory step. Positions always have three coordinates (z = 0 in 2D).
struct RobotFrame {
  int step = 0;
  double clock_s = 0;  // schedule time at the end of the step: the sum of duration_s up to it
  std::vector<Vec3> pos;
  std::vector<bool> failed;
};

// One push of a step's plan: its frontier node, tail and path.
struct PushRow {
  std::string frontier_kind;
  std::optional<Vec3> frontier;           // absent when the row has no finite frontier
  int tail = -1;                          // -1: none
  std::vector<int> fence, viewers, path;  // path runs tail -> head
};

// Row k of steps.csv: planned on trajectory step k-1; its moves produced trajectory step k. The
// PushRow part is push 0 (steps.csv's columns); `later` holds pushes 1, 2, ... from pushes.csv.
struct PlanRow : PushRow {
  int step = 0;
  std::vector<PushRow> later;
  double start_s = 0;     // schedule time at the step's start: the sum of the earlier duration_s
  double duration_s = 0;  // the step's schedule length (every move ends by then)

  int num_pushes() const { return 1 + int(later.size()); }
  const PushRow& push(int j) const { return j == 0 ? *this : later[std::size_t(j - 1)]; }
};

// A row of paths.csv. The robot stands at `from` until t_start (seconds from the step's start),
// moves at constant speed and stands at `to` from t_end on.
struct MoveRow {
  int push = 0;
  int order = 0;
  int robot = 0;
  Vec3 from = Vec3::Zero(), to = Vec3::Zero();
  double t_start = 0, t_end = 0;
};

struct RunData {
  std::string dir;
  int dim = 2;
  int num_robots = 0;
  int last_step = 0;  // the last complete step read (reading stops after --to)
  RunSummary summary;
  std::optional<AnyWorld> world;              // always set by read_run
  std::vector<RobotFrame> frames;             // the selected steps, ascending
  std::map<int, PlanRow> plans;               // keyed by row step (frame step + 1)
  std::map<int, std::vector<MoveRow>> moves;  // keyed by step, in execution order
};

// Reads and validates everything the selected frames need. Throws InputError (also for a
// selection that picks no step: "--from: ...").
RunData read_run(const std::string& dir, const StepSelection& sel = {});

}  // namespace ripsnav::render
