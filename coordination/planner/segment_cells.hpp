// The sensing segments of a configuration by grid cell, for feasible()'s "does the new body cut a
// sensing segment" test. Scanning every edge of every robot within R/2 + r of a candidate costs a
// whole team's edges per candidate in a cluster; a cell lists only the segments whose box, grown
// by `grow`, overlaps it. The grid only proposes: every answer is still decided exactly.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "geometry/types.hpp"
#include "topology/graph.hpp"

namespace ripsnav::planner_detail {

template <int D>
class SegmentCells {
 public:
  // Indexes each edge v-w of g once, as the segment pos[v]-pos[w]. Cells of about `cell` (larger
  // when the team's box would need too many). Storage is reused from build to build.
  void build(std::span<const Vec<D>> pos, const CsrGraph& g, double grow, double cell);
  // Every segment whose distance to p is <= grow (exactly) is listed, each once, in ascending
  // (v, w) order; others may be listed too.
  std::span<const std::array<int, 2>> near(const Vec<D>& p) const;
  // What the index was built for (feasible() checks that it is used with the same positions).
  const Vec<D>* positions() const { return pos_; }
  std::size_t segments() const { return segments_; }

 private:
  int cell_of(int axis, double x) const;  // monotone in x, clamped to the grid
  std::size_t flat(const std::array<int, D>& c) const;

  const Vec<D>* pos_ = nullptr;
  std::size_t segments_ = 0;
  Vec<D> lo_ = Vec<D>::Zero();
  double inv_ = 1.0;
  std::array<int, D> n_{};
  std::vector<std::uint32_t> start_;          // CSR: cell c lists items_[start_[c] .. start_[c+1])
  std::vector<std::array<int, 2>> items_;     // segment ends
  std::vector<std::array<int, 2 * D>> span_;  // scratch: [segment] its cell range per axis
  std::vector<std::array<int, 2>> ends_;      // scratch: [segment] v, w
};

}  // namespace ripsnav::planner_detail
