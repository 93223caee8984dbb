#include "coordination/mission/certificate.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <climits>
#include <cmath>
#include <optional>
#include <utility>

#include "coordination/mission/cert_graph.hpp"
#include "coordination/mission/certificate_impl.hpp"
#include "geometry/assert.hpp"
#include "geometry/motion.hpp"
#include "geometry/point_grid.hpp"
#include "geometry/predicates.hpp"
#include "geometry/sensing.hpp"

namespace ripsnav {

namespace {

// ---- small helpers ----------------------------------------------------------------------------

// Below this many robots a thread team costs more than it saves.
constexpr int kParallelMin = 512;

std::string num(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  return std::string(buf, r.ptr);
}

template <int D>
std::string point(const Vec<D>& p) {
  std::string s = "(";
  for (int i = 0; i < D; ++i) s += (i ? ", " : "") + num(p[i]);
  return s + ")";
}

using cert::is_active;
using cert_detail::same_bits;
using cert_detail::violated;

// Smallest index i in [0, n) with bad(i), or -1. Parallel, thread-count independent.
template <class F>
int first_index(int n, F&& bad) {
  int first = INT_MAX;
#pragma omp parallel for schedule(dynamic, 64) reduction(min : first) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    if (i < first && bad(i)) first = i;
  }
  return first == INT_MAX ? -1 : first;
}

}  // namespace

// ---- Certifier --------------------------------------------------------------------------------


template <int D>
TimedMove<D> timed(const Move<D>& m) {
  return TimedMove<D>{m.from, m.to, m.t_start, m.t_end};
}

template <int D>
std::string move_text(std::size_t k, const Move<D>& m) {
  return "move " + std::to_string(k) + " of robot " + std::to_string(m.robot) + " from " +
         point<D>(m.from) + " to " + point<D>(m.to) + " during [" + num(m.t_start) + ", " +
         num(m.t_end) + "] s";
}


template <int D>
std::optional<CertificateResult> Certifier<D>::Impl::check_static(int step,
                                                                  std::span<const Vec<D>> pos,
                                                                  const TeamFlags& team) {
  const int n = static_cast<int>(pos.size());
  const double r = def.r;
  auto at = [&](int i) -> const Vec<D>& { return pos[static_cast<std::size_t>(i)]; };

  if (const int i =
          first_index(n, [&](int k) { return !inside_shrunk_bounds<D>(world.bounds(), at(k), r); });
      i >= 0) {
    return violated(ViolationKind::OutOfBounds, step, {i},
                    "robot " + std::to_string(i) + " at " + point<D>(at(i)) +
                        " is not inside the bounds shrunk by r = " + num(r));
  }
  const bool full = def.from_scratch || ++static_since_full >= def.full_every;
  if (full) static_since_full = 0;
  if (const int i = first_unclear(pos, full); i >= 0) {
    return violated(ViolationKind::ObstacleClearance, step, {i},
                    "robot " + std::to_string(i) + " at " + point<D>(at(i)) +
                        " is closer than r = " + num(r) + " to an obstacle");
  }
  if (r > 0) {
    if (const auto p = first_collision(pos, full)) {
      const auto [i, j] = *p;
      return violated(ViolationKind::Collision, step, {i, j},
                      "robots " + std::to_string(i) + " at " + point<D>(at(i)) + " and " +
                          std::to_string(j) + " at " + point<D>(at(j)) +
                          " are closer than 2r = " + num(2 * r));
    }
  }
  return check_graphs(step, pos, team);
}

// Clearance verdicts are kept per robot with the position they were decided at.
template <int D>
int Certifier<D>::Impl::first_unclear(std::span<const Vec<D>> pos, bool full) {
  const int n = static_cast<int>(pos.size());
  if (full || clear_pos.size() != pos.size()) {
    clear_pos.assign(pos.begin(), pos.end());
    clear_ok.assign(pos.size(), 0);
    full = true;
  }
#pragma omp parallel for schedule(dynamic, 64) if (full && n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    if (!full && same_bits<D>(clear_pos[u], pos[u])) continue;
    clear_pos[u] = pos[u];
    clear_ok[u] = point_clear_of_obstacles(world, pos[u], def.r) ? 1 : 0;
  }
  const auto it = std::find(clear_ok.begin(), clear_ok.end(), std::uint8_t{0});
  return it == clear_ok.end() ? -1 : static_cast<int>(it - clear_ok.begin());
}

