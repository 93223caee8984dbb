#include "coordination/mission/mission.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "geometry/point_grid.hpp"
#include "coordination/mission/run_folder.hpp"  // fmt_double
#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"

namespace ripsnav {

const char* to_string(MissionStatus s) {
  switch (s) {
    case MissionStatus::Reached: return "reached";
    case MissionStatus::Rendezvous: return "rendezvous";
    case MissionStatus::Stalled: return "stalled";
    case MissionStatus::MaxSteps: return "max_steps";
    case MissionStatus::Violation: return "violation";
    case MissionStatus::Partitioned: return "partitioned";
    case MissionStatus::Interrupted: return "interrupted";
  }
  return "?";
}

double goal_radius_auto(int dim, int n, double s, double slack) {
  if (dim == 2) return std::sqrt(n * (std::sqrt(3.0) / 2) * s * s / std::numbers::pi) * slack;
  return std::cbrt(n * s * s * s / std::sqrt(2.0) * 3 / (4 * std::numbers::pi)) * slack;
}

template <int D>
double min_separation(std::span<const Vec<D>> pos, double R, double probe) {
  // When the search within `probe` (default R / 4; the mission passes a little more than last
  // step's answer) finds a pair, no pair outside it can be closer, so only a team without one
  // pays for the search within R. sqrt is monotone and norm() is sqrt(squaredNorm()): the same
  // value as taking norms.
  PointGrid<D> idx;
  const double first = probe > 0 ? std::min(probe, R) : 0.25 * R;  // == R: one search
  for (const double s : {first, R}) {
    idx.build(pos, s);
    double best2 = std::numeric_limits<double>::infinity();
    const Vec<D> m = Vec<D>::Constant(s);
    for (std::size_t i = 0; i < pos.size(); ++i) {
      idx.for_each_in_box(pos[i] - m, pos[i] + m, [&](int j) {
        if (static_cast<std::size_t>(j) > i)
          best2 = std::min(best2, (pos[i] - pos[static_cast<std::size_t>(j)]).squaredNorm());
      });
    }
    const double best = std::sqrt(best2);
    if (best < s || s == R) return std::min(R, best);
  }
  return R;
}

template <int D>
void SeparationTracker<D>::nearest(std::span<const Vec<D>> pos, std::size_t i) {
  const double R2 = R_ * R_;
  const Vec<D> m = Vec<D>::Constant(R_);
  double best = std::numeric_limits<double>::infinity();
  int who = -1;
  grid_.for_each_in_box(pos[i] - m, pos[i] + m, [&](int j) {
    if (static_cast<std::size_t>(j) == i) return;
    const double d2 = (pos[i] - pos[static_cast<std::size_t>(j)]).squaredNorm();
    if (d2 <= R2 && d2 < best) best = d2, who = j;
  });
  nn2_[i] = best;
  nn_[i] = who;
}

template <int D>
double SeparationTracker<D>::update(std::span<const Vec<D>> pos, double R) {
  const std::size_t n = pos.size();
  const bool fresh = n != prev_.size() || R != R_;
  R_ = R;
  grid_.build(pos, R);
  moved_.assign(n, fresh ? 1 : 0);
  redo_.clear();
  if (fresh) {
    nn2_.assign(n, std::numeric_limits<double>::infinity());
    nn_.assign(n, -1);
    for (std::size_t i = 0; i < n; ++i) redo_.push_back(i);
  } else {
    for (std::size_t i = 0; i < n; ++i) moved_[i] = pos[i] != prev_[i];
    for (std::size_t i = 0; i < n; ++i)
      if (moved_[i] || (nn_[i] >= 0 && moved_[static_cast<std::size_t>(nn_[i])])) redo_.push_back(i);
  }
  for (const std::size_t i : redo_) nearest(pos, i);
  if (!fresh) {
    // Everyone else kept its neighbours but may now have a mover closer.
    const double R2 = R * R;
    const Vec<D> m = Vec<D>::Constant(R);
    for (std::size_t k = 0; k < n; ++k) {
      if (!moved_[k]) continue;
      grid_.for_each_in_box(pos[k] - m, pos[k] + m, [&](int j) {
        const auto u = static_cast<std::size_t>(j);
        if (u == k) return;
        const double d2 = (pos[u] - pos[k]).squaredNorm();
        if (d2 <= R2 && d2 < nn2_[u]) nn2_[u] = d2, nn_[u] = static_cast<int>(k);
      });
    }
  }
  prev_.assign(pos.begin(), pos.end());
  double best2 = std::numeric_limits<double>::infinity();
  for (const double d2 : nn2_) best2 = std::min(best2, d2);
  return std::min(R, std::sqrt(best2));
}

template <int D>
TeamEnvironment<D>::TeamEnvironment(Environment<D>& world, double robot_radius, double R)
    : world_(world), r_(robot_radius), R_(R) {}

template <int D>
void TeamEnvironment<D>::set_failed(std::span<const Vec<D>> failed) {
  failed_.assign(failed.begin(), failed.end());
  grid_.build(failed_, R_);
}

template <int D>
bool TeamEnvironment<D>::body_fits(const Vec<D>& p) const {
  return world_.body_fits(p) && (failed_.empty() || !grid_.any_closer_than(p, 2 * r_));
}

template <int D>
bool TeamEnvironment<D>::swept_clear(const Vec<D>& a, const Vec<D>& b) const {
  return world_.swept_clear(a, b) &&
         (failed_.empty() || !grid_.segment_near_body(a, b, 2 * r_, true, -1, -1));
}

template <int D>
bool TeamEnvironment<D>::sight_clear(const Vec<D>& a, const Vec<D>& b) const {
  return world_.sight_clear(a, b) &&
         (failed_.empty() || !grid_.segment_near_body(a, b, r_, false, -1, -1));
}

template <int D>
void TeamEnvironment<D>::sensing(std::span<const Vec<D>> pos,
                                 std::span<const std::array<int, 2>> edges,
                                 std::vector<std::uint8_t>& los) {
  if (failed_.empty()) return world_.sensing(pos, edges, los);
  // Edges name the first pos.size() bodies; the failed ones only occlude.
  all_.assign(pos.begin(), pos.end());
  all_.insert(all_.end(), failed_.begin(), failed_.end());
  world_.sensing(all_, edges, los);
}

template <int D>
std::vector<int> sensing_components(std::span<const Vec<D>> pos,
                                    std::span<const std::uint8_t> active, double R,
                                    Environment<D>& env) {
  const int n = static_cast<int>(pos.size());
  const auto on = [&](int i) { return active.empty() || active[static_cast<std::size_t>(i)] != 0; };
  PointGrid<D> grid;
  grid.build(pos, R);
  std::vector<std::array<int, 2>> edges;
  const Vec<D> m = Vec<D>::Constant(R);
  for (int i = 0; i < n; ++i) {
    if (!on(i)) continue;
    grid.for_each_in_box(pos[i] - m, pos[i] + m, [&](int j) {
      if (j > i && on(j) && compare_distance<D>(pos[i], pos[j], R) != Sign::Positive)
        edges.push_back({i, j});
    });
  }
  std::sort(edges.begin(), edges.end());
  std::vector<std::uint8_t> los;
  env.sensing(pos, edges, los);
  std::vector<int> parent(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) parent[static_cast<std::size_t>(i)] = i;
  const auto find = [&](int v) {
    while (parent[static_cast<std::size_t>(v)] != v) v = parent[static_cast<std::size_t>(v)];
    return v;
  };
  for (std::size_t e = 0; e < edges.size(); ++e) {
    if (!los[e]) continue;
    const int a = find(edges[e][0]), b = find(edges[e][1]);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
  std::vector<int> label(static_cast<std::size_t>(n), -1), of_root(static_cast<std::size_t>(n), -1);
  int next = 0;
  for (int i = 0; i < n; ++i) {
    if (!on(i)) continue;
    int& l = of_root[static_cast<std::size_t>(find(i))];
    if (l < 0) l = next++;
    label[static_cast<std::size_t>(i)] = l;
  }
  return label;
}

template class TeamEnvironment<2>;
template class TeamEnvironment<3>;
template std::vector<int> sensing_components<2>(std::span<const Vec2>,
                                                std::span<const std::uint8_t>, double,
                                                Environment<2>&);
template std::vector<int> sensing_components<3>(std::span<const Vec3>,
                                                std::span<const std::uint8_t>, double,
                                                Environment<3>&);
template double min_separation<2>(std::span<const Vec2>, double, double);
template class SeparationTracker<2>;
template class SeparationTracker<3>;
template double min_separation<3>(std::span<const Vec3>, double, double);
}  // namespace ripsnav
