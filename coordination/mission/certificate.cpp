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

CertificateResult violated(ViolationKind kind, int step, std::vector<int> robots,
                           std::string detail) {
  CertificateResult res;
  res.status = CertStatus::Violated;
  res.violation = {kind, step, std::move(robots), std::move(detail)};
  return res;
}

using cert::is_active;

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
  Impl(const WorldOf<D>& w, const CertDef& d)
      : world(w),
        def(d),
        scene(w, d.r, SensingDef{.range = d.R, .rebuild_every_update = true}),
        few_scene(w, d.r, SensingDef{.range = d.R}) {}
  const WorldOf<D>& world;
  CertDef def;
  // Asked about every edge (rebuilds its Embree bodies), and about the few edges near movers
  // (decides bodies with its exact grid after a small update): same answers.
  SensingScene<D> scene, few_scene;

  std::optional<CertificateResult> check_static(int step, std::span<const Vec<D>> pos,
                                                const TeamFlags& team);
  std::optional<CertificateResult> check_graphs(int step, std::span<const Vec<D>> pos,
                                                const TeamFlags& team);
  std::optional<CertificateResult> check_match(int step, std::span<const Vec<D>> before,
                                               std::span<const Move<D>> moves,
                                               std::span<const Vec<D>> after);
  std::optional<CertificateResult> check_moves(int step, std::span<const Move<D>> moves);
  std::optional<CertificateResult> check_standing(int step, std::span<const Vec<D>> before,
                                                  std::span<const Move<D>> moves);
  std::optional<CertificateResult> check_movers(int step, std::span<const Move<D>> moves);

  // First robot closer than r to an obstacle, or -1; first colliding pair (smallest i, then j).
  int first_unclear(std::span<const Vec<D>> pos, bool full);
  std::optional<Edge> first_collision(std::span<const Vec<D>> pos, bool full);
  void all_collisions(std::span<const Vec<D>> pos);
  // Communication edges into `comm`: all from the grid, or the last check's edges between robots
  // that did not move and the edges of the movers.
  void build_comm(std::span<const Vec<D>> pos, const TeamFlags& team, bool incremental);
  // Sight flags of `comm` into `los`: from the scene for every edge, or only for the edges a
  // change since the last sight check may have flipped (the others keep their verdict).
  // Incremental: also adds to sensing_removed the edges that lost sight.
  void sight_flags(std::span<const Vec<D>> pos, const TeamFlags& team, bool incremental);
  bool graphs_from_scratch(std::span<const Vec<D>> pos, const TeamFlags& team);
  void mark_near_movers(std::span<const Vec<D>> pos);
  int left_from(const Vec<D>& p) const;
  // Whether the graph `comm` (flags `keep`, or all) is connected in every group, decided locally
  // around the edges `lost` since the last check (whose graph was connected), if that is cheap.
  bool still_connected(std::span<const Vec<D>> pos, const TeamFlags& team,
                       std::span<const Edge> lost, std::span<const std::uint8_t> keep);

  std::vector<std::uint8_t> moving;  // per robot: it has a move this step
  std::vector<int> cand, order;
  std::vector<std::uint32_t> near;
  // Its own indexes (never the planner's), kept between steps: few bodies change cell.
  PointGrid<D> after_grid, before_grid, comm_grid;

  // Its own record of earlier checks, never planner data. Each part holds the positions it was
  // decided at; a part is re-derived only around the robots whose position bits changed since.
  int static_since_full = 0;  // static checks since the last one from scratch
  // Per robot: its position at its last clearance test, and the verdict.
  std::vector<Vec<D>> clear_pos;
  std::vector<std::uint8_t> clear_ok;
  // Every pair closer than 2r at coll_pos (sorted).
  bool coll_valid = false;
  std::vector<Vec<D>> coll_pos;
  std::vector<Edge> coll_pairs, coll_fresh;
  std::vector<int> coll_movers;
  std::vector<std::uint8_t> coll_moved;
  // The last check whose communication graph was connected: positions, team, sorted
  // communication edges, their sight verdicts, and whether its sensing graph was connected.
  bool seen_valid = false, seen_sensing_ok = false;
  int since_full = 0;  // graph checks since the last one from scratch
  std::vector<Vec<D>> seen_pos;
  std::vector<std::uint8_t> seen_active;
  std::vector<int> seen_partition;
  std::vector<Edge> seen_edges;
  std::vector<std::uint8_t> seen_los;
  // Per-check scratch, reused.
  std::vector<Edge> comm, fresh, comm_removed, sensing_removed, sub;
  std::vector<std::uint8_t> los, moved, suspect, sub_los;
  std::vector<int> movers, first_edge, ask, relabelled, comm_seen, fresh_seen;
  std::vector<std::size_t> left;   // the movers, by their centre at the last check
  std::vector<Vec<D>> arrived;     // the movers' centres now, sorted (scratch)
  std::vector<Vec<D>> mover_pts;   // the changed places: old or new centres, not both
  cert::LocalReach<D> reach;
};

