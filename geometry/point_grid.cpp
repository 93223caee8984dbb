#include "geometry/point_grid.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <numeric>

#include "geometry/assert.hpp"
#include "geometry/clearance.hpp"
#include "geometry/predicates.hpp"

namespace ripsnav {
namespace {

bool excluded(std::span<const int> exclude, int id) {
  return std::find(exclude.begin(), exclude.end(), id) != exclude.end();
}

// About two points per cell over their bounding box, padded so that the box is not degenerate
// (e.g. all robots on one line).
template <int D>
double cell_for(std::span<const Vec<D>> pos) {
  if (pos.empty()) return 1.0;
  Vec<D> lo = pos[0], hi = pos[0];
  for (const Vec<D>& p : pos) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double pad = 1e-3 * ((hi - lo).maxCoeff() + 1.0);
  double volume = 1.0;
  for (int d = 0; d < D; ++d) volume *= hi[d] - lo[d] + 2 * pad;
  const double want = std::max(1.0, static_cast<double>(pos.size()) / 2.0);
  return std::pow(volume / want, 1.0 / D);
}

}  // namespace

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
bool PointGrid<D>::rebuild_changed(double cell) {
  const std::size_t n = pos_.size();
  if (cell != cell_ || key_of_id_.size() != n || n < 64) return false;
  auto& kv = kv_;  // the changed entries, new keys
  kv.clear();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t k = key_of(cell_of(pos_[i]));
    if (k == key_of_id_[i]) continue;
    kv.emplace_back(k, static_cast<int>(i));
    if (kv.size() * 8 > n) return false;
  }
  std::sort(kv.begin(), kv.end());
  changed_flag_.assign(n, 0);
  for (const auto& [k, i] : kv) {
    changed_flag_[static_cast<std::size_t>(i)] = 1;
    key_of_id_[static_cast<std::size_t>(i)] = k;
  }
  merged_keys_.clear();
  merged_ids_.clear();
  std::size_t q = 0;
  const auto emit_new_before = [&](std::uint64_t key, int id) {
    for (; q < kv.size() && kv[q] < std::pair<std::uint64_t, int>(key, id); ++q) {
      merged_keys_.push_back(kv[q].first);
      merged_ids_.push_back(kv[q].second);
    }
  };
  for (std::size_t t = 0; t < n; ++t) {
    if (changed_flag_[static_cast<std::size_t>(ids_[t])]) continue;
    emit_new_before(keys_[t], ids_[t]);
    merged_keys_.push_back(keys_[t]);
    merged_ids_.push_back(ids_[t]);
  }
  emit_new_before(UINT64_MAX, INT32_MAX);
  keys_.swap(merged_keys_);
  ids_.swap(merged_ids_);
  return true;
}

template <int D>
void PointGrid<D>::build(std::span<const Vec<D>> pos, double cell) {
  pos_ = pos;
  const std::size_t n = pos.size();
  if (rebuild_changed(cell)) {
    lo_ = hi_ = pos[0];
    for (const Vec<D>& p : pos) lo_ = lo_.cwiseMin(p), hi_ = hi_.cwiseMax(p);
    return;
  }
  cell_ = cell;
  key_of_id_.resize(n);
  std::vector<std::pair<std::uint64_t, int>>& kv = kv_;  // reused: no allocation per step
  kv.resize(n);
  for (std::size_t i = 0; i < n; ++i) kv[i] = {key_of(cell_of(pos[i])), static_cast<int>(i)};
  std::sort(kv.begin(), kv.end());
  keys_.resize(n);
  ids_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    keys_[i] = kv[i].first;
    ids_[i] = kv[i].second;
    key_of_id_[static_cast<std::size_t>(kv[i].second)] = kv[i].first;
  }
  if (n == 0) return;
  lo_ = hi_ = pos[0];
  for (const Vec<D>& p : pos) lo_ = lo_.cwiseMin(p), hi_ = hi_.cwiseMax(p);
}

template <int D>
void PointGrid<D>::build(std::span<const Vec<D>> pos) {
  build(pos, cell_for<D>(pos));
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

// The boxes are clipped to the bodies' bounding box (which drops no body), so a query far larger
// than the team never walks more cells than the team spans.
template <int D>
template <class F>
bool PointGrid<D>::walk_capsule(const Vec<D>& a, const Vec<D>& b, double c, F&& stop) const {
  RIPSNAV_ASSERT(std::isfinite(c) && c >= 0, "distance bound must be finite and >= 0");
  if (pos_.empty()) return false;
  bool stopped = false;
  detail::for_each_piece_box<D>(a, b, c, [&](const Aabb<D>& box) {
    if (stopped) return;
    const Vec<D> lo = box.min.cwiseMax(lo_), hi = box.max.cwiseMin(hi_);
    for (int d = 0; d < D; ++d)
      if (lo[d] > hi[d]) return;
    stopped = walk(cell_of(lo), cell_of(hi),
                   [&](int k) { return box.contains(pos_[k]) && stop(k); });
  });
  return stopped;
}

template <int D>
void PointGrid<D>::candidates(const Vec<D>& a, const Vec<D>& b, double c,
                              std::vector<std::uint32_t>& out) const {
  out.clear();
  walk_capsule(a, b, c, [&](int k) {
    out.push_back(static_cast<std::uint32_t>(k));
    return false;
  });
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

template <int D>
bool PointGrid<D>::segment_clear(const Vec<D>& a, const Vec<D>& b, std::span<const int> exclude,
                                 double c) const {
  return !walk_capsule(a, b, c, [&](int k) {
    return !excluded(exclude, k) &&
           compare_point_segment_distance<D>(pos_[k], a, b, c) == Sign::Negative;
  });
}

template <int D>
bool PointGrid<D>::segment_touches(const Vec<D>& a, const Vec<D>& b,
                                   std::span<const int> exclude, double c) const {
  return walk_capsule(a, b, c, [&](int k) {
    return !excluded(exclude, k) &&
           compare_point_segment_distance<D>(pos_[k], a, b, c) != Sign::Positive;
  });
}

template class PointGrid<2>;
template class PointGrid<3>;

}  // namespace ripsnav
