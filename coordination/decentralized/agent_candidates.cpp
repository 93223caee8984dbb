// Candidates and fences (stage 1's end, stage 3's CHECK). The robot decides which fences it owns
// (ridges whose lowest vertex is itself) and their virtual nodes, from its own position and the
// neighbour positions of the HELLOs; it drops the candidates it alone can rule out (its own
// sensing of the node, the bodies it knows, its sensing edges). In a CHECK it witnesses, for each
// candidate of the batch, for its own body, its own sensing edges and, as a vertex, its sight to
// the node (CHECK's DOWN carries the candidates and their vertices; the bits go up with UP).
#include <algorithm>

#include "coordination/decentralized/agent_impl.hpp"
#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"
#include "geometry/virtual_node.hpp"

namespace ripsnav {

using namespace agent_detail;

template <int D>
void Agent<D>::Impl::build_owned(int k) {
  if (cands.built[k]) return;
  cands.built[k] = true;
  if (k == 0 && fences_memo_valid()) {
    cands.owned[0] = cands.memo_fences;
    cands.owned_fences = cands.memo_owned_fences;
    return;
  }
  cands.pending.clear();
  if (k == 0) build_fences();
  else if (k == D) build_passage();
  else build_degenerate(D - 1 - k);
  sense_pending(k);
  std::sort(cands.owned[k].begin(), cands.owned[k].end(), [](const Cand& a, const Cand& b) { return a.key < b.key; });
  if (k == 0) {
    cands.memo_fences = cands.owned[0];
    cands.memo_owned_fences = cands.owned_fences;
    cands.memo_sens = view.sens;
    cands.memo_nbr_edges = view.nbr_edges;
    cands.memo_h_gen = cands.h_gen;
    cands.memo_valid = true;
  }
}

// My fences and their candidates depend only on where I and the robots I hear stand, on my
// sensing edges (the filter) and on the heuristic: last epoch's hold when none changed.
template <int D>
bool Agent<D>::Impl::fences_memo_valid() const {
  return cands.memo_valid && memo.same_neighbourhood && cands.memo_h_gen == cands.h_gen &&
         cands.memo_sens == view.sens && cands.memo_nbr_edges == view.nbr_edges;
}

// Some known body other than skip_a, skip_b within c of segment [a,b] (strict: < c).
template <int D>
bool Agent<D>::Impl::known_body_near(const Vec<D>& a, const Vec<D>& b, double c, bool strict,
                                     int skip_a, int skip_b) const {
  const SegmentBox<D> box(a, b, c);
  const auto near = [&](const Vec<D>& q) {
    if (box.far(q)) return false;
    const Sign s = compare_point_segment_distance<D>(q, a, b, c);
    return strict ? s == Sign::Negative : s != Sign::Positive;
  };
  if (id != skip_a && id != skip_b && near(pos)) return true;
  for (const Nbr& w : view.nbrs)
    if (w.id != skip_a && w.id != skip_b && near(w.p)) return true;
  return false;
}

// What the owner can rule out alone, so that such a candidate never costs a round: the body
// does not fit, a body it hears is within 2r, one of its own sensing edges or one between two
// of its neighbours (their FLAGS) passes within r, or
// (a one-vertex simplex: the owner is the only possible viewer) it cannot see the node. Each is
// one of the CHECK round's rejections, decided on a subset of the same facts, so the round
// would reject it too; the centralized planner skips infeasible candidates without counting.
// The tests without sensing come first (here); the sensed ones for all the survivors of a kind
// go in one batch (sense_pending).
template <int D>
bool Agent<D>::Impl::locally_infeasible(const Vec<D>& p, bool sole_viewer, bool relay) const {
  const double r = def.robot.radius;
  if (compare_distance<D>(pos, p, 2 * r) == Sign::Negative) return true;
  for (const Nbr& w : view.nbrs)
    if (compare_distance<D>(w.p, p, 2 * r) == Sign::Negative) return true;
  // A relayed candidate (passage_relay) may touch sensing segments: CHECK decides those.
  if (relay) return sole_viewer && known_body_near(pos, p, r, false, id, -1);
  for (const int w : view.sens) {
    const Vec<D>& q = nbr(w)->p;
    if (!surely_far_from_segment<D>(p, pos, q, r) &&
        compare_point_segment_distance<D>(p, pos, q, r) != Sign::Positive)
      return true;
  }
  for (const auto& [a, b] : view.nbr_edge_pos)
    if (!surely_far_from_segment<D>(p, a, b, r) && compare_point_segment_distance<D>(p, a, b, r) != Sign::Positive)
      return true;
  return sole_viewer && known_body_near(pos, p, r, false, id, -1);
}

// The pending candidates' sensing in one batch: the body fits at the node and, for a sole
// viewer, its own move there is swept clear (asked only when the body fits).
template <int D>
void Agent<D>::Impl::sense_pending(int k) {
  sense_q.clear();
  for (const auto& [c, sole] : cands.pending) {
    sense_q.push_back({SenseKind::BodyFits, c.p, c.p, false});
    if (sole) sense_q.push_back({SenseKind::SweptClear, pos, c.p, true});
  }
  sense_batch();
  std::size_t at = 0;
  for (const auto& [c, sole] : cands.pending) {
    bool ok = sense_a[at++] != 0;
    if (sole) ok = sense_a[at++] != 0;  // 0 when the body did not fit (if_prev)
    if (ok) cands.owned[k].push_back(c);
  }
  cands.pending.clear();
}

// Fences whose lowest vertex is me: ridges (me, ...) of my neighbours, apexes = their common
// neighbours, all of which I know. Same predicates and vertex order as find_fences.
template <int D>
void Agent<D>::Impl::build_fences() {
  const double R = def.planner.R, delta = def.planner.delta;
  std::vector<const Nbr*> up;
  for (const Nbr& w : view.nbrs)
    if (w.id > id) up.push_back(&w);
  const auto add_ridge = [&](const std::array<const Nbr*, D - 1>& others) {
    std::array<Vec<D>, D> v;
    std::array<int, D> sim;
    v[0] = pos;
    sim[0] = id;
    for (int m = 0; m < D - 1; ++m) {
      v[static_cast<std::size_t>(m + 1)] = others[static_cast<std::size_t>(m)]->p;
      sim[static_cast<std::size_t>(m + 1)] = others[static_cast<std::size_t>(m)]->id;
    }
    const std::span<const Vec<D>> fence(v);
    if (!affinely_independent<D>(fence)) return;
    bool ps = false, ng = false;
    for (const Nbr& a : view.nbrs) {
      bool common = true, in_ridge = false;
      for (const Nbr* o : others) {
        if (o->id == a.id) in_ridge = true;
        else if (!within<D>(a.p, o->p, R)) common = false;
      }
      if (in_ridge || !common) continue;
      const Side s = side_of_fence<D>(fence, a.p);
      ps |= s == Side::Positive;
      ng |= s == Side::Negative;
      if (ps && ng) return;
    }
    ++cands.owned_fences;
    for (const Side side : {Side::Positive, Side::Negative}) {
      if ((side == Side::Positive && ps) || (side == Side::Negative && ng)) continue;
      const VirtualNode<D> vn = virtual_node<D>(fence, side, R, delta);
      if (!vn.ok()) continue;
      if (locally_infeasible(vn.p, false)) continue;
      Cand c;
      c.p = vn.p;
      c.key.key = h->value(vn.p);
      c.key.kind = 0;
      for (int d = 0; d < D; ++d) c.key.simplex[static_cast<std::size_t>(d)] = sim[static_cast<std::size_t>(d)];
      c.key.side = static_cast<std::int8_t>(to_int(side));
      cands.pending.emplace_back(c, false);
    }
  };
  if constexpr (D == 2) {
    for (const Nbr* a : up) add_ridge({a});
  } else {
    for (std::size_t i = 0; i < up.size(); ++i)
      for (std::size_t j = i + 1; j < up.size(); ++j)
        if (within<D>(up[i]->p, up[j]->p, R)) add_ridge({up[i], up[j]});
  }
}

template <int D>
Vec<D> Agent<D>::Impl::vertex_pos(int v) const {
  if (v == id) return pos;
  const Nbr* w = nbr(v);
  RIPSNAV_ASSERT(w != nullptr, "simplex vertex is a neighbour of its owner");
  return w->p;
}

// What this robot witnesses about the candidate: its own body, its own sensing edges, its own
// sight to the node when it is a vertex, and whether it anchors the node. Two passes over a
// CHECK's batch: ask (append the sensing queries to sense_q; bits meaningless), then answer (read
// them from sense_a at `at`, in the same order: every test before a query is local).
template <int D>
int Agent<D>::Impl::witness(const Current& c, bool ask, std::size_t& at) {
  const double r = def.robot.radius, R = def.planner.R;
  const Vec<D>& p = c.p;
  const auto sensed = [&](SenseKind k, const Vec<D>& a, const Vec<D>& b) {
    if (ask) {
      sense_q.push_back({k, a, b, false});
      return false;
    }
    return sense_a[at++] != 0;
  };
  int bits = 0;
  const int slot = slot_in(c);
  if (slot == 0 && !sensed(SenseKind::BodyFits, p, p)) bits |= kObstacle;
  if (compare_distance<D>(pos, p, 2 * r) == Sign::Negative) bits |= kOverlap;
  // The planner's passage_relay: an edge within r of the node counts only when one of its ends
  // does not sense the node (within R - r, clear sight, no body on the way); each end witnesses
  // for itself, so every end of every cut edge reports.
  const bool relay = def.planner.passage_relay && c.key.kind == D;
  bool cut = false;
  for (const int w : view.sens) {
    if (w < id && !relay) continue;
    const Vec<D>& q = nbr(w)->p;
    if (!surely_far_from_segment<D>(p, pos, q, r) &&
        compare_point_segment_distance<D>(p, pos, q, r) != Sign::Positive)
      cut = true;
  }
  if (cut && !relay) bits |= kCuts;
  if (cut && relay &&
      !(within<D>(pos, p, R - r) && !known_body_near(pos, p, r, false, id, -1) &&
        sensed(SenseKind::SightClear, pos, p)))
    bits |= kCuts;
  if (slot >= 0 && !known_body_near(pos, p, r, false, id, -1) && sensed(SenseKind::SweptClear, pos, p)) {
    bits |= 1 << (kViewerShift + slot);
    if (!(my_incapable <= c.key.key)) bits |= kMaybeCapable;
  }
  for (int s = 0; s < c.nv; ++s) {
    const int v = c.key.simplex[static_cast<std::size_t>(s)];
    if (v == id) continue;
    if (compare_point_segment_distance<D>(pos, c.verts[static_cast<std::size_t>(s)], p, 2 * r) == Sign::Negative)
      bits |= 1 << (kHeadShift + s);
    if (within<D>(p, pos, R - r) && !known_body_near(p, pos, r, false, id, v) && sensed(SenseKind::SightClear, p, pos))
      bits |= 1 << (kAnchorShift + s);
  }
  return bits;
}

#define RIPSNAV_AGENT_CANDIDATES(D)                                                                   \
  template void Agent<D>::Impl::build_owned(int);                                                     \
  template bool Agent<D>::Impl::fences_memo_valid() const;                                            \
  template bool Agent<D>::Impl::known_body_near(const Vec<D>&, const Vec<D>&, double, bool, int, int) \
      const;                                                                                          \
  template bool Agent<D>::Impl::locally_infeasible(const Vec<D>&, bool, bool) const;                  \
  template void Agent<D>::Impl::sense_pending(int);                                                   \
  template void Agent<D>::Impl::build_fences();                                                       \
  template Vec<D> Agent<D>::Impl::vertex_pos(int) const;                                              \
  template int Agent<D>::Impl::witness(const Current&, bool, std::size_t&);
RIPSNAV_AGENT_CANDIDATES(2)
RIPSNAV_AGENT_CANDIDATES(3)
#undef RIPSNAV_AGENT_CANDIDATES

}  // namespace ripsnav
