// Uniform grid with cell size R for fixed-radius neighbour search in O(N * degree).
#pragma once
#include <span>
#include <vector>

#include "geometry/types.hpp"

namespace ripsnav {

template <int D>
class NeighborGrid {
 public:
  NeighborGrid() = default;
  NeighborGrid(std::span<const Vec<D>> pts, double cell);
  // Calls f(j) for every point j (any id, including i itself if the query is a point of the set)
  // in the 3^D cells around q. The caller applies the exact `within` test.
  template <class F>
  void for_each_candidate(const Vec<D>& q, F&& f) const;

  double cell() const { return cell_; }

 private:
  std::int64_t key(const Eigen::Matrix<std::int64_t, D, 1>& c) const;
  Eigen::Matrix<std::int64_t, D, 1> cell_of(const Vec<D>& q) const;

  double cell_ = 1.0;
  Vec<D> origin_ = Vec<D>::Zero();
  Eigen::Matrix<std::int64_t, D, 1> dims_ = Eigen::Matrix<std::int64_t, D, 1>::Zero();
  std::vector<int> cell_start_;  // CSR over cells, size = #cells + 1
  std::vector<int> items_;       // point ids, ascending within each cell
};

}  // namespace ripsnav

#include "topology/neighbor_grid_impl.hpp"