// Every pair closer than 2r, into coll_pairs (sorted).
template <int D>
void Certifier<D>::Impl::all_collisions(std::span<const Vec<D>> pos) {
  const int n = static_cast<int>(pos.size());
  const double c = 2 * def.r;
  const Vec<D> m = Vec<D>::Constant(c);
  coll_pairs.clear();
#pragma omp parallel if (n > kParallelMin)
  {
    std::vector<Edge> mine;
#pragma omp for schedule(dynamic, 64) nowait
    for (int i = 0; i < n; ++i) {
      const Vec<D>& p = pos[static_cast<std::size_t>(i)];
      after_grid.for_each_in_box(p - m, p + m, [&](int j) {
        if (j > i && compare_distance<D>(p, pos[static_cast<std::size_t>(j)], c) == Sign::Negative)
          mine.push_back({i, j});
      });
    }
#pragma omp critical
    coll_pairs.insert(coll_pairs.end(), mine.begin(), mine.end());
  }
  std::sort(coll_pairs.begin(), coll_pairs.end());
}

// A pair's distance changes only when one of its robots moved: the kept pairs without a mover,
// and the movers' pairs asked again.
template <int D>
std::optional<Edge> Certifier<D>::Impl::first_collision(std::span<const Vec<D>> pos, bool full) {
  const std::size_t n = pos.size();
  const double c = 2 * def.r;
  after_grid.build(pos, c);
  coll_movers.clear();
  if (!full && coll_valid && coll_pos.size() == n) {
    for (std::size_t i = 0; i < n; ++i)
      if (!same_bits<D>(coll_pos[i], pos[i])) coll_movers.push_back(static_cast<int>(i));
    full = coll_movers.size() > n / 4;
  } else {
    full = true;
  }
  if (full) {
    all_collisions(pos);
    coll_pos.assign(pos.begin(), pos.end());
  } else if (!coll_movers.empty()) {
    coll_moved.assign(n, 0);
    for (const int i : coll_movers) coll_moved[static_cast<std::size_t>(i)] = 1;
    std::erase_if(coll_pairs, [&](const Edge& e) {
      return coll_moved[static_cast<std::size_t>(e[0])] || coll_moved[static_cast<std::size_t>(e[1])];
    });
    coll_fresh.clear();
    const Vec<D> m = Vec<D>::Constant(c);
    for (const int i : coll_movers) {
      const Vec<D>& p = pos[static_cast<std::size_t>(i)];
      after_grid.for_each_in_box(p - m, p + m, [&](int j) {
        if (j != i && compare_distance<D>(p, pos[static_cast<std::size_t>(j)], c) == Sign::Negative)
          coll_fresh.push_back({std::min(i, j), std::max(i, j)});
      });
      coll_pos[static_cast<std::size_t>(i)] = pos[static_cast<std::size_t>(i)];
    }
    std::sort(coll_fresh.begin(), coll_fresh.end());
    coll_fresh.erase(std::unique(coll_fresh.begin(), coll_fresh.end()), coll_fresh.end());
    const std::size_t kept = coll_pairs.size();
    coll_pairs.insert(coll_pairs.end(), coll_fresh.begin(), coll_fresh.end());
    std::inplace_merge(coll_pairs.begin(), coll_pairs.begin() + static_cast<std::ptrdiff_t>(kept),
                       coll_pairs.end());
  }
  coll_valid = true;
  if (coll_pairs.empty()) return std::nullopt;
  return coll_pairs.front();
}

template <int D>
std::optional<CertificateResult> Certifier<D>::Impl::check_match(int step,
                                                                 std::span<const Vec<D>> before,
                                                                 std::span<const Move<D>> moves,
                                                                 std::span<const Vec<D>> after) {
  const int n = static_cast<int>(before.size());
  moving.assign(static_cast<std::size_t>(n), 0);
  for (std::size_t k = 0; k < moves.size(); ++k) {
    const Move<D>& m = moves[k];
    if (m.robot < 0 || m.robot >= n) {
      return violated(ViolationKind::MoveMismatch, step, {},
                      "move " + std::to_string(k) + " names robot " + std::to_string(m.robot) +
                          " of " + std::to_string(n));
    }
    const auto i = static_cast<std::size_t>(m.robot);
    if (moving[i]) {
      return violated(ViolationKind::MoveMismatch, step, {m.robot},
                      "move " + std::to_string(k) + ": robot " + std::to_string(m.robot) +
                          " moves a second time in the step");
    }
    moving[i] = 1;
    if (m.from != before[i]) {
      return violated(ViolationKind::MoveMismatch, step, {m.robot},
                      "move " + std::to_string(k) + " of robot " + std::to_string(m.robot) +
                          " starts at " + point<D>(m.from) + " but the robot is at " +
                          point<D>(before[i]));
    }
  }
  for (const Move<D>& m : moves) {
    const auto i = static_cast<std::size_t>(m.robot);
    if (m.to != after[i]) {
      return violated(ViolationKind::MoveMismatch, step, {m.robot},
                      "robot " + std::to_string(m.robot) + " is at " + point<D>(after[i]) +
                          " but its move ends at " + point<D>(m.to));
    }
  }
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    if (!moving[u] && before[u] != after[u]) {
      return violated(ViolationKind::MoveMismatch, step, {i},
                      "robot " + std::to_string(i) + " is at " + point<D>(after[u]) +
                          " but has no move from " + point<D>(before[u]));
    }
  }
  return std::nullopt;
}

