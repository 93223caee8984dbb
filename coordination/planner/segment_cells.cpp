#include "coordination/planner/segment_cells.hpp"

#include <algorithm>
#include <cmath>

namespace ripsnav::planner_detail {

template <int D>
int SegmentCells<D>::cell_of(int axis, double x) const {
  const double t = (x - lo_[axis]) * inv_;
  if (!(t >= 0)) return 0;
  if (t >= n_[static_cast<std::size_t>(axis)]) return n_[static_cast<std::size_t>(axis)] - 1;
  return static_cast<int>(t);
}

template <int D>
std::size_t SegmentCells<D>::flat(const std::array<int, D>& c) const {
  std::size_t idx = 0;
  for (int i = D - 1; i >= 0; --i)
    idx = idx * static_cast<std::size_t>(n_[static_cast<std::size_t>(i)]) +
          static_cast<std::size_t>(c[static_cast<std::size_t>(i)]);
  return idx;
}

template <int D>
void SegmentCells<D>::build(std::span<const Vec<D>> pos, const CsrGraph& g, double grow,
                            double cell) {
  pos_ = pos.data();
  ends_.clear();
  for (int v = 0; v < g.num_vertices(); ++v)
    for (const int w : g.neighbors(v))
      if (w > v) ends_.push_back({v, w});
  segments_ = ends_.size();
  n_.fill(1);
  start_.assign(2, 0);
  items_.clear();
  if (ends_.empty()) return;
  Vec<D> lo = pos[static_cast<std::size_t>(ends_[0][0])], hi = lo;
  for (const auto& e : ends_)
    for (const int v : e) {
      lo = lo.cwiseMin(pos[static_cast<std::size_t>(v)]);
      hi = hi.cwiseMax(pos[static_cast<std::size_t>(v)]);
    }
  // At most about 4 cells per segment: a spread-out team gets larger cells, not more of them.
  const double max_cells = 4.0 * static_cast<double>(segments_) + 64;
  const Vec<D> ext = (hi - lo).array() + 2 * grow;
  cell = std::max(cell, 1e-9 * (1 + ext.maxCoeff()));
  for (double cells = 0;; cell *= 1.25) {
    cells = 1;
    for (int i = 0; i < D; ++i) cells *= std::max(1.0, std::ceil(ext[i] / cell));
    if (cells <= max_cells) break;
  }
  lo_ = lo.array() - grow;
  inv_ = 1.0 / cell;
  for (int i = 0; i < D; ++i)
    n_[static_cast<std::size_t>(i)] = static_cast<int>(std::max(1.0, std::ceil(ext[i] / cell)));
  // Each segment's cells: its box grown by `grow` plus SegmentBox's margin (far above the
  // rounding of the corners), so a point within `grow` of it lies in one of them.
  span_.resize(segments_);
  std::size_t cells = 1;
  for (const int k : n_) cells *= static_cast<std::size_t>(k);
  start_.assign(cells + 1, 0);
  std::array<int, D> c{};
  const auto for_cells = [&](const std::array<int, 2 * D>& s, auto&& f) {
    for (int i = 0; i < D; ++i) c[static_cast<std::size_t>(i)] = s[static_cast<std::size_t>(2 * i)];
    while (true) {
      f(flat(c));
      int d = 0;
      for (; d < D; ++d) {
        const auto du = static_cast<std::size_t>(d);
        if (c[du] < s[2 * du + 1]) {
          ++c[du];
          break;
        }
        c[du] = s[2 * du];
      }
      if (d == D) return;
    }
  };
  for (std::size_t k = 0; k < segments_; ++k) {
    const Vec<D>& a = pos[static_cast<std::size_t>(ends_[k][0])];
    const Vec<D>& b = pos[static_cast<std::size_t>(ends_[k][1])];
    for (int i = 0; i < D; ++i) {
      const double l = std::min(a[i], b[i]), h = std::max(a[i], b[i]);
      const double m = grow + 1e-9 * (grow + std::fabs(l) + std::fabs(h));
      span_[k][static_cast<std::size_t>(2 * i)] = cell_of(i, l - m);
      span_[k][static_cast<std::size_t>(2 * i + 1)] = cell_of(i, h + m);
    }
    for_cells(span_[k], [&](std::size_t f) { ++start_[f + 1]; });
  }
  for (std::size_t f = 0; f < cells; ++f) start_[f + 1] += start_[f];
  items_.resize(start_[cells]);
  // Fill in segment order (ascending (v, w) in every cell), start_[f] as the cursor, then shift.
  for (std::size_t k = 0; k < segments_; ++k)
    for_cells(span_[k], [&](std::size_t f) { items_[start_[f]++] = ends_[k]; });
  for (std::size_t f = cells; f > 0; --f) start_[f] = start_[f - 1];
  start_[0] = 0;
}

template <int D>
std::span<const std::array<int, 2>> SegmentCells<D>::near(const Vec<D>& p) const {
  if (segments_ == 0) return {};
  std::array<int, D> c{};
  for (int i = 0; i < D; ++i) c[static_cast<std::size_t>(i)] = cell_of(i, p[i]);
  const std::size_t f = flat(c);
  return {items_.data() + start_[f], items_.data() + start_[f + 1]};
}

template class SegmentCells<2>;
template class SegmentCells<3>;

}  // namespace ripsnav::planner_detail
