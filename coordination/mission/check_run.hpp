// Re-verifies a run folder step by step with the certificate (coordination/mission/certificate.hpp),
// from world.json, trajectory.csv, paths.csv and R, r from summary.json ("radius",
// "robot_radius"), independently of any planner: what `ripsnav check` and the bindings call.
// Files are streamed, so a malformed row after the first violation is not reported. Per-component
// connectivity is implied when summary.json says "partitioned". Robots inserted at step s
// (trajectory rows from step s on, the next ids) start that step where their first move of it
// starts, else where they are after it.
#pragma once
#include <string>

#include "coordination/mission/certificate.hpp"

namespace ripsnav {

struct RunCheck {
  bool clean = true;
  int steps = 0;   // steps after the initial configuration (up to the violation's)
  int robots = 0;  // at the end (or at the violation)
  Violation violation;  // when !clean
  std::string line;     // "clean: N steps, M robots" or "violation at step ...", with '\n'
};

// InputError (maps/input_error.hpp) names the file and line of a missing or malformed input.
RunCheck check_run_folder(const std::string& dir, bool per_component = false);

}  // namespace ripsnav
