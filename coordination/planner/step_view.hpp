// What every phase of a planning step reads: the definitions, the world, the heuristic and the
// positions. Planner::plan() makes one per step; no phase keeps it.
#pragma once
#include <cstddef>
#include <span>

#include "coordination/mission/defs.hpp"
#include "coordination/mission/environment.hpp"
#include "coordination/mission/heuristic.hpp"

namespace ripsnav::planner_detail {

// Below these sizes a parallel region costs more than it saves (and oversubscribed machines,
// e.g. parallel benchmark jobs, pay for every thread wake-up).
inline constexpr std::size_t kParallelEdges = 8192, kParallelChecks = 256;

template <int D>
struct StepView {
  const PlannerDef& def;
  const RobotDef& robot;
  Environment<D>& env;
  const GoalHeuristic<D>& h;
  std::span<const Vec<D>> pos;
};

}  // namespace ripsnav::planner_detail
