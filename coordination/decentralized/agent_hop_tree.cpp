// Stage 4, hop trees and the tail (Alg. 3, fixed). Once its depths are final the robot decides
// its parent in each graph by the centralized tie-break (heuristic value, id) among its
// neighbours one level up, from its own depth and the least depth each neighbour sent (DEPTH);
// whether it is a leaf, from its deeper neighbours' PARENT messages; and whether the path from
// the head down to it is clear, from its parent's PATHOK and its own edge to its parent. In the
// TREE round it offers itself as a tail (deepest leaf by LeafKey) when it qualifies; CAP counts
// the leaves before the best one against the planner's leaf cap.
#include <algorithm>

#include "coordination/decentralized/agent_impl.hpp"
#include "geometry/predicates.hpp"

namespace ripsnav {

using namespace agent_detail;

template <int D>
void Agent<D>::Impl::start_tree(const Message& m) {
  tail.graph = m.ids[0];
  bridge.active = m.ids[1] != 0;
  tail.best.reset();
  tail.count = 0;
  tree_start(tail.graph);
}

template <int D>
void Agent<D>::Impl::start_cap(const Message& m) {
  tail.graph = m.ids[0];
  bridge.active = m.values[1] != 0;
  tail.cap_key = LeafKey{m.ids[1], m.values[0], m.ids[2], bridge.active};
  tail.cap_count = 0;
  const Tree& t = tail.tree[tail.graph];
  const Bfs& b = bfs[tail.graph];
  if (t.active && t.leaf_known && t.children == 0 && tail_candidate() &&
      LeafKey{b.depth, hv, id, bridge.active}.before(tail.cap_key))
    tail.cap_count = 1;
  rnd.own_ready = true;
}

// Parents once depths are final: the centralized tie-break (heuristic value, id) among the
// neighbours one level up, not the first message to arrive (thesis Alg. 3's bug).
template <int D>
void Agent<D>::Impl::tree_start(int g) {
  Tree& t = tail.tree[g];
  const Bfs& b = bfs[g];
  if (b.depth == kInf) {
    rnd.own_ready = true;
    return;
  }
  t.active = true;
  const auto& gn = view.graph_nbrs[g];
  std::vector<int>& up = tail.scratch_ids;  // neighbours one level up: they wait for my PARENT
  up.clear();
  for (std::size_t k = 0; k < gn.size(); ++k) {
    const int d = b.nd[k];
    if (d == b.depth + 1) ++t.expect;
    if (b.depth >= 2 && d == b.depth - 1) {
      up.push_back(gn[k]);
      const Nbr* w = nbr(gn[k]);
      if (t.parent < 0) t.parent = w->id;
      else {
        const Nbr* p = nbr(t.parent);
        if (w->h < p->h || (w->h == p->h && w->id < p->id)) t.parent = w->id;
      }
    }
  }
  if (b.depth >= 2) {
    Message m = msg(Stage::Tail, kParent);
    m.ids[0] = t.parent;
    m.ids[1] = b.depth;
    m.ids[3] = g;
    m.ids[4] = cur.serial;
    net.broadcast_to(m, up);
  } else {
    const int slot = my_slot();
    t.path_ok = !(check.head_block >> slot & 1);
  }
  for (const auto& [from, ok] : t.early_pathok) on_pathok_from(g, from, ok);
  t.early_pathok.clear();
  // PARENT messages that arrived before this round started were counted in pending_parent_.
  for (const auto& pm : tail.pending_parent[g]) apply_parent(g, pm.first, pm.second);
  tail.pending_parent[g].clear();
  tree_progress(g);
}

template <int D>
void Agent<D>::Impl::on_parent(const Message& m) {
  if (m.ids[4] != cur.serial) return;
  const int g = m.ids[3];
  if (index_of(view.graph_nbrs[g], m.sender) < 0) return;
  if (!tail.tree[g].active) {
    tail.pending_parent[g].push_back({m.sender, m.ids[0]});
    return;
  }
  apply_parent(g, m.sender, m.ids[0]);
  tree_progress(g);
}

template <int D>
void Agent<D>::Impl::apply_parent(int g, int sender, int parent) {
  Tree& t = tail.tree[g];
  const int k = index_of(view.graph_nbrs[g], sender);
  if (bfs[g].nd[static_cast<std::size_t>(k)] != bfs[g].depth + 1) return;
  ++t.heard;
  if (parent == id) {
    ++t.children;
    t.child_ids.push_back(sender);
  }
}

template <int D>
void Agent<D>::Impl::on_pathok(const Message& m) {
  if (m.ids[4] != cur.serial) return;
  const int g = m.ids[3];
  Tree& t = tail.tree[g];
  if (!t.active) {
    t.early_pathok.push_back({m.sender, m.ids[0] != 0});
    return;
  }
  on_pathok_from(g, m.sender, m.ids[0] != 0);
  tree_progress(g);
}

template <int D>
void Agent<D>::Impl::on_pathok_from(int g, int from, bool ok) {
  Tree& t = tail.tree[g];
  if (from != t.parent || t.path_ok) return;
  const Nbr* p = nbr(t.parent);
  const double r2 = 2 * def.robot.radius;
  const bool edge = (p->flags & kPushOk) != 0 &&
                    compare_point_segment_distance<D>(cur.p, pos, p->p, r2) != Sign::Negative;
  t.path_ok = ok && edge;
}

// The path's clearance is the AND of every move's: a move from me to my parent's position
// must keep 2r from every body but mine and my parent's at their start positions (those that
// moved before me stand where the next one started) and from the frontier body.
template <int D>
void Agent<D>::Impl::tree_progress(int g) {
  Tree& t = tail.tree[g];
  if (!t.active) return;
  if (!t.leaf_known && t.heard >= t.expect) {
    t.leaf_known = true;
    std::sort(t.child_ids.begin(), t.child_ids.end());
  }
  if (t.leaf_known && t.children > 0 && t.path_ok && !t.pathok_sent) {
    t.pathok_sent = true;
    Message m = msg(Stage::Tail, kPathOk);
    m.ids[0] = *t.path_ok ? 1 : 0;
    m.ids[3] = g;
    m.ids[4] = cur.serial;
    net.broadcast_to(m, t.child_ids);
  }
  if (rnd.kind != kTreeRound || tail.graph != g || rnd.own_ready || !t.leaf_known) return;
  if (t.children == 0 && tail_candidate()) {
    if (!t.path_ok) return;  // wait for the path's clearance
    ++tail.count;
    const int slot = my_slot();
    const bool alone = bfs[g].depth == 1;
    const bool anchored = !alone || (check.viewers & ~(1 << slot)) != 0 || (check.anchors >> slot & 1);
    if (*t.path_ok && anchored) {
      const LeafKey k{bfs[g].depth, hv, id, bridge.active};
      if (!tail.best || k.before(*tail.best)) tail.best = k;
    }
  }
  rnd.own_ready = true;
  maybe_up();
}

#define RIPSNAV_AGENT_HOP_TREE(D)                                     \
  template void Agent<D>::Impl::start_tree(const Message&);           \
  template void Agent<D>::Impl::start_cap(const Message&);            \
  template void Agent<D>::Impl::tree_start(int);                      \
  template void Agent<D>::Impl::on_parent(const Message&);            \
  template void Agent<D>::Impl::apply_parent(int, int, int);          \
  template void Agent<D>::Impl::on_pathok(const Message&);            \
  template void Agent<D>::Impl::on_pathok_from(int, int, bool);       \
  template void Agent<D>::Impl::tree_progress(int);
RIPSNAV_AGENT_HOP_TREE(2)
RIPSNAV_AGENT_HOP_TREE(3)
#undef RIPSNAV_AGENT_HOP_TREE

}  // namespace ripsnav
