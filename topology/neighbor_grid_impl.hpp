// Implementation of NeighborGrid (included by neighbor_grid.hpp only).
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/assert.hpp"

namespace ripsnav {

namespace grid_detail {

// Cell coordinates are clamped to +-kMaxCell so that c +- 1 never overflows int64.
inline constexpr double kMaxCell = 2305843009213693952.0;  // 2^61
// Dense storage while #cells <= kDenseCellsPerPoint * N + kDenseCellsSlack.
inline constexpr double kDenseCellsPerPoint = 16.0;
inline constexpr double kDenseCellsSlack = 1024.0;

// floor for x >= 0 (NaN-free), clamped to kMaxCell; cheaper than std::floor without SSE4.1.
inline double floor_nonneg(double x) {
  if (!(x < kMaxCell)) return kMaxCell;
  return static_cast<double>(static_cast<std::int64_t>(x));
}

inline std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}

}  // namespace grid_detail

template <int D>
void NeighborGrid<D>::assign(std::span<const Vec<D>> pts, double cell) {
  RIPSNAV_ASSERT(std::isfinite(cell) && cell >= 0.0, "grid cell must be finite and >= 0");
  RIPSNAV_ASSERT(pts.size() < static_cast<std::size_t>(std::numeric_limits<int>::max()),
                 "too many points for int ids");
  const int n = static_cast<int>(pts.size());
  items_.clear();
  item_pts_.clear();
  item_cells_.clear();
  hashed_ = false;
  dims_.setZero();
  if (n == 0) {
    cell_ = cell > 0.0 ? cell : 1.0;
    inv_cell_ = 1.0 / cell_;
    cell_start_.assign(1, 0);
    return;
  }
  Vec<D> lo = pts[0], hi = pts[0];
  double mag = 0.0;
  for (const auto& p : pts) {
    RIPSNAV_ASSERT(p.allFinite(), "grid points must be finite");
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    mag = std::max(mag, p.cwiseAbs().maxCoeff());
  }
  // Cell coordinates are (q - origin) * (1 / cell), three roundings: at most 6 * 2^-53 mag (in
  // length units) per point. A margin of 2^-48 mag keeps two points within `cell` of each other
  // at most one cell apart; the relative 2^-40 covers the rounding of 1 / cell itself.
  cell_ = cell * (1.0 + 0x1p-40) + mag * 0x1p-48;
  if (!(cell_ >= 0x1p-1000)) cell_ = 1.0;  // cell 0 with all points at 0; keeps 1/cell finite
  inv_cell_ = 1.0 / cell_;
  origin_ = lo;

  double total = 1.0;
  for (int a = 0; a < D; ++a) {
    const double cells = std::min(grid_detail::floor_nonneg((hi[a] - lo[a]) * inv_cell_) + 1.0,
                                  grid_detail::kMaxCell);
    dims_[a] = static_cast<std::int64_t>(cells);
    total *= cells;
  }
  hashed_ = total > grid_detail::kDenseCellsPerPoint * n + grid_detail::kDenseCellsSlack;

  std::int64_t nkeys = 0;
  if (hashed_) {
    std::uint64_t buckets = 1;
    while (buckets < 2 * static_cast<std::uint64_t>(n)) buckets <<= 1;
    bucket_mask_ = buckets - 1;
    nkeys = static_cast<std::int64_t>(buckets);
  } else {
    nkeys = static_cast<std::int64_t>(total);
  }
  keys_.resize(n);
  for (int i = 0; i < n; ++i) keys_[i] = key(cell_of(pts[i]));
  // Counting sort by key; scanning ids in order keeps them ascending inside every cell. The
  // counts are shifted by one so that after placement cell_start_[k] is the start of cell k.
  cell_start_.assign(static_cast<std::size_t>(nkeys) + 2, 0);
  for (int i = 0; i < n; ++i) ++cell_start_[keys_[i] + 2];
  for (std::int64_t k = 0; k < nkeys; ++k) cell_start_[k + 2] += cell_start_[k + 1];
  items_.resize(n);
  item_pts_.resize(n);
  if (hashed_) item_cells_.resize(n);
  for (int i = 0; i < n; ++i) {
    const int t = cell_start_[keys_[i] + 1]++;
    items_[t] = i;
    item_pts_[t] = pts[i];
    if (hashed_) item_cells_[t] = cell_of(pts[i]);
  }
  cell_start_.pop_back();
}

