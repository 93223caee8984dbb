#include "coordination/mission/certificate.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <climits>
#include <cmath>
#include <map>
#include <optional>
#include <unordered_map>
#include <utility>

#include "geometry/assert.hpp"
#include "geometry/motion.hpp"
#include "geometry/point_grid.hpp"
#include "geometry/predicates.hpp"
#include "geometry/sensing.hpp"

namespace ripsnav {

const char* to_string(ViolationKind k) {
  switch (k) {
    case ViolationKind::CommDisconnected:
      return "CommDisconnected";
    case ViolationKind::SensingDisconnected:
      return "SensingDisconnected";
    case ViolationKind::Collision:
      return "Collision";
    case ViolationKind::ObstacleClearance:
      return "ObstacleClearance";
    case ViolationKind::OutOfBounds:
      return "OutOfBounds";
    case ViolationKind::SweptObstacle:
      return "SweptObstacle";
    case ViolationKind::SweptCollision:
      return "SweptCollision";
    case ViolationKind::MoveMismatch:
      return "MoveMismatch";
    case ViolationKind::BadTiming:
      return "BadTiming";
    case ViolationKind::SpeedExceeded:
      return "SpeedExceeded";
  }
  return "Unknown";
}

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

CertificateResult violated(ViolationKind kind, int step, std::vector<int> robots,
                           std::string detail) {
  CertificateResult res;
  res.status = CertStatus::Violated;
  res.violation = {kind, step, std::move(robots), std::move(detail)};
  return res;
}

bool is_active(const TeamFlags& team, int i) {
  return team.active.empty() || team.active[static_cast<std::size_t>(i)] != 0;
}

// Dynamic hash grid over robot centres; only proposes candidates, never decides. Cells are
// chosen >= 1.5x the query distance, so float round-off in the cell index cannot lose a point.
struct UnionFind {
  explicit UnionFind(int n) : parent(static_cast<std::size_t>(n)) {
    for (int i = 0; i < n; ++i) parent[static_cast<std::size_t>(i)] = i;
  }
  int find(int x) {
    while (parent[static_cast<std::size_t>(x)] != x) {
      auto& p = parent[static_cast<std::size_t>(x)];
      p = parent[static_cast<std::size_t>(p)];
      x = p;
    }
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
  std::vector<int> parent;
};

// Communication edges (i < j, both active, within R exactly), sorted lexicographically. `grid`
// is the caller's, reused between calls (its cell R/2: a box of side 2R covers about 6R^2 of cells).
template <int D>
std::vector<Edge> comm_edges(std::span<const Vec<D>> pos, double R, const TeamFlags& team,
                             PointGrid<D>& grid) {
  const int n = static_cast<int>(pos.size());
  grid.build(pos, R / 2);
  std::vector<std::vector<int>> nbr(static_cast<std::size_t>(n));
  const Vec<D> m = Vec<D>::Constant(R);
#pragma omp parallel for schedule(dynamic, 64) if (n > kParallelMin)
  for (int i = 0; i < n; ++i) {
    if (!is_active(team, i)) continue;
    const Vec<D>& p = pos[static_cast<std::size_t>(i)];
    auto& out = nbr[static_cast<std::size_t>(i)];
    grid.for_each_in_box(p - m, p + m, [&](int j) {
      if (j > i && is_active(team, j) && within<D>(p, pos[static_cast<std::size_t>(j)], R))
        out.push_back(j);
    });
    std::sort(out.begin(), out.end());
  }
  std::vector<Edge> edges;
  for (int i = 0; i < n; ++i)
    for (const int j : nbr[static_cast<std::size_t>(i)]) edges.push_back({i, j});
  return edges;
}

struct Disconnection {
  int a = -1, b = -1;  // a: smallest member of the group, b: smallest member not reached from a
  int group = 0;
  int components = 0;  // within that group
};

// Connectivity of the active robots (per declared group) under `edges`.
std::optional<Disconnection> find_disconnection(int n, std::span<const Edge> edges,
                                                const TeamFlags& team) {
  const bool grouped = !team.partition.empty();
  auto group = [&](int i) { return grouped ? team.partition[static_cast<std::size_t>(i)] : 0; };
  UnionFind uf(n);
  for (const auto& [i, j] : edges)
    if (group(i) == group(j)) uf.unite(i, j);
  std::map<int, int> first;  // group -> smallest active member
  std::optional<Disconnection> bad;
  for (int i = 0; i < n && !bad; ++i) {
    if (!is_active(team, i)) continue;
    const auto [it, fresh] = first.emplace(group(i), i);
    if (!fresh && uf.find(i) != uf.find(it->second)) bad = Disconnection{it->second, i, group(i)};
  }
  if (!bad) return bad;
  std::vector<int> roots;
  for (int i = 0; i < n; ++i)
    if (is_active(team, i) && group(i) == bad->group) roots.push_back(uf.find(i));
  std::sort(roots.begin(), roots.end());
  bad->components = static_cast<int>(std::unique(roots.begin(), roots.end()) - roots.begin());
  return bad;
}

std::string disconnection_detail(const Disconnection& d, const char* graph, bool grouped) {
  std::string s = std::string(graph) + " graph: robots " + std::to_string(d.a) + " and " +
                  std::to_string(d.b) + " are not connected (" + std::to_string(d.components) +
                  " components";
  if (grouped) s += " in group " + std::to_string(d.group);
  return s + ")";
}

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
struct Certifier<D>::Impl {
  Impl(const WorldOf<D>& w, const CertDef& d) : world(w), def(d), scene(w, d.r, SensingDef{.range = d.R, .rebuild_every_update = true}) {}
  const WorldOf<D>& world;
  CertDef def;
  SensingScene<D> scene;

