#include "geometry/point_grid.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "geometry/predicates.hpp"

namespace ripsnav {

template <int D>
typename PointGrid<D>::Cell PointGrid<D>::cell_of(const Vec<D>& p) const {
  Cell c;
  for (int d = 0; d < D; ++d) {
    // Clamp so that absurd coordinates cannot overflow the 21-bit key fields.
    const double v = std::floor(p[d] / cell_);
    c[d] = static_cast<std::int64_t>(std::clamp(v, -1048575.0, 1048575.0));
  }
  return c;
}

template <int D>
std::uint64_t PointGrid<D>::key_of(const Cell& c) {
  std::uint64_t k = 0;
  for (int d = D - 1; d >= 0; --d) k = (k << 21) | static_cast<std::uint64_t>(c[d] + 1048576);
  return k;
}

template <int D>
void PointGrid<D>::build(std::span<const Vec<D>> pos, double cell) {
  cell_ = cell;
  pos_ = pos;
  const std::size_t n = pos.size();
  std::vector<std::pair<std::uint64_t, int>>& kv = kv_;  // reused: no allocation per step
  kv.resize(n);
  for (std::size_t i = 0; i < n; ++i) kv[i] = {key_of(cell_of(pos[i])), static_cast<int>(i)};
  std::sort(kv.begin(), kv.end());
  keys_.resize(n);
  ids_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    keys_[i] = kv[i].first;
    ids_[i] = kv[i].second;
  }
}

template <int D>
int PointGrid<D>::closer_than(const Vec<D>& p, double c, int skip_a, int skip_b) const {
  const Vec<D> m = Vec<D>::Constant(c);
  int found = -1;
  for_each_in_box(p - m, p + m, [&](int k) {
    if (found >= 0 || k == skip_a || k == skip_b) return;
    if (compare_distance<D>(p, pos_[k], c) == Sign::Negative) found = k;
  });
  return found;
}

template <int D>
bool PointGrid<D>::segment_near_body(const Vec<D>& a, const Vec<D>& b, double c, bool strict,
                                     int skip_a, int skip_b,
                                     std::span<const std::uint8_t> ignore) const {
  const Vec<D> m = Vec<D>::Constant(c);
  const Vec<D> lo = a.cwiseMin(b) - m, hi = a.cwiseMax(b) + m;
  bool found = false;
  for_each_in_box(lo, hi, [&](int k) {
    if (found || k == skip_a || k == skip_b) return;
    if (!ignore.empty() && ignore[static_cast<std::size_t>(k)]) return;
    const Sign s = compare_point_segment_distance<D>(pos_[k], a, b, c);
    if (s == Sign::Negative || (!strict && s == Sign::Zero)) found = true;
  });
  return found;
}

template class PointGrid<2>;
template class PointGrid<3>;

}  // namespace ripsnav