// Per move: its times, its speed, its end points in the bounds and its capsule clear.
template <int D>
std::optional<CertificateResult> Certifier<D>::Impl::check_moves(int step,
                                                                 std::span<const Move<D>> moves) {
  const double r = def.r;
  for (std::size_t k = 0; k < moves.size(); ++k) {
    const Move<D>& m = moves[k];
    if (!(std::isfinite(m.t_start) && std::isfinite(m.t_end) && m.t_start >= 0 &&
          m.t_start <= m.t_end)) {
      return violated(ViolationKind::BadTiming, step, {m.robot},
                      move_text<D>(k, m) + ": expected finite times with 0 <= t_start <= t_end");
    }
    if (compare_move_speed<D>(timed(m), def.max_speed) == Sign::Positive) {
      return violated(ViolationKind::SpeedExceeded, step, {m.robot},
                      move_text<D>(k, m) + " is faster than max_speed = " + num(def.max_speed));
    }
    for (const Vec<D>* p : {&m.from, &m.to}) {
      if (!inside_shrunk_bounds<D>(world.bounds(), *p, r)) {
        return violated(ViolationKind::OutOfBounds, step, {m.robot},
                        move_text<D>(k, m) + ": " + point<D>(*p) +
                            " is not inside the bounds shrunk by r = " + num(r));
      }
    }
    if (!swept_clear(world, m.from, m.to, r)) {
      return violated(ViolationKind::SweptObstacle, step, {m.robot},
                      move_text<D>(k, m) + " passes closer than r = " + num(r) + " to an obstacle");
    }
  }
  return std::nullopt;
}

// Movers against the robots that stand for the whole step: the mover covers its whole segment,
// so the test is the segment's distance to the standing centre, whatever the times.
template <int D>
std::optional<CertificateResult> Certifier<D>::Impl::check_standing(int step,
                                                                    std::span<const Vec<D>> before,
                                                                    std::span<const Move<D>> moves) {
  const double r = def.r;
  if (r <= 0 || moves.empty()) return std::nullopt;
  // A centre closer than 2r to the segment lies in the capsule's cover boxes.
  before_grid.build(before, 2 * r);
  for (std::size_t k = 0; k < moves.size(); ++k) {
    const Move<D>& m = moves[k];
    before_grid.candidates(m.from, m.to, 2 * r, near);
    cand.clear();
    for (const std::uint32_t j : near)
      if (!moving[j]) cand.push_back(static_cast<int>(j));
    for (const int j : cand) {
      const Vec<D>& q = before[static_cast<std::size_t>(j)];
      if (compare_point_segment_distance<D>(q, m.from, m.to, 2 * r) == Sign::Negative) {
        return violated(ViolationKind::SweptCollision, step, {m.robot, j},
                        move_text<D>(k, m) + " passes closer than 2r = " + num(2 * r) +
                            " to robot " + std::to_string(j) + " standing at " + point<D>(q));
      }
    }
  }
  return std::nullopt;
}

// Movers against each other over the whole step, exactly in continuous time. Pairs whose boxes
// are more than 2r apart on the x axis never meet: a sweep over the boxes sorted by their low x
// finds the others.
template <int D>
std::optional<CertificateResult> Certifier<D>::Impl::check_movers(int step,
                                                                  std::span<const Move<D>> moves) {
  const double c = 2 * def.r;
  const std::size_t m = moves.size();
  const auto lo = [&](std::size_t k) { return std::min(moves[k].from[0], moves[k].to[0]); };
  const auto hi = [&](std::size_t k) { return std::max(moves[k].from[0], moves[k].to[0]); };
  order.resize(m);
  for (std::size_t k = 0; k < m; ++k) order[k] = static_cast<int>(k);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const double la = lo(static_cast<std::size_t>(a)), lb = lo(static_cast<std::size_t>(b));
    return la < lb || (la == lb && a < b);
  });
  // First violating pair (k, l), k < l, in the order of k then l.
  std::size_t best_k = m, best_l = m;
  for (std::size_t a = 0; a < m; ++a) {
    const auto k = static_cast<std::size_t>(order[a]);
    for (std::size_t b = a + 1; b < m; ++b) {
      const auto l = static_cast<std::size_t>(order[b]);
      if (lo(l) - hi(k) > c) break;  // sorted by low x: every later box is farther
      const std::size_t i = std::min(k, l), j = std::max(k, l);
      if (i > best_k || (i == best_k && j >= best_l)) continue;
      if (motion_boxes_apart<D>(timed(moves[i]), timed(moves[j]), c)) continue;
      if (compare_motion_separation<D>(timed(moves[i]), timed(moves[j]), c, 0, HUGE_VAL) ==
          Sign::Negative) {
        best_k = i;
        best_l = j;
      }
    }
  }
  if (best_k == m) return std::nullopt;
  const Move<D>& a = moves[best_k];
  const Move<D>& b = moves[best_l];
  const ClosestApproach ca = closest_approach<D>(timed(a), timed(b), 0, HUGE_VAL);
  return violated(ViolationKind::SweptCollision, step, {a.robot, b.robot},
                  move_text<D>(best_k, a) + " and " + move_text<D>(best_l, b) + " come within " +
                      num(ca.distance) + " < 2r = " + num(c) + " at t = " + num(ca.t) + " s");
}