  std::optional<CertificateResult> check_static(int step, std::span<const Vec<D>> pos,
                                                const TeamFlags& team);
  std::optional<CertificateResult> check_match(int step, std::span<const Vec<D>> before,
                                               std::span<const Move<D>> moves,
                                               std::span<const Vec<D>> after);
  std::optional<CertificateResult> check_moves(int step, std::span<const Move<D>> moves);
  std::optional<CertificateResult> check_standing(int step, std::span<const Vec<D>> before,
                                                  std::span<const Move<D>> moves);
  std::optional<CertificateResult> check_movers(int step, std::span<const Move<D>> moves);

  // Sight flags of `comm` into `los`: from the scene for every edge, or only for the edges a
  // change since the last sight check may have flipped (the others keep their verdict).
  void sight_flags(std::span<const Vec<D>> pos, const TeamFlags& team, std::span<const Edge> comm);
  bool sight_from_scratch(std::span<const Vec<D>> pos, const TeamFlags& team);
  void mark_near_movers(std::span<const Vec<D>> pos, std::span<const Edge> comm);

  std::vector<std::uint8_t> moving;  // per robot: it has a move this step
  std::vector<int> cand, order;
  std::vector<std::uint32_t> near;
  // Its own indexes (never the planner's), kept between steps: few bodies change cell.
  PointGrid<D> after_grid, before_grid, comm_grid;