namespace {
template <int D>
bool same_bits(const Vec<D>& a, const Vec<D>& b) {
  for (int k = 0; k < D; ++k)
    if (std::bit_cast<std::uint64_t>(a[k]) != std::bit_cast<std::uint64_t>(b[k])) return false;
  return true;
}
}  // namespace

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

// Whether this graph check must be from scratch; otherwise fills `moved`, `movers`, `left`
// (the movers by their old centre) and `mover_pts` (the changed places) against the last check.
template <int D>
bool Certifier<D>::Impl::graphs_from_scratch(std::span<const Vec<D>> pos, const TeamFlags& team) {
  const std::size_t n = pos.size();
  // No active flags means all active: the mission's first check has none, its steps have them.
  const auto same_active = [&] {
    if (seen_active.empty() || team.active.empty()) {
      const auto flags = seen_active.empty() ? team.active : std::span<const std::uint8_t>(seen_active);
      return std::ranges::all_of(flags, [](std::uint8_t a) { return a != 0; });
    }
    return std::ranges::equal(seen_active, team.active);
  };
  if (def.from_scratch || !seen_valid || since_full + 1 >= def.full_every ||
      seen_pos.size() != n || !same_active() || !std::ranges::equal(seen_partition, team.partition))
    return true;
  moved.assign(n, 0);
  movers.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (same_bits<D>(pos[i], seen_pos[i])) continue;
    moved[i] = 1;
    movers.push_back(static_cast<int>(i));
  }
  if (movers.size() > n / 4) return true;
  // The robots that did not move stand where they stood, so the bodies' places changed only
  // where the movers' old and new centres differ as multisets (a push moves robots into places
  // others left: most of them are both).
  const auto place_less = [](const Vec<D>& a, const Vec<D>& b) {
    return std::lexicographical_compare(a.data(), a.data() + D, b.data(), b.data() + D);
  };
  left.clear();
  arrived.clear();
  for (const int i : movers) {
    left.push_back(static_cast<std::size_t>(i));
    arrived.push_back(pos[static_cast<std::size_t>(i)]);
  }
  std::sort(left.begin(), left.end(), [&](std::size_t a, std::size_t b) {
    return place_less(seen_pos[a], seen_pos[b]) || (!place_less(seen_pos[b], seen_pos[a]) && a < b);
  });
  std::sort(arrived.begin(), arrived.end(), place_less);
  mover_pts.clear();
  std::size_t a = 0, b = 0;
  while (a < left.size() || b < arrived.size()) {
    if (b == arrived.size() || (a < left.size() && place_less(seen_pos[left[a]], arrived[b]))) {
      mover_pts.push_back(seen_pos[left[a++]]);
    } else if (a == left.size() || place_less(arrived[b], seen_pos[left[a]])) {
      mover_pts.push_back(arrived[b++]);
    } else {
      ++a, ++b;  // the same bits left and arrived: that body's place did not change
    }
  }
  return false;
}

// The mover that stood at p at the last check (the smallest id if several), or -1.
template <int D>
int Certifier<D>::Impl::left_from(const Vec<D>& p) const {
  const auto place_less = [](const Vec<D>& x, const Vec<D>& y) {
    return std::lexicographical_compare(x.data(), x.data() + D, y.data(), y.data() + D);
  };
  const auto it = std::lower_bound(left.begin(), left.end(), p, [&](std::size_t m, const Vec<D>& q) {
    return place_less(seen_pos[m], q);
  });
  return it != left.end() && same_bits<D>(seen_pos[*it], p) ? static_cast<int>(*it) : -1;
}

