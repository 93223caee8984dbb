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

// Lexicographic order of coordinates (exact): a push moves robots onto places exactly, and
// phases find a place again by it.
template <int D>
bool coords_less(const Vec<D>& p, const Vec<D>& q) {
  for (int d = 0; d < D; ++d)
    if (p[d] != q[d]) return p[d] < q[d];
  return false;
}

template <int D>
struct StepView {
  const PlannerDef& def;
  const RobotDef& robot;
  Environment<D>& env;
  const GoalHeuristic<D>& h;
  std::span<const Vec<D>> pos;
};

}  // namespace ripsnav::planner_detail