template <int D>
Eigen::Matrix<std::int64_t, D, 1> NeighborGrid<D>::cell_of(const Vec<D>& q) const {
  Eigen::Matrix<std::int64_t, D, 1> c;
  for (int a = 0; a < D; ++a) {
    // Dense: anything two or more cells outside the grid maps to a cell whose 3^D block misses
    // the grid. Hashed: clamp to the representable range. Points and queries are finite.
    const double lo = hashed_ ? -grid_detail::kMaxCell : -2.0;
    const double hi = hashed_ ? grid_detail::kMaxCell : static_cast<double>(dims_[a]) + 1.0;
    const double x = std::clamp((q[a] - origin_[a]) * inv_cell_, lo, hi);
    std::int64_t t = static_cast<std::int64_t>(x);  // truncation; fix up to floor below
    t -= static_cast<double>(t) > x;
    c[a] = t;
  }
  return c;
}

template <int D>
std::int64_t NeighborGrid<D>::key(const Eigen::Matrix<std::int64_t, D, 1>& c) const {
  if (hashed_) {
    std::uint64_t h = 0x9e3779b97f4a7c15ULL;
    for (int a = 0; a < D; ++a) h = grid_detail::mix64(h ^ static_cast<std::uint64_t>(c[a]));
    return static_cast<std::int64_t>(h & bucket_mask_);
  }
  std::int64_t k = 0;
  for (int a = D - 1; a >= 0; --a) k = k * dims_[a] + c[a];
  return k;
}

template <int D>
template <class F>
void NeighborGrid<D>::visit_dense(const Eigen::Matrix<std::int64_t, D, 1>& c, F& f) const {
  Eigen::Matrix<std::int64_t, D, 1> lo, hi;
  for (int a = 0; a < D; ++a) {
    lo[a] = std::max<std::int64_t>(c[a] - 1, 0);
    hi[a] = std::min<std::int64_t>(c[a] + 1, dims_[a] - 1);
    if (lo[a] > hi[a]) return;
  }
  // Cells along axis 0 are adjacent in memory: one contiguous item range per row.
  auto row = [&](std::int64_t base) {
    const int from = cell_start_[base + lo[0]];
    const int to = cell_start_[base + hi[0] + 1];
    for (int t = from; t < to; ++t) f(items_[t], item_pts_[t]);
  };
  if constexpr (D == 2) {
    for (std::int64_t y = lo[1]; y <= hi[1]; ++y) row(y * dims_[0]);
  } else {
    static_assert(D == 3, "NeighborGrid supports D = 2, 3");
    for (std::int64_t z = lo[2]; z <= hi[2]; ++z)
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y) row((z * dims_[1] + y) * dims_[0]);
  }
}

template <int D>
template <class F>
void NeighborGrid<D>::visit_hashed(const Eigen::Matrix<std::int64_t, D, 1>& c, F& f) const {
  constexpr int kCells = D == 2 ? 9 : 27;
  for (int m = 0; m < kCells; ++m) {
    Eigen::Matrix<std::int64_t, D, 1> cc = c;
    int r = m;
    for (int a = 0; a < D; ++a, r /= 3) cc[a] += r % 3 - 1;
    const std::int64_t b = key(cc);
    for (int t = cell_start_[b]; t < cell_start_[b + 1]; ++t)
      if (item_cells_[t] == cc) f(items_[t], item_pts_[t]);
  }
}

template <int D>
template <class F>
void NeighborGrid<D>::for_each_candidate_point(const Vec<D>& q, F&& f) const {
  if (items_.empty()) return;
  const auto c = cell_of(q);
  if (hashed_)
    visit_hashed(c, f);
  else
    visit_dense(c, f);
}

template <int D>
template <class F>
void NeighborGrid<D>::for_each_candidate(const Vec<D>& q, F&& f) const {
  for_each_candidate_point(q, [&f](int j, const Vec<D>&) { f(j); });
}

}  // namespace ripsnav
