// Phase 5 of a planning step: the sequential push of a path (tail first) checked for bodies of
// radius r against obstacles, the bodies still in place and the ones that already arrived.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "coordination/mission/move.hpp"
#include "coordination/planner/step_view.hpp"
#include "geometry/point_grid.hpp"

namespace ripsnav::planner_detail {

template <int D>
struct PushCheck {
  void reset(std::size_t n) { moved.assign(n, 0); }
  // The moves of pushing path[k] to path[k + 1]'s place and the head to f, from the tail, when
  // every one is clear (bodies: the robots at s.pos); else false and no moves.
  bool push_clear(const StepView<D>& s, const PointGrid<D>& bodies, const std::vector<int>& path,
                  const Vec<D>& f, std::vector<Move<D>>& moves);

  std::vector<std::uint8_t> moved;  // robots of the push being checked that already moved (scratch)
};

}  // namespace ripsnav::planner_detail
