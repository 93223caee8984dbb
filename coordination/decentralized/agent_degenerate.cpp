// Stage 6, degenerate kinds. When no fence candidate is feasible the team tries degenerate-(d-2)
// .. degenerate-0 candidates (stage 3's rounds again, kind by kind). The robot decides the
// candidates of the simplices it owns (itself; in 3D also its edges to higher ids) from its own
// position, its neighbours' (HELLO) and the goal heuristic's descent at their centre, and drops
// those it alone can rule out (locally_infeasible, then one sensing batch: sense_pending).
#include "coordination/decentralized/agent_impl.hpp"
#include "geometry/virtual_node.hpp"

namespace ripsnav {

using namespace agent_detail;

// Degenerate-k candidates of my simplices (me; in 3D also my edges to higher ids), with the
// planner's four rings (R - delta and half of it, along g and -g; sample offsets 0/100/200/300).
template <int D>
void Agent<D>::Impl::build_degenerate(int k) {
  const int kidx = 1 + (D - 2 - k);
  const double R = def.planner.R, delta = def.planner.delta;
  const double half = 0.5 * (R + delta);
  const auto emit = [&](std::span<const int> simplex, std::span<const Vec<D>> pts) {
    Vec<D> c = Vec<D>::Zero();
    for (const Vec<D>& q : pts) c += q;
    const Vec<D> g = h->descent(c / static_cast<double>(pts.size()));
    for (int ring = 0; ring < 4; ++ring) {
      const bool back = ring % 2 == 1;
      if (back && !def.planner.degenerate_both_ways) continue;
      if (ring >= 2 && !def.planner.degenerate_short_ring) continue;
      const double dl = ring >= 2 ? half : delta;
      const Vec<D> gd = back ? Vec<D>(-g) : g;
      std::vector<DegenerateCandidate<D>> found;
      if (pts.size() == 1) {
        found = degenerate_vertex_candidates<D>(pts[0], gd, Vec<D>(pts[0] + gd), R, dl);
      } else if constexpr (D == 3) {
        found = degenerate_edge_candidates(pts[0], pts[1], gd, Vec3(0.5 * (pts[0] + pts[1]) + gd), R, dl);
      }
      for (const auto& dc : found) {
        const bool sole = simplex.size() == 1;
        if (locally_infeasible(dc.p, sole)) continue;
        Cand cd;
        cd.p = dc.p;
        cd.key.key = h->value(dc.p);
        cd.key.kind = static_cast<std::int8_t>(kidx);
        for (std::size_t m = 0; m < simplex.size(); ++m) cd.key.simplex[m] = simplex[m];
        cd.key.side = 0;
        cd.key.sample = dc.sample + 100 * ring;
        cands.pending.emplace_back(cd, sole);
      }
    }
  };
  if (k == 0) {
    const std::array<int, 1> s{id};
    const std::array<Vec<D>, 1> p{pos};
    emit(s, p);
  } else {
    for (const Nbr& w : view.nbrs) {
      if (w.id < id) continue;
      const std::array<int, 2> s{id, w.id};
      const std::array<Vec<D>, 2> p{pos, w.p};
      emit(s, p);
    }
  }
}

// The passage kind (planner: Candidates::passage_candidates): the points of my geodesic descent
// path within R - delta, one per r/2 of arc, sample = index along the path; I am the only viewer.
template <int D>
void Agent<D>::Impl::build_passage() {
  const double L = def.planner.R - def.planner.delta;
  const std::vector<Vec<D>> pts = h->descent_path(pos, L, 0.5 * def.robot.radius);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    if (locally_infeasible(pts[k], true, def.planner.passage_relay)) continue;
    Cand cd;
    cd.p = pts[k];
    cd.key.key = h->value(pts[k]);
    cd.key.kind = static_cast<std::int8_t>(D);
    cd.key.simplex[0] = id;
    cd.key.side = 0;
    cd.key.sample = static_cast<int>(k);
    cands.pending.emplace_back(cd, true);
  }
}

template void Agent<2>::Impl::build_passage();
template void Agent<3>::Impl::build_passage();
template void Agent<2>::Impl::build_degenerate(int);
template void Agent<3>::Impl::build_degenerate(int);

}  // namespace ripsnav