template <int D>
void Certifier<D>::Impl::build_comm(std::span<const Vec<D>> pos, const TeamFlags& team,
                                    bool incremental) {
  if (!incremental) {
    cert::comm_edges<D>(pos, def.R, team, comm_grid, comm);
  } else {
    comm_grid.build(pos, def.R / 2);
    fresh.clear();
    for (const int i : movers) cert::mover_edges<D>(pos, def.R, team, comm_grid, i, fresh);
    std::sort(fresh.begin(), fresh.end(), cert::edge_less);
    fresh.erase(std::unique(fresh.begin(), fresh.end()), fresh.end());
    // The last check's edges without a mover stay; a mover's edge that is not among its edges
    // now is lost (and lost to the sensing graph too if it had sight). comm_seen[k]: the index of
    // edge k among the last check's edges, or -1 if it is new.
    fresh_seen.assign(fresh.size(), -1);
    comm.clear();
    comm_seen.clear();
    comm_removed.clear();
    sensing_removed.clear();
    std::size_t f = 0;
    const auto emit_fresh_before = [&](std::uint64_t key) {
      for (; f < fresh.size() && cert::edge_key(fresh[f]) < key; ++f) {
        comm.push_back(fresh[f]);
        comm_seen.push_back(fresh_seen[f]);
      }
    };
    for (std::size_t o = 0; o < seen_edges.size(); ++o) {
      const Edge& e = seen_edges[o];
      if (!moved[static_cast<std::size_t>(e[0])] && !moved[static_cast<std::size_t>(e[1])]) {
        emit_fresh_before(cert::edge_key(e));
        comm.push_back(e);
        comm_seen.push_back(static_cast<int>(o));
        continue;
      }
      const auto it = std::lower_bound(fresh.begin(), fresh.end(), e, cert::edge_less);
      if (it != fresh.end() && cert::edge_key(*it) == cert::edge_key(e)) {
        fresh_seen[static_cast<std::size_t>(it - fresh.begin())] = static_cast<int>(o);
        continue;
      }
      if (cert::group_of(team, e[0]) != cert::group_of(team, e[1])) continue;
      comm_removed.push_back(e);
      if (seen_los[o]) sensing_removed.push_back(e);
    }
    emit_fresh_before(~std::uint64_t{0});  // above every key (ids are below 2^31)
  }
  const std::size_t n = pos.size();
  first_edge.assign(n + 1, 0);
  for (const Edge& e : comm) ++first_edge[static_cast<std::size_t>(e[0]) + 1];
  for (std::size_t i = 0; i < n; ++i) first_edge[i + 1] += first_edge[i];
}

template <int D>
bool Certifier<D>::Impl::still_connected(std::span<const Vec<D>> pos, const TeamFlags& team,
                                         std::span<const Edge> lost,
                                         std::span<const std::uint8_t> keep) {
  const int budget = 2048 + static_cast<int>(pos.size()) / 8;
  return reach.reconnected(pos, def.R, team, comm_grid, comm, first_edge, keep, lost, budget);
}

// Communication and sensing connectivity. The last check's graphs were connected (when it is
// kept), so only the edges they lost can disconnect them.
template <int D>
std::optional<CertificateResult> Certifier<D>::Impl::check_graphs(int step,
                                                                  std::span<const Vec<D>> pos,
                                                                  const TeamFlags& team) {
  const int n = static_cast<int>(pos.size());
  const bool grouped = !team.partition.empty();
  const bool incremental = !graphs_from_scratch(pos, team);
  if (incremental) ++since_full;
  else since_full = 0;
  build_comm(pos, team, incremental);
  if (!incremental || !still_connected(pos, team, comm_removed, {})) {
    if (const auto d = cert::find_disconnection(n, comm, {}, team)) {
      return violated(ViolationKind::CommDisconnected, step, {d->a, d->b},
                      cert::disconnection_detail(*d, "communication", grouped));
    }
  }
  sight_flags(pos, team, incremental);
  const bool sensing_ok =
      (incremental && seen_sensing_ok && still_connected(pos, team, sensing_removed, los)) ||
      !cert::find_disconnection(n, comm, los, team);
  seen_valid = true;
  seen_sensing_ok = sensing_ok;
  seen_pos.assign(pos.begin(), pos.end());
  seen_active.assign(team.active.begin(), team.active.end());
  seen_partition.assign(team.partition.begin(), team.partition.end());
  seen_edges.swap(comm);
  seen_los.swap(los);
  if (sensing_ok) return std::nullopt;
  const auto d = cert::find_disconnection(n, seen_edges, seen_los, team);
  return violated(ViolationKind::SensingDisconnected, step, {d->a, d->b},
                  cert::disconnection_detail(*d, "sensing", grouped));
}