  // Its own record of the last check that decided sight (positions, team, sorted communication
  // edges and their verdicts), never planner data.
  bool seen_valid = false;
  int since_full = 0;  // sight checks since the last one from scratch
  std::vector<Vec<D>> seen_pos;
  std::vector<std::uint8_t> seen_active;
  std::vector<int> seen_partition;
  std::vector<Edge> seen_edges;
  std::vector<std::uint8_t> seen_los;
  // Per-check scratch, reused.
  std::vector<std::uint8_t> los, moved, suspect, sub_los;
  std::vector<Vec<D>> mover_pts;  // old and new centres of the robots that moved
  std::vector<int> first_edge, ask;
  std::vector<Edge> sub;
};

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
  if (const int i =
          first_index(n, [&](int k) { return !point_clear_of_obstacles(world, at(k), r); });
      i >= 0) {
    return violated(ViolationKind::ObstacleClearance, step, {i},
                    "robot " + std::to_string(i) + " at " + point<D>(at(i)) +
                        " is closer than r = " + num(r) + " to an obstacle");
  }
  if (r > 0) {
    PointGrid<D>& grid = after_grid;
    grid.build(pos, 2 * r);
    std::vector<int> partner(static_cast<std::size_t>(n), INT_MAX);
    const Vec<D> m = Vec<D>::Constant(2 * r);
#pragma omp parallel for schedule(dynamic, 64) if (n > kParallelMin)
    for (int i = 0; i < n; ++i) {
      int& best = partner[static_cast<std::size_t>(i)];
      grid.for_each_in_box(at(i) - m, at(i) + m, [&](int j) {
        if (j > i && j < best && compare_distance<D>(at(i), at(j), 2 * r) == Sign::Negative)
          best = j;
      });
    }
    for (int i = 0; i < n; ++i) {
      const int j = partner[static_cast<std::size_t>(i)];
      if (j == INT_MAX) continue;
      return violated(ViolationKind::Collision, step, {i, j},
                      "robots " + std::to_string(i) + " at " + point<D>(at(i)) + " and " +
                          std::to_string(j) + " at " + point<D>(at(j)) +
                          " are closer than 2r = " + num(2 * r));
    }
  }
  const bool grouped = !team.partition.empty();
  std::vector<Edge> comm = comm_edges<D>(pos, def.R, team, comm_grid);
  if (const auto d = find_disconnection(n, comm, team)) {
    return violated(ViolationKind::CommDisconnected, step, {d->a, d->b},
                    disconnection_detail(*d, "communication", grouped));
  }
  sight_flags(pos, team, comm);
  std::vector<Edge> sensing;
  for (std::size_t k = 0; k < comm.size(); ++k)
    if (los[k]) sensing.push_back(comm[k]);
  seen_valid = true;
  seen_pos.assign(pos.begin(), pos.end());
  seen_active.assign(team.active.begin(), team.active.end());
  seen_partition.assign(team.partition.begin(), team.partition.end());
  seen_edges = std::move(comm);
  seen_los.swap(los);
  if (const auto d = find_disconnection(n, sensing, team)) {
    return violated(ViolationKind::SensingDisconnected, step, {d->a, d->b},
                    disconnection_detail(*d, "sensing", grouped));
  }
  return std::nullopt;
}

namespace {
template <int D>
bool same_bits(const Vec<D>& a, const Vec<D>& b) {
  for (int k = 0; k < D; ++k)
    if (std::bit_cast<std::uint64_t>(a[k]) != std::bit_cast<std::uint64_t>(b[k])) return false;
  return true;
}
}  // namespace

// Whether this sight check must ask the scene about every edge; otherwise fills `moved` and
// `mover_pts` against the last check.
template <int D>
bool Certifier<D>::Impl::sight_from_scratch(std::span<const Vec<D>> pos, const TeamFlags& team) {
  const std::size_t n = pos.size();
  if (def.from_scratch || !seen_valid || since_full + 1 >= def.full_every ||
      seen_pos.size() != n || !std::ranges::equal(seen_active, team.active) ||
      !std::ranges::equal(seen_partition, team.partition))
    return true;
  moved.assign(n, 0);
  mover_pts.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (same_bits<D>(pos[i], seen_pos[i])) continue;
    moved[i] = 1;
    mover_pts.push_back(seen_pos[i]);
    mover_pts.push_back(pos[i]);
  }
  return mover_pts.size() / 2 > n / 4;
}

