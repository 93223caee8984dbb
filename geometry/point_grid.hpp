// Spatial index of points (robot centres, sensing-edge midpoints) for the planner's exact body questions (2r separation, sight lines
// blocked by bodies, moves passing other bodies). Cells of size `cell`, sorted keys: no hashing, no
// per-query allocation.
#pragma once
#include <algorithm>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "geometry/types.hpp"

namespace ripsnav {

template <int D>
class PointGrid {
 public:
  void build(std::span<const Vec<D>> pos, double cell);

  // Calls f(k) for every indexed body whose cell overlaps the box [lo, hi].
  template <class F>
  void for_each_in_box(const Vec<D>& lo, const Vec<D>& hi, F&& f) const;

  // Some body k (k != skip_a, k != skip_b) with ||p - pos_k|| < c, decided exactly.
  bool any_closer_than(const Vec<D>& p, double c, int skip_a = -1, int skip_b = -1) const {
    return closer_than(p, c, skip_a, skip_b) >= 0;
  }
  // The first such body in the grid's order (cells, then ascending id), or -1.
  int closer_than(const Vec<D>& p, double c, int skip_a = -1, int skip_b = -1) const;
  // Some body k (not skipped, not flagged in `ignore` if non-empty) whose centre is at distance
  // <= c (touching: strict=false) or < c (strict=true) from segment [a,b], decided exactly.
  bool segment_near_body(const Vec<D>& a, const Vec<D>& b, double c, bool strict, int skip_a,
                         int skip_b, std::span<const std::uint8_t> ignore = {}) const;

 private:
  using Cell = Eigen::Matrix<std::int64_t, D, 1>;
  Cell cell_of(const Vec<D>& p) const;
  static std::uint64_t key_of(const Cell& c);

  double cell_ = 1.0;
  std::span<const Vec<D>> pos_;
  std::vector<std::uint64_t> keys_;  // sorted cell keys, one per body
  std::vector<int> ids_;             // body ids in key order (ascending within a cell)
  std::vector<std::pair<std::uint64_t, int>> kv_;
};

template <int D>
template <class F>
void PointGrid<D>::for_each_in_box(const Vec<D>& lo, const Vec<D>& hi, F&& f) const {
  const Cell c0 = cell_of(lo), c1 = cell_of(hi);
  Cell c = c0;
  while (true) {
    const std::uint64_t k = key_of(c);
    auto it = std::lower_bound(keys_.begin(), keys_.end(), k);
    for (; it != keys_.end() && *it == k; ++it) f(ids_[static_cast<std::size_t>(it - keys_.begin())]);
    int d = 0;
    for (; d < D; ++d) {
      if (c[d] < c1[d]) {
        ++c[d];
        break;
      }
      c[d] = c0[d];
    }
    if (d == D) break;
  }
}

}  // namespace ripsnav
