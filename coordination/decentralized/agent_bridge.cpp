// The bridge pass (planner.cpp's bridge_components): at a would-be fixed point whose motion-clear
// graph has several components, every kind is searched again for candidates whose viewers lie
// in two or more components. The robot decides its component label (the least id in it) by a
// flood of DEPTH messages (graph = labels) over its motion-clear edges, with Dijkstra-Scholten
// termination (DSACK); the COUNT round tells the root how many components there are, and CHECK
// carries the viewers' labels up to it.
#include "coordination/decentralized/agent_impl.hpp"

namespace ripsnav {

using namespace agent_detail;

// Every robot starts the label flood as its own root with its id.
// (A neighbour's flood may have engaged us already: then our start is part of its computation.)
template <int D>
void Agent<D>::Impl::label_start() {
  Bfs& b = bfs[kLabels];
  const bool was_idle = b.ds_parent == -2;
  if (id < b.depth) {
    b.depth = id;
    bfs_changed(kLabels);
  }
  if (was_idle) b.ds_parent = -1;
  else b.root_done = true;
  bfs_try_finish(kLabels);
  if (b.root_done) rnd.own_ready = true;
}

// A neighbour's label (on_depth checked the round and the edge): labels travel unchanged, the
// least id wins.
template <int D>
void Agent<D>::Impl::on_label(const Message& m) {
  Bfs& b = bfs[kLabels];
  bool improved = false;
  if (m.ids[0] < b.depth) {
    b.depth = m.ids[0];
    improved = true;
  }
  const bool idle = b.ds_parent == -2;
  if (improved) bfs_changed(kLabels);
  if (idle) {
    b.ds_parent = m.sender;
  } else {
    Message a = msg(Stage::Tail, kDsAck);
    a.ids[3] = kLabels;
    a.ids[4] = cur.serial;
    net.send(m.sender, a);
  }
  bfs_try_finish(kLabels);
}

// Dijkstra-Scholten termination of the label flood (g = kLabels).
template <int D>
void Agent<D>::Impl::bfs_try_finish(int g) {
  Bfs& b = bfs[g];
  if (g != kLabels) return;
  if (b.ds_parent == -2 || b.deficit > 0 || b.send_pending) return;
  b.capable = b.capable || capable_here(g);
  const int parent = b.ds_parent;
  b.ds_parent = -2;
  if (parent == -1) {
    b.root_done = true;
    if (rnd.kind == kLabel && !rnd.own_ready) {
      rnd.own_ready = true;
      maybe_up();
    }
    return;
  }
  Message a = msg(Stage::Tail, kDsAck);
  a.ids[0] = b.capable ? 1 : 0;
  a.ids[3] = g;
  a.ids[4] = cur.serial;
  net.send(parent, a);
}

template <int D>
void Agent<D>::Impl::on_dsack(const Message& m) {
  if (m.ids[4] != cur.serial) return;
  const int g = m.ids[3];
  Bfs& b = bfs[g];
  --b.deficit;
  b.capable = b.capable || m.ids[0] != 0;
  bfs_try_finish(g);
}

// Root: the viewers of the checked candidate lie in two or more motion components.
template <int D>
bool Agent<D>::Impl::viewers_span_components() const {
  int first = -1;
  bool spans = false;
  for (int q = 0; q < 3; ++q) {
    if (!(check.viewers >> q & 1)) continue;
    if (first < 0) first = check.slot_labels[q];
    else spans = spans || check.slot_labels[q] != first;
  }
  return spans;
}

// Root: several components start the bridge pass; one goes on to the passage pass (or a fixed
// point) in next_query.
template <int D>
void Agent<D>::Impl::count_done() {
  if (bridge.count <= 1) {
    bridge.active = false;
    next_query();
    return;
  }
  start_kind(0);  // the bridge pass: every kind again, its own candidate cap (batches of one)
  next_query();
}

#define RIPSNAV_AGENT_BRIDGE(D)                                    \
  template void Agent<D>::Impl::label_start();                     \
  template void Agent<D>::Impl::on_label(const Message&);          \
  template void Agent<D>::Impl::bfs_try_finish(int);               \
  template void Agent<D>::Impl::on_dsack(const Message&);          \
  template bool Agent<D>::Impl::viewers_span_components() const;   \
  template void Agent<D>::Impl::count_done();
RIPSNAV_AGENT_BRIDGE(2)
RIPSNAV_AGENT_BRIDGE(3)
#undef RIPSNAV_AGENT_BRIDGE

}  // namespace ripsnav
