// The root's controller (the lowest id of the roster). It decides the step from the rounds'
// results (the UPs of its DFS children, agent_rounds.cpp): which candidates to check next (QUERY:
// a batch of the next k), which of them passed (CHECK's witness bits, taken in order), when the
// hop-depth flood has ended (WAVE), which graph's tree to search and whether a tail was found
// (TREE, CAP), and finally the tail or a fixed point (DECIDE, reported to the Actuator).
#include <algorithm>

#include "coordination/decentralized/agent_impl.hpp"
#include "geometry/assert.hpp"

namespace ripsnav {

using namespace agent_detail;

template <int D>
void Agent<D>::Impl::next_query() {
  if (ctl.ki >= (ctl.in_passage ? D + 1 : D)) {
    if (await_dfs(&Impl::next_query)) return;
    // Would-be fixed point after a pass that stopped at the cap: the planner's retry pass with
    // retry_candidates (it skips the kinds searched to their end, which find nothing again).
    if (!bridge.active && !ctl.retried && !ctl.passage && ctl.cap_hit &&
        def.planner.retry_candidates > def.planner.max_candidates) {
      ctl.retried = ctl.stats.retried = true;
      ctl.cap = def.planner.retry_candidates;
      start_kind(0);
      next_query();
      return;
    }
    ctl.in_passage = false;
    ctl.cap = def.planner.max_candidates;  // the bridge pass has the base cap
    // Would-be fixed point: the bridge pass (planner.cpp) when the motion-clear graph has
    // several components; first label them (least id), then count them (count_done). It comes
    // before the passage pass, as in the planner.
    if (!bridge.active && !ctl.passage && bridge.mlabel < 0 && def.planner.bridge_components &&
        def.planner.tail == TailRule::Deepest) {
      root_round(kLabel, {down_msg(kLabel)});
      return;
    }
    // Still a fixed point (no bridge, or it found nothing): the planner's passage pass (kind
    // index D, the larger cap). Its QUERY tells every robot that this is no bridge pass.
    if (!ctl.passage && def.planner.passage_candidates) {
      bridge.active = false;
      ctl.passage = ctl.in_passage = ctl.stats.passage = true;
      ctl.cap = std::max(def.planner.max_candidates, def.planner.retry_candidates);
      start_kind(D);
      next_query();
      return;
    }
    decide_fixed();
    return;
  }
  if (ctl.searched >= ctl.cap) {
    ctl.cap_hit = true;  // perhaps with no candidate left: the retry then finds nothing again
    next_kind();
    return;
  }
  Message m = down_msg(kQuery);
  m.ids[0] = ctl.ki;
  m.ids[1] = ctl.has_last ? 1 : 0;
  // The flooding consensus agrees on one key at a time, and a bridge CHECK reports one
  // candidate's viewer labels: batches of one.
  const bool single = def.consensus == Consensus::Flood || bridge.active;
  m.ids[2] = (single ? 1 : ctl.k) << 1;
  put_key(m, ctl.last);
  root_round(def.consensus == Consensus::Flood ? kFlood : kQuery, {m});
}

template <int D>
void Agent<D>::Impl::start_kind(int ki) {
  ctl.ki = ki;
  ctl.has_last = false;
  ctl.searched = 0;
  ctl.kind_start = ctl.examined;
  ctl.k = ki < 3 ? std::clamp(ctl.hint[ki], 1, kMaxBatch) : 1;
}

template <int D>
void Agent<D>::Impl::next_kind() {
  if (!bridge.active && ctl.ki < 3) ctl.hint[ctl.ki] = std::max(1, ctl.examined - ctl.kind_start);
  start_kind(ctl.ki + 1);
  next_query();
}

// Root: a flood from c's viewers (check.viewers, as check_passes set them) would find no capable
// robot, because an earlier flood of this step from each of them found none at a key no greater
// than c's: their motion components hold no non-cut robot with h > that key + eta. The
// centralized planner's per-component bound (Tails::may_progress) skips the same candidates.
template <int D>
bool Agent<D>::Impl::known_incapable(const Current& c) const {
  if (check.viewers == 0) return false;
  for (int v = 0; v < c.nv; ++v)
    if ((check.viewers >> v & 1) != 0 &&
        !(ctl.incapable[static_cast<std::size_t>(c.key.simplex[static_cast<std::size_t>(v)])] <= c.key.key))
      return false;
  return true;
}

// The current candidate failed (CHECK, progress or tail): the batch's next one.
template <int D>
void Agent<D>::Impl::reject_current() {
  scan_batch();
}

// Takes the batch's candidates in the total order, as the centralized planner takes its
// stream: the cap first (a candidate after max_candidates tail searches is never examined),
// then CHECK's verdict, then the tail search. A batch used up asks for the next, twice as large;
// a kind's first batch is as many as it examined when last searched (at least 1: a fence step
// whose first candidate wins costs what it did).
template <int D>
void Agent<D>::Impl::scan_batch() {
  if (await_dfs(&Impl::scan_batch)) return;
  while (ctl.next < batch.c.size()) {
    if (ctl.searched >= ctl.cap) {
      ctl.stats.cap_in_batch = true;
      ctl.cap_hit = true;
      next_kind();
      return;
    }
    const int i = static_cast<int>(ctl.next++);
    ++ctl.examined;
    // No robot of the team progresses past this node (the DFS's largest h of a non-cut robot):
    // the flood would find no capable robot. Not in the bridge pass (no progress test).
    const double key = batch.c[static_cast<std::size_t>(i)].key.key;
    if (!bridge.active && !(dfs.max_h > key + def.planner.eta)) continue;
    if (!check_passes(i)) continue;
    if (!bridge.active && ((batch.bits[static_cast<std::size_t>(i)] & kMaybeCapable) == 0 ||
                           known_incapable(batch.c[static_cast<std::size_t>(i)]))) {
      ++ctl.stats.floods_skipped;
      continue;
    }
    bfs_round(kMotion, i);
    return;
  }
  ctl.has_last = true;
  ctl.last = batch.c.back().key;
  ctl.k = std::min(2 * ctl.k, kMaxBatch);
  next_query();
}

template <int D>
void Agent<D>::Impl::round_done() {
  switch (rnd.kind) {
    case kLabel:
      root_round(kCount, {down_msg(kCount)});
      return;
    case kCount: count_done(); return;
    case kFlood: cons_done(); return;
    case kQuery: {
      if (query.list.empty()) {
        next_kind();
        return;
      }
      root_round(kCheck, list_messages(cand_stage(), kDown, kCheck, query.list));
      return;
    }
    case kCheck:
      ++ctl.stats.batches;
      ctl.stats.largest = std::max(ctl.stats.largest, static_cast<int>(batch.c.size()));
      ctl.next = 0;
      scan_batch();
      return;
    case kBfs:
    case kWave:
      add_own_wave();
      if (!flood_terminated()) {
        if (++wave.count > kMaxWaves) {  // a message lost for good (the link layer gave up)
          poison();
          return;
        }
        root_round(kWave, {down_msg(kWave)});
        return;
      }
      flood_done();
      return;
    case kTreeRound: {
      if (tail.best && tail.count > def.planner.max_leaves) {
        Message m = down_msg(kCap);
        m.ids[0] = tail.graph;
        m.ids[1] = tail.best->depth;
        m.ids[2] = tail.best->id;
        m.values[0] = tail.best->h;
        m.values[1] = bridge.active ? 1 : 0;
        root_round(kCap, {m});
        return;
      }
      tree_result(tail.best.has_value());
      return;
    }
    case kCap:
      tree_result(tail.cap_count < def.planner.max_leaves);
      return;
    case kDecide: RIPSNAV_ASSERT(false, "DECIDE has no convergecast");
  }
}

// CHECK's verdict on the batch's i-th candidate: rejected when some robot witnessed an obstacle,
// an overlap or a cut sensing edge, or no vertex sees the node; otherwise the viewers start the
// hop-depth flood (true).
template <int D>
bool Agent<D>::Impl::check_passes(int i) {
  const int bits = batch.bits[static_cast<std::size_t>(i)];
  const int vmask = (bits >> kViewerShift) & 7;
  if ((bits & (kObstacle | kOverlap | kCuts)) != 0 || vmask == 0) return false;
  check.viewers = vmask;
  check.head_block = (bits >> kHeadShift) & 7;
  check.anchors = (bits >> kAnchorShift) & 7;
  if (bridge.active) {
    // Only candidates whose viewers lie in two or more motion components, and only those
    // count against the cap (a bridge batch has one candidate: its labels).
    if (!viewers_span_components()) return false;
    ++ctl.searched;
  }
  return true;
}

// One flood gave both graphs' depths (push-clear edges are motion-clear).
template <int D>
void Agent<D>::Impl::flood_done() {
  if (bridge.active) {  // motion-clear trees only, no progress test
    ctl.graphs_left = {kMotion};
    tree_round(kMotion);
    return;
  }
  if (!wave.capable) {  // no tail can progress in the viewers' motion components
    for (int v = 0; v < cur.nv; ++v)
      if ((check.viewers >> v & 1) != 0) {
        double& k = ctl.incapable[static_cast<std::size_t>(cur.key.simplex[static_cast<std::size_t>(v)])];
        k = std::min(k, cur.key.key);
      }
    ctl.notice = true;  // told with the next QUERY, BFS or LABEL: the robots it reached
    ctl.notice_key = cur.key.key;
    reject_current();
    return;
  }
  ++ctl.searched;
  if (ctl.push_edges == ctl.motion_edges) ctl.graphs_left = {kMotion};
  else ctl.graphs_left = {kPush, kMotion};
  tree_round(ctl.graphs_left.front());
}

template <int D>
void Agent<D>::Impl::bfs_round(int g, int idx) {
  Message m = down_msg(kBfs);
  m.ids[0] = g;
  m.ids[1] = check.viewers;
  m.ids[2] = check.head_block | (check.anchors << 4) | (idx << 8);
  root_round(kBfs, {m});
}

template <int D>
void Agent<D>::Impl::tree_round(int g) {
  Message m = down_msg(kTreeRound);
  m.ids[0] = g;
  m.ids[1] = bridge.active ? 1 : 0;
  root_round(kTreeRound, {m});
}

template <int D>
void Agent<D>::Impl::tree_result(bool found) {
  const int g = tail.graph;
  if (found) {
    decide_tail(tail.best->id, g);
    return;
  }
  ctl.graphs_left.erase(ctl.graphs_left.begin());
  if (!ctl.graphs_left.empty()) {
    tree_round(ctl.graphs_left.front());
    return;
  }
  reject_current();
}

template <int D>
void Agent<D>::Impl::decide_tail(int tail_id, int g) {
  std::vector<int> vs;
  for (int s = 0; s < cur.nv; ++s)
    if (check.viewers >> s & 1) vs.push_back(cur.key.simplex[static_cast<std::size_t>(s)]);
  if (!bridge.active && ctl.ki < 3) ctl.hint[ctl.ki] = std::max(1, ctl.examined - ctl.kind_start);
  ctl.stats.winner_index = cur.serial % kSerialStride - 1;
  ctl.stats.winner_batch_size = static_cast<int>(batch.c.size());
  act.decided(epoch, tail_id, cur.key, cur.p, vs, ctl.examined, bridge.active);
  Message m = down_msg(kDecide);
  m.ids[0] = 1;
  m.ids[1] = tail_id;
  m.ids[2] = g;
  root_round(kDecide, {m});
}

template <int D>
void Agent<D>::Impl::decide_fixed() {
  act.decided(epoch, -1, CandidateKey{}, Vec<D>::Zero(), {}, ctl.examined, false);
  Message m = down_msg(kDecide);
  m.ids[0] = 0;
  root_round(kDecide, {m});
}

#define RIPSNAV_AGENT_CONTROLLER(D)                      \
  template void Agent<D>::Impl::next_query();            \
  template void Agent<D>::Impl::next_kind();             \
  template void Agent<D>::Impl::start_kind(int);         \
  template void Agent<D>::Impl::reject_current();        \
  template bool Agent<D>::Impl::known_incapable(const Current&) const; \
  template void Agent<D>::Impl::scan_batch();            \
  template bool Agent<D>::Impl::check_passes(int);       \
  template void Agent<D>::Impl::round_done();            \
  template void Agent<D>::Impl::flood_done();            \
  template void Agent<D>::Impl::bfs_round(int, int);     \
  template void Agent<D>::Impl::tree_round(int);         \
  template void Agent<D>::Impl::tree_result(bool);       \
  template void Agent<D>::Impl::decide_tail(int, int);   \
  template void Agent<D>::Impl::decide_fixed();
RIPSNAV_AGENT_CONTROLLER(2)
RIPSNAV_AGENT_CONTROLLER(3)
#undef RIPSNAV_AGENT_CONTROLLER

}  // namespace ripsnav