// suspect[k] = 1 for the edges k of `comm` whose closed segment lies within r of a changed
// place (graphs_from_scratch; its verdict may have changed). Such an edge has both end points
// within R + r of that place, so a box of half-width R + r (padded far above the rounding of its
// corners) around it holds its first end point; decided exactly.
template <int D>
void Certifier<D>::Impl::mark_near_movers(std::span<const Vec<D>> pos) {
  suspect.assign(comm.size(), 0);
  mover_pts.erase(std::unique(mover_pts.begin(), mover_pts.end(),
                              [](const Vec<D>& a, const Vec<D>& b) { return same_bits<D>(a, b); }),
                  mover_pts.end());
  const double r = def.r, h0 = def.R + def.r;
  for (const Vec<D>& c : mover_pts) {
    const double h = h0 + 1e-9 * (h0 + c.cwiseAbs().maxCoeff());
    const Vec<D> m = Vec<D>::Constant(h);
    comm_grid.for_each_in_box(c - m, c + m, [&](int i) {
      const auto u = static_cast<std::size_t>(i);
      // The segment's end point u is within R + r of c (the padding dwarfs the rounding).
      if ((pos[u] - c).squaredNorm() > h * h) return;
      for (int k = first_edge[u]; k < first_edge[u + 1]; ++k) {
        const auto kk = static_cast<std::size_t>(k);
        const auto j = static_cast<std::size_t>(comm[kk][1]);
        if (suspect[kk] || surely_far_from_segment<D>(c, pos[u], pos[j], r)) continue;
        if (compare_point_segment_distance<D>(c, pos[u], pos[j], r) != Sign::Positive)
          suspect[kk] = 1;
      }
    });
  }
}

template <int D>
void Certifier<D>::Impl::sight_flags(std::span<const Vec<D>> pos, const TeamFlags& team,
                                     bool incremental) {
  if (!incremental) {
    scene.update_robots(pos);
    scene.sensing_flags(comm, los);
    return;
  }
  mark_near_movers(pos);
  // Sight is a function of the two end places and of the bodies within r of the segment
  // (obstacles are static). An edge with no changed place near it keeps the verdict of the last
  // check's edge between the same two places: its own when no end moved (so it existed:
  // build_comm), else the one between the robots that stood there.
  los.assign(comm.size(), 0);
  ask.clear();
  relabelled.clear();
  const auto stood = [&](int i) { return moved[static_cast<std::size_t>(i)] ? left_from(pos[static_cast<std::size_t>(i)]) : i; };
  for (std::size_t k = 0; k < comm.size(); ++k) {
    const Edge& e = comm[k];
    if (suspect[k]) {
      ask.push_back(static_cast<int>(k));
      continue;
    }
    if (!moved[static_cast<std::size_t>(e[0])] && !moved[static_cast<std::size_t>(e[1])]) {
      los[k] = seen_los[static_cast<std::size_t>(comm_seen[k])];
      continue;
    }
    const int a = stood(e[0]), b = stood(e[1]);
    const Edge was{std::min(a, b), std::max(a, b)};
    const auto it = std::lower_bound(seen_edges.begin(), seen_edges.end(), was, cert::edge_less);
    if (a < 0 || b < 0 || a == b || it == seen_edges.end() || cert::edge_key(*it) != cert::edge_key(was)) {
      ask.push_back(static_cast<int>(k));
      continue;
    }
    los[k] = seen_los[static_cast<std::size_t>(it - seen_edges.begin())];
    relabelled.push_back(static_cast<int>(k));
  }
  if (!ask.empty()) {
    sub.clear();
    for (const int k : ask) sub.push_back(comm[static_cast<std::size_t>(k)]);
    few_scene.update_robots(pos);
    few_scene.sensing_flags(sub, sub_los);
    for (std::size_t a = 0; a < ask.size(); ++a) los[static_cast<std::size_t>(ask[a])] = sub_los[a];
  }
  // An edge between two robots that had sight at the last check may have lost it: asked again,
  // or now between other places.
  const auto lost_sight = [&](int k) {
    const Edge& e = comm[static_cast<std::size_t>(k)];
    const int o = comm_seen[static_cast<std::size_t>(k)];
    if (!los[static_cast<std::size_t>(k)] && o >= 0 && seen_los[static_cast<std::size_t>(o)] &&
        cert::group_of(team, e[0]) == cert::group_of(team, e[1]))
      sensing_removed.push_back(e);
  };
  for (const int k : ask) lost_sight(k);
  for (const int k : relabelled) lost_sight(k);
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
