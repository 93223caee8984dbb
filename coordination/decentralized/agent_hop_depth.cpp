// Stage 4, hop depths. The robot decides its BFS hop depth from the candidate's viewers in the
// motion-clear graph and in the push-clear graph (1 at a viewer, else one more than the least
// depth a neighbour sent), from the DEPTH messages of its motion-clear neighbours (push depths
// travel only along its push-clear edges). The flood's end is found by counting waves on the
// aggregation tree (BFS, WAVE rounds: DEPTH sent and received, sends pending), not by
// acknowledgments; a robot also reports whether a tail could progress in its subtree.
#include <algorithm>

#include "coordination/decentralized/agent_impl.hpp"

namespace ripsnav {

using namespace agent_detail;

template <int D>
void Agent<D>::Impl::start_bfs(const Message& m) {
  const int g = m.ids[0];
  select((m.ids[2] >> 8) & 63);
  tail.graph = g;
  check.viewers = m.ids[1];
  check.head_block = m.ids[2] & 7;
  check.anchors = (m.ids[2] >> 4) & 7;
  const int slot = my_slot();
  if (slot >= 0 && (check.viewers >> slot & 1)) bfs_start_root(g);
  start_wave();
}

// The hop-tree flood is one diffusing computation for both graphs (g = kMotion): a DEPTH
// message carries the sender's motion depth (ids[0]) and push depth (ids[1]); push depths only
// travel along push-clear edges, which are all motion-clear. The label flood is g = kLabels.
template <int D>
void Agent<D>::Impl::bfs_send(int g) {
  Bfs& b = bfs[g];
  Message m = msg(Stage::Tail, kDepth);
  m.ids[0] = b.depth;
  m.ids[1] = g == kMotion ? bfs[kPush].depth : kInf;
  m.ids[3] = g;
  m.ids[4] = cur.serial;
  const auto& gn = flood_nbrs(g);
  if (g == kLabels) b.deficit += static_cast<int>(gn.size());
  else wave.flood_sent += static_cast<double>(gn.size());
  if (!gn.empty()) net.broadcast_to(m, gn);
}

// An improvement is sent after flood_hold_ms, with whatever improved meanwhile: with random
// latencies a robot's depth often improves several times within one latency, and every
// DEPTH costs a message per neighbour plus their acknowledgments. The values and the
// termination do not depend on the hold (a robot with a send pending stays engaged).
template <int D>
void Agent<D>::Impl::bfs_changed(int g) {
  Bfs& b = bfs[g];
  if (def.flood_hold_ms <= 0) {
    bfs_send(g);
    return;
  }
  if (b.send_pending) return;
  b.send_pending = true;
  const int gen = ++b.send_gen;
  const std::uint64_t e = epoch;
  const int serial = cur.serial;
  net.call_at(net.now() + def.flood_hold_ms, [this, e, serial, g, gen] {
    Bfs& c = bfs[g];
    if (epoch != e || cur.serial != serial || !c.send_pending || c.send_gen != gen || poisoned) return;
    c.send_pending = false;
    bfs_send(g);
    bfs_try_finish(g);
  });
}

template <int D>
bool Agent<D>::Impl::capable_here(int g) const {
  return g == kMotion && bfs[g].depth != kInf && progress_noncut();
}

// A viewer: depth 1 in both graphs (final at once, so sent without a hold).
template <int D>
void Agent<D>::Impl::bfs_start_root(int g) {
  Bfs& b = bfs[g];
  if (1 < b.depth || 1 < bfs[kPush].depth) {
    b.depth = 1;
    bfs[kPush].depth = 1;
    b.send_pending = false;
    bfs_send(g);
  }
}

// Lowers depth to offer + 1 (hop depths) and nd to offer; true if depth improved.
template <int D>
bool Agent<D>::Impl::offer_depth(Bfs& b, std::size_t k, int offer) {
  if (offer == kInf) return false;
  b.nd[k] = std::min(b.nd[k], offer);
  if (offer + 1 >= b.depth) return false;
  b.depth = offer + 1;
  return true;
}

template <int D>
void Agent<D>::Impl::on_depth(const Message& m) {
  const int g = m.ids[3];
  const int s = m.ids[4];
  if (s != cur.serial) {
    // A neighbour started this batch's next tail search before my BFS round did: select it
    // now. Anything else is an earlier candidate's.
    if (g == kLabels || s < cur.serial || s / kSerialStride != batch.round || s % kSerialStride == 0) return;
    select(s % kSerialStride - 1);
  }
  const int k = index_of(flood_nbrs(g), m.sender);
  if (k < 0) return;  // not an edge of this graph
  if (g == kLabels) {
    on_label(m);
    return;
  }
  bool improved = offer_depth(bfs[g], static_cast<std::size_t>(k), m.ids[0]);
  const int kp = index_of(view.graph_nbrs[kPush], m.sender);
  if (kp >= 0) improved = offer_depth(bfs[kPush], static_cast<std::size_t>(kp), m.ids[1]) || improved;
  wave.flood_recv += 1;
  if (improved) bfs_changed(g);
}

// Mattern's counting waves on the aggregation tree: the flood has ended when two consecutive
// waves see no pending send and the same totals, sent = received. (A robot sends only at the
// start or after receiving, so no message can hide between two such waves.) This costs two
// messages per robot per wave instead of an acknowledgment per DEPTH link.
template <int D>
bool Agent<D>::Impl::flood_terminated() {
  const bool done = rnd.kind == kWave && wave.acc_pending == 0 && wave.prev_pending == 0 &&
                    wave.acc_sent == wave.acc_recv && wave.acc_sent == wave.prev_sent &&
                    wave.acc_recv == wave.prev_recv;
  if (rnd.kind == kBfs) wave.count = 0;
  wave.prev_sent = wave.acc_sent;
  wave.prev_recv = wave.acc_recv;
  wave.prev_pending = wave.acc_pending;
  return done;
}

// The robot's own counters join its subtree's sums once, as its wave reply leaves.
template <int D>
void Agent<D>::Impl::add_own_wave() {
  wave.acc_sent += wave.flood_sent;
  wave.acc_recv += wave.flood_recv;
  wave.acc_pending += bfs[kMotion].send_pending ? 1 : 0;
  wave.capable = wave.capable || capable_here(kMotion);
}

template <int D>
void Agent<D>::Impl::start_wave() {
  wave.capable = false;
  wave.acc_sent = wave.acc_recv = 0;
  wave.acc_pending = 0;
  rnd.own_ready = true;
}

#define RIPSNAV_AGENT_HOP_DEPTH(D)                                      \
  template void Agent<D>::Impl::start_bfs(const Message&);              \
  template void Agent<D>::Impl::bfs_send(int);                          \
  template void Agent<D>::Impl::bfs_changed(int);                       \
  template bool Agent<D>::Impl::capable_here(int) const;                \
  template void Agent<D>::Impl::bfs_start_root(int);                    \
  template bool Agent<D>::Impl::offer_depth(Bfs&, std::size_t, int);    \
  template void Agent<D>::Impl::on_depth(const Message&);               \
  template bool Agent<D>::Impl::flood_terminated();                     \
  template void Agent<D>::Impl::add_own_wave();                         \
  template void Agent<D>::Impl::start_wave();
RIPSNAV_AGENT_HOP_DEPTH(2)
RIPSNAV_AGENT_HOP_DEPTH(3)
#undef RIPSNAV_AGENT_HOP_DEPTH

}  // namespace ripsnav
