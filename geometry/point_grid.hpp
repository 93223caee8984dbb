// Spatial index of points (robot centres, sensing-edge midpoints) for the exact body questions of
// the planner (2r separation, sight lines blocked by bodies, moves passing other bodies), the
// sensing scene and occupancy(). Cells of size `cell`, sorted keys: no hashing, no per-query
// allocation. The grid only proposes candidates; every answer is decided exactly.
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
  // Ids are positions in `pos`, which must outlive the grid's use (it is not copied).
  void build(std::span<const Vec<D>> pos, double cell);
  // Cell sized for about two points per cell over their bounding box (for callers without a
  // natural cell size, e.g. the sensing scene).
  void build(std::span<const Vec<D>> pos);

  // Calls f(k) for every indexed body whose cell overlaps the box [lo, hi].
  template <class F>
  void for_each_in_box(const Vec<D>& lo, const Vec<D>& hi, F&& f) const {
    walk(cell_of(lo), cell_of(hi), [&](int k) {
      f(k);
      return false;
    });
  }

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

  // Capsule queries for long segments: the capsule of radius c >= 0 around [a,b] is covered by
  // up to 8 boxes (clearance.hpp's detail::for_each_piece_box), so a long thin capsule does not
  // pull in its whole bounding box.
  // A superset of the ids whose centre may be within c of [a,b], ascending and unique (out is
  // cleared first): every body whose centre lies in one of the boxes.
  void candidates(const Vec<D>& a, const Vec<D>& b, double c,
                  std::vector<std::uint32_t>& out) const;
  // No centre outside `exclude` lies at distance < c from [a,b] (exactly c is clear). Exact.
  bool segment_clear(const Vec<D>& a, const Vec<D>& b, std::span<const int> exclude,
                     double c) const;
  // Some centre outside `exclude` lies at distance <= c from [a,b] (a closed ball of radius c
  // around it touches the segment). Exact.
  bool segment_touches(const Vec<D>& a, const Vec<D>& b, std::span<const int> exclude,
                       double c) const;

 private:
  using Cell = Eigen::Matrix<std::int64_t, D, 1>;
  Cell cell_of(const Vec<D>& p) const;
  static std::uint64_t key_of(const Cell& c);
  // Visits the bodies of cells c0..c1 (first axis fastest, ascending id within a cell) until
  // stop(k) returns true; returns whether it did.
  template <class F>
  bool walk(const Cell& c0, const Cell& c1, F&& stop) const;
  // stop(k) for the bodies whose centre lies in a box of the capsule cover, until it returns
  // true; a body in several boxes may be visited more than once.
  template <class F>
  bool walk_capsule(const Vec<D>& a, const Vec<D>& b, double c, F&& stop) const;

  double cell_ = 1.0;
  std::span<const Vec<D>> pos_;
  Vec<D> lo_ = Vec<D>::Zero(), hi_ = Vec<D>::Zero();  // bounding box of pos_ (if non-empty)
  std::vector<std::uint64_t> keys_;  // sorted cell keys, one per body
  std::vector<int> ids_;             // body ids in key order (ascending within a cell)
  std::vector<std::pair<std::uint64_t, int>> kv_;
  // Rebuilding with the same cell after few points changed cell (a push moves one path) merges
  // the changed entries into the sorted arrays instead of sorting them all: the same arrays.
  bool rebuild_changed(double cell);
  std::vector<std::uint64_t> key_of_id_;  // [id] its cell key at the last build
  std::vector<std::uint8_t> changed_flag_;
  std::vector<std::uint64_t> merged_keys_;
  std::vector<int> merged_ids_;
};

template <int D>
template <class F>
bool PointGrid<D>::walk(const Cell& c0, const Cell& c1, F&& stop) const {
  // The first axis is the key's lowest field, so a row of cells c0[0]..c1[0] is one run of
  // consecutive keys: one binary search per row (from where the last row ended), not per cell.
  // The visiting order is that of the cells one by one.
  Cell c = c0;
  auto from = keys_.begin();
  while (true) {
    c[0] = c0[0];
    const std::uint64_t k0 = key_of(c);
    c[0] = c1[0];
    const std::uint64_t k1 = key_of(c);
    auto it = std::lower_bound(from, keys_.end(), k0);
    for (; it != keys_.end() && *it <= k1; ++it)
      if (stop(ids_[static_cast<std::size_t>(it - keys_.begin())])) return true;
    from = it;
    int d = 1;
    for (; d < D; ++d) {
      if (c[d] < c1[d]) {
        ++c[d];
        break;
      }
      c[d] = c0[d];
    }
    if (d == D) return false;
  }
}

}  // namespace ripsnav