template <int D>
Certifier<D>::Certifier(const WorldOf<D>& world, const CertDef& def) {
  RIPSNAV_ASSERT(std::isfinite(def.R) && def.R > 0, "communication radius R > 0");
  RIPSNAV_ASSERT(std::isfinite(def.r) && def.r >= 0, "robot radius r >= 0");
  RIPSNAV_ASSERT(std::isfinite(def.max_speed) && def.max_speed > 0, "max_speed > 0");
  RIPSNAV_ASSERT(def.full_every >= 1 && def.full_every <= 1000, "full_every in [1, 1000]");
  impl_ = std::make_unique<Impl>(world, def);
}

template <int D>
Certifier<D>::~Certifier() = default;
template <int D>
Certifier<D>::Certifier(Certifier&&) noexcept = default;
template <int D>
Certifier<D>& Certifier<D>::operator=(Certifier&&) noexcept = default;

namespace {
template <int D>
void check_team(std::size_t n, const TeamFlags& team) {
  RIPSNAV_ASSERT(team.active.empty() || team.active.size() == n, "one active flag per robot");
  RIPSNAV_ASSERT(team.partition.empty() || team.partition.size() == n, "one group per robot");
}
}  // namespace

template <int D>
CertificateResult Certifier<D>::configuration(int step, std::span<const Vec<D>> pos,
                                              const TeamFlags& team) {
  check_team<D>(pos.size(), team);
  if (auto v = impl_->check_static(step, pos, team)) return *v;
  return {};
}

template <int D>
CertificateResult Certifier<D>::step(int step, std::span<const Vec<D>> before,
                                     std::span<const Move<D>> moves, std::span<const Vec<D>> after,
                                     const TeamFlags& team) {
  RIPSNAV_ASSERT(before.size() == after.size(), "same robots before and after a step");
  check_team<D>(after.size(), team);
  if (auto v = impl_->check_static(step, after, team)) return *v;
  if (auto v = impl_->check_match(step, before, moves, after)) return *v;
  if (auto v = impl_->check_moves(step, moves)) return *v;
  if (auto v = impl_->check_standing(step, before, moves)) return *v;
  if (auto v = impl_->check_movers(step, moves)) return *v;
  return {};
}

template <int D>
CertificateResult certify_configuration(const WorldOf<D>& world, const CertDef& def, int step,
                                        std::span<const Vec<D>> pos, const TeamFlags& team) {
  Certifier<D> c(world, def);
  return c.configuration(step, pos, team);
}

template <int D>
CertificateResult certify_step(const WorldOf<D>& world, const CertDef& def, int step,
                               std::span<const Vec<D>> before, std::span<const Move<D>> moves,
                               std::span<const Vec<D>> after, const TeamFlags& team) {
  Certifier<D> c(world, def);
  return c.step(step, before, moves, after, team);
}

template class Certifier<2>;
template class Certifier<3>;
template CertificateResult certify_configuration<2>(const World2&, const CertDef&, int,
                                                    std::span<const Vec2>, const TeamFlags&);
template CertificateResult certify_configuration<3>(const World3&, const CertDef&, int,
                                                    std::span<const Vec3>, const TeamFlags&);
template CertificateResult certify_step<2>(const World2&, const CertDef&, int,
                                           std::span<const Vec2>, std::span<const Move<2>>,
                                           std::span<const Vec2>, const TeamFlags&);
template CertificateResult certify_step<3>(const World3&, const CertDef&, int,
                                           std::span<const Vec3>, std::span<const Move<3>>,
                                           std::span<const Vec3>, const TeamFlags&);
}  // namespace ripsnav
