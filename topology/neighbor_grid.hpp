// Uniform grid with cell size R for fixed-radius neighbour search in O(N * degree).
//
// Cells are stored CSR-style with point ids ascending inside each cell. When the bounding box
// would need more than ~16 cells per point (sparse or huge coordinate ranges) the grid switches to
// hashing: cell coordinates are hashed into ~2N buckets and a query filters the bucket by the exact
// cell coordinates, so the visited set is the same as in the dense grid. Cell coordinates are
// clamped to +-2^61 (monotone, so neighbouring points stay in neighbouring cells).
//
// Robustness: the effective cell (cell()) is slightly larger than requested, by a margin that
// covers the rounding of (q - origin) / cell for |q| up to the largest point coordinate, so every
// pair of points within the requested distance lands in adjacent cells. Queries far outside the
// points' coordinate range get the same guarantee only up to that rounding.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "geometry/types.hpp"

namespace ripsnav {

template <int D>
class NeighborGrid {
 public:
  NeighborGrid() = default;
  NeighborGrid(std::span<const Vec<D>> pts, double cell) { assign(pts, cell); }
  // Rebuilds for a new point set, reusing the storage of the previous one.
  void assign(std::span<const Vec<D>> pts, double cell);
  // Calls f(j) for every point j (any id, including i itself if the query is a point of the set)
  // in the 3^D cells around q. The caller applies the exact `within` test.
  template <class F>
  void for_each_candidate(const Vec<D>& q, F&& f) const;
  // Same candidates, calling f(j, p_j) with the point read from the grid's cell-ordered copy
  // (contiguous per row of cells, so scans do not jump around the caller's array).
  template <class F>
  void for_each_candidate_point(const Vec<D>& q, F&& f) const;

  // Effective cell size (>= the requested one, see the header comment).
  double cell() const { return cell_; }
  // True when the grid uses hashed buckets instead of a dense array of cells.
  bool hashed() const { return hashed_; }

 private:
  std::int64_t key(const Eigen::Matrix<std::int64_t, D, 1>& c) const;
  Eigen::Matrix<std::int64_t, D, 1> cell_of(const Vec<D>& q) const;
  template <class F>
  void visit_dense(const Eigen::Matrix<std::int64_t, D, 1>& c, F& f) const;
  template <class F>
  void visit_hashed(const Eigen::Matrix<std::int64_t, D, 1>& c, F& f) const;

  double cell_ = 1.0;
  double inv_cell_ = 1.0;
  Vec<D> origin_ = Vec<D>::Zero();
  Eigen::Matrix<std::int64_t, D, 1> dims_ = Eigen::Matrix<std::int64_t, D, 1>::Zero();
  std::vector<int> cell_start_;   // CSR over cells, size = #cells + 1
  std::vector<int> items_;        // point ids, ascending within each cell
  std::vector<Vec<D>> item_pts_;  // coordinates of items_[t]
  bool hashed_ = false;
  std::uint64_t bucket_mask_ = 0;  // hashed: #buckets - 1 (power of two)
  std::vector<Eigen::Matrix<std::int64_t, D, 1>> item_cells_;  // hashed: cell of items_[t]
  std::vector<std::int64_t> keys_;  // construction scratch, kept for reuse
};

}  // namespace ripsnav

#include "topology/neighbor_grid_impl.hpp"
