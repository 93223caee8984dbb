// The certificate's communication and sensing graphs, re-derived around what moved since the
// last check (README, "Incremental certificate in a mission").
#include <algorithm>

#include "coordination/mission/certificate_impl.hpp"
#include "geometry/predicates.hpp"

namespace ripsnav {

using cert_detail::same_bits;
using cert_detail::violated;

namespace {
// One order of places for the movers' old and new centres (coordinates, lexicographically).
template <int D>
bool place_less(const Vec<D>& a, const Vec<D>& b) {
  return std::lexicographical_compare(a.data(), a.data() + D, b.data(), b.data() + D);
}
}  // namespace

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
  left.clear();
  arrived.clear();
  for (const int i : movers) {
    left.push_back(static_cast<std::size_t>(i));
    arrived.push_back(pos[static_cast<std::size_t>(i)]);
  }
  std::sort(left.begin(), left.end(), [&](std::size_t a, std::size_t b) {
    return place_less<D>(seen_pos[a], seen_pos[b]) || (!place_less<D>(seen_pos[b], seen_pos[a]) && a < b);
  });
  std::sort(arrived.begin(), arrived.end(), place_less<D>);
  mover_pts.clear();
  std::size_t a = 0, b = 0;
  while (a < left.size() || b < arrived.size()) {
    if (b == arrived.size() || (a < left.size() && place_less<D>(seen_pos[left[a]], arrived[b]))) {
      mover_pts.push_back(seen_pos[left[a++]]);
    } else if (a == left.size() || place_less<D>(arrived[b], seen_pos[left[a]])) {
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
  const auto it = std::lower_bound(left.begin(), left.end(), p, [&](std::size_t m, const Vec<D>& q) {
    return place_less<D>(seen_pos[m], q);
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

#define RIPSNAV_CERT_GRAPHS(D)                                                                    \
  template bool Certifier<D>::Impl::graphs_from_scratch(std::span<const Vec<D>>, const TeamFlags&); \
  template int Certifier<D>::Impl::left_from(const Vec<D>&) const;                                   \
  template void Certifier<D>::Impl::build_comm(std::span<const Vec<D>>, const TeamFlags&, bool);     \
  template bool Certifier<D>::Impl::still_connected(std::span<const Vec<D>>, const TeamFlags&,        \
                                                    std::span<const Edge>,                           \
                                                    std::span<const std::uint8_t>);                  \
  template std::optional<CertificateResult> Certifier<D>::Impl::check_graphs(                        \
      int, std::span<const Vec<D>>, const TeamFlags&);                                              \
  template void Certifier<D>::Impl::mark_near_movers(std::span<const Vec<D>>);                       \
  template void Certifier<D>::Impl::sight_flags(std::span<const Vec<D>>, const TeamFlags&, bool);
RIPSNAV_CERT_GRAPHS(2)
RIPSNAV_CERT_GRAPHS(3)
#undef RIPSNAV_CERT_GRAPHS

}  // namespace ripsnav