// suspect[k] = 1 for the edges k of `comm` between two robots that did not move whose closed
// segment lies within r of a mover's old or new centre (its verdict may have changed). Such an
// edge has both end points within R + r of that centre, so a box of half-width R + r (padded far
// above the rounding of its corners) around it holds its first end point; decided exactly.
template <int D>
void Certifier<D>::Impl::mark_near_movers(std::span<const Vec<D>> pos,
                                          std::span<const Edge> comm) {
  const std::size_t n = pos.size();
  first_edge.assign(n + 1, 0);
  for (const Edge& e : comm) ++first_edge[static_cast<std::size_t>(e[0]) + 1];
  for (std::size_t i = 0; i < n; ++i) first_edge[i + 1] += first_edge[i];
  suspect.assign(comm.size(), 0);
  const double r = def.r, h0 = def.R + def.r;
  for (const Vec<D>& c : mover_pts) {
    const double h = h0 + 1e-9 * (h0 + c.cwiseAbs().maxCoeff());
    const Vec<D> m = Vec<D>::Constant(h);
    comm_grid.for_each_in_box(c - m, c + m, [&](int i) {
      const auto u = static_cast<std::size_t>(i);
      if (moved[u]) return;
      for (int k = first_edge[u]; k < first_edge[u + 1]; ++k) {
        const auto kk = static_cast<std::size_t>(k);
        const auto j = static_cast<std::size_t>(comm[kk][1]);
        if (suspect[kk] || moved[j] || surely_far_from_segment<D>(c, pos[u], pos[j], r)) continue;
        if (compare_point_segment_distance<D>(c, pos[u], pos[j], r) != Sign::Positive)
          suspect[kk] = 1;
      }
    });
  }
}

template <int D>
void Certifier<D>::Impl::sight_flags(std::span<const Vec<D>> pos, const TeamFlags& team,
                                     std::span<const Edge> comm) {
  if (sight_from_scratch(pos, team)) {
    scene.update_robots(pos);
    scene.sensing_flags(comm, los);
    since_full = 0;
    return;
  }
  ++since_full;
  mark_near_movers(pos, comm);
  // Both edge lists are sorted: walk the old one alongside. An edge keeps its verdict when it
  // existed, no end point moved and no mover came or left near it; obstacles are static.
  los.assign(comm.size(), 0);
  ask.clear();
  std::size_t o = 0;
  for (std::size_t k = 0; k < comm.size(); ++k) {
    const Edge& e = comm[k];
    while (o < seen_edges.size() && seen_edges[o] < e) ++o;
    const bool kept = o < seen_edges.size() && seen_edges[o] == e && !suspect[k] &&
                      !moved[static_cast<std::size_t>(e[0])] &&
                      !moved[static_cast<std::size_t>(e[1])];
    if (kept) los[k] = seen_los[o];
    else ask.push_back(static_cast<int>(k));
  }
  if (ask.empty()) return;
  sub.clear();
  for (const int k : ask) sub.push_back(comm[static_cast<std::size_t>(k)]);
  scene.update_robots(pos);
  scene.sensing_flags(sub, sub_los);
  for (std::size_t a = 0; a < ask.size(); ++a) los[static_cast<std::size_t>(ask[a])] = sub_los[a];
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

template <int D>
std::vector<int> communication_components(std::span<const Vec<D>> pos, double R,
                                          std::span<const std::uint8_t> active) {
  const int n = static_cast<int>(pos.size());
  const TeamFlags team{active, {}};
  UnionFind uf(n);
  PointGrid<D> grid;
  for (const auto& [i, j] : comm_edges<D>(pos, R, team, grid)) uf.unite(i, j);
  std::vector<int> label(static_cast<std::size_t>(n), -1);
  std::unordered_map<int, int> root_label;
  for (int i = 0; i < n; ++i) {
    if (!is_active(team, i)) continue;
    const auto [it, fresh] = root_label.emplace(uf.find(i), static_cast<int>(root_label.size()));
    label[static_cast<std::size_t>(i)] = it->second;
  }
  return label;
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
template std::vector<int> communication_components<2>(std::span<const Vec2>, double,
                                                      std::span<const std::uint8_t>);
template std::vector<int> communication_components<3>(std::span<const Vec3>, double,
                                                      std::span<const std::uint8_t>);

}  // namespace ripsnav
