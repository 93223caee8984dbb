// Stage 3, rounds on the aggregation tree (the DFS tree of stage 2). A round's DOWN travels from
// the root to the leaves and its UP (the subtree's result) back. The robot decides its own part
// of each round from the DOWN and its own state, and combines its children's UPs: QUERY, its
// k least untried owned candidates of the current kind (above the last key the root sent);
// CHECK, its witness bits for each candidate of the batch the DOWN carries (the next k in the
// total order; the root then takes them in order). The other kinds' own parts live with their
// stages (hop depths, hop trees, bridge, path); the root decides from the results
// (agent_controller.cpp).
#include <algorithm>
#include <cmath>
#include <iterator>

#include "coordination/decentralized/agent_impl.hpp"
#include "geometry/assert.hpp"
#include "geometry/virtual_node.hpp"

namespace ripsnav {

using namespace agent_detail;

// One candidate into the list's stream of doubles (every integer exact below 2^53): the key's
// integers and the simplex's first id in one double, the other ids two per double, the key, the
// node (not for a fence: every robot gets it from the vertices, as its owner did) and the
// vertices. A 2D fence or degenerate candidate fits one message.
template <int D>
void Agent<D>::Impl::put_cand(const Current& c, std::vector<double>& out) {
  const CandidateKey& k = c.key;
  RIPSNAV_ASSERT(k.sample >= 0 && k.sample < (1 << 16) && k.kind >= 0 && k.kind < 4 && c.nv >= 1,
                 "candidate key fits the list");
  const auto id_at = [&k](int s) {
    const int v = k.simplex[static_cast<std::size_t>(s)];
    RIPSNAV_ASSERT(v >= 0 && v < kIdShift, "robot ids below 2^26");
    return static_cast<double>(v);
  };
  out.push_back(k.kind + 4.0 * (k.side + 1) + 16.0 * c.nv + 64.0 * k.sample + kMetaShift * id_at(0));
  for (int s = 1; s < c.nv; s += 2) out.push_back(id_at(s) * kIdShift + (s + 1 < c.nv ? id_at(s + 1) : 0.0));
  out.push_back(k.key);
  if (k.kind != 0)
    for (int d = 0; d < D; ++d) out.push_back(c.p[d]);
  for (int q = 0; q < c.nv; ++q)
    for (int d = 0; d < D; ++d) out.push_back(c.verts[static_cast<std::size_t>(q)][d]);
}

// The candidate at in[at]; returns the index past it.
template <int D>
std::size_t Agent<D>::Impl::get_cand(std::span<const double> in, std::size_t at, Current& c) const {
  c = Current{};
  const double d0 = in[at++];
  const double id0 = std::floor(d0 * (1.0 / kMetaShift));
  const auto meta = static_cast<std::int64_t>(d0 - id0 * kMetaShift);
  c.key.kind = static_cast<std::int8_t>(meta & 3);
  c.key.side = static_cast<std::int8_t>(((meta >> 2) & 3) - 1);
  c.nv = static_cast<int>((meta >> 4) & 3);
  c.key.sample = static_cast<int>(meta >> 6);
  c.key.simplex[0] = static_cast<int>(id0);
  for (int s = 1; s < c.nv; s += 2) {
    const double v = in[at++];
    const double hi = std::floor(v * (1.0 / kIdShift));
    c.key.simplex[static_cast<std::size_t>(s)] = static_cast<int>(hi);
    if (s + 1 < c.nv) c.key.simplex[static_cast<std::size_t>(s + 1)] = static_cast<int>(v - hi * kIdShift);
  }
  c.key.key = in[at++];
  if (c.key.kind != 0)
    for (int d = 0; d < D; ++d) c.p[d] = in[at++];
  for (int q = 0; q < c.nv; ++q)
    for (int d = 0; d < D; ++d) c.verts[static_cast<std::size_t>(q)][d] = in[at++];
  if (c.key.kind == 0) {  // the fence's virtual node, as build_fences computed it
    std::array<Vec<D>, D> fence;
    for (int q = 0; q < D; ++q) fence[static_cast<std::size_t>(q)] = c.verts[static_cast<std::size_t>(q)];
    const VirtualNode<D> vn = virtual_node<D>(std::span<const Vec<D>>(fence), static_cast<Side>(c.key.side),
                                              def.planner.R, def.planner.delta);
    RIPSNAV_ASSERT(vn.ok(), "a fence candidate's node exists");
    c.p = vn.p;
  }
  return at;
}

// A candidate list in ceil(len / 8) parts (one part when empty).
template <int D>
std::vector<Message> Agent<D>::Impl::list_messages(Stage st, Mt t, int rk, std::span<const Current> list) const {
  std::vector<double> v;
  for (const Current& c : list) put_cand(c, v);
  const int parts = std::max<int>(1, static_cast<int>((v.size() + 7) / 8));
  std::vector<Message> out;
  for (int q = 0; q < parts; ++q) {
    Message m = msg(st, t);
    m.ids[4] = rnd.round;
    m.ids[3] = rk | (q << 4);
    m.ids[0] = parts;
    m.ids[1] = static_cast<int>(list.size());
    for (std::size_t i = 0; i < 8 && q * 8 + i < v.size(); ++i) m.values[i] = v[q * 8 + i];
    out.push_back(m);
  }
  return out;
}

// The list of parts sorted by part.
template <int D>
void Agent<D>::Impl::parse_list(std::span<const Message> parts, std::vector<Current>& out) const {
  out.clear();
  std::vector<double> v;
  v.reserve(parts.size() * 8);
  for (const Message& m : parts) v.insert(v.end(), m.values.begin(), m.values.end());
  std::size_t at = 0;
  out.resize(static_cast<std::size_t>(parts[0].ids[1]));
  for (Current& c : out) at = get_cand(v, at, c);
}

template <int D>
auto Agent<D>::Impl::owned_current(const Cand& c) const -> Current {
  Current x;
  x.key = c.key;
  x.p = c.p;
  x.nv = simplex_size(c.key);
  for (int v = 0; v < x.nv; ++v)
    x.verts[static_cast<std::size_t>(v)] = vertex_pos(c.key.simplex[static_cast<std::size_t>(v)]);
  return x;
}

template <int D>
int Agent<D>::Impl::simplex_size(const CandidateKey& k) {
  int c = 0;
  for (const int s : k.simplex) c += s >= 0;
  return c;
}

template <int D>
Stage Agent<D>::Impl::round_stage(int rk) const {
  if (rk == kQuery || rk == kCheck || rk == kFlood) return cand_stage();
  if (rk == kDecide) return Stage::Path;
  return Stage::Tail;
}

// Root: start a round by "receiving" its own DOWN.
template <int D>
void Agent<D>::Impl::root_round(int rk, std::vector<Message> parts) {
  const int next = rnd.round + 1;
  if (ctl.notice && carries_notice(rk)) {
    parts[0].ids[2] |= kNoticeBit;
    parts[0].values[notice_slot(rk)] = ctl.notice_key;
    ctl.notice = false;
  }
  for (Message& m : parts) {
    m.ids[4] = next;
    m.ids[3] = (m.ids[3] & ~15) | rk;
    m.stage = static_cast<std::uint8_t>(round_stage(rk));
    m.sender = id;
    on_down(m);
  }
}

template <int D>
Message Agent<D>::Impl::down_msg(int rk) const {
  Message m = msg(round_stage(rk), kDown);
  m.ids[3] = rk;
  return m;
}

template <int D>
void Agent<D>::Impl::on_down(const Message& m) {
  const int r = m.ids[4];
  if (r < rnd.round) return;  // an old round
  if (r > rnd.round) {
    rnd.round = r;
    rnd.kind = rk_of(m.ids[3]);
    rnd.down_parts.clear();
    rnd.down_expected = rnd.kind == kCheck ? m.ids[0] : 1;
    rnd.started = false;
  }
  if (rnd.started) return;
  for (const Message& q : rnd.down_parts)
    if (part_of(q.ids[3]) == part_of(m.ids[3])) return;
  rnd.down_parts.push_back(m);
  // One multicast to the children (robots in range that are not children ignore it).
  if (!atree.children.empty()) net.broadcast_to(m, atree.children);
  if (static_cast<int>(rnd.down_parts.size()) < rnd.down_expected) return;
  std::sort(rnd.down_parts.begin(), rnd.down_parts.end(),
            [](const Message& a, const Message& b) { return part_of(a.ids[3]) < part_of(b.ids[3]); });
  rnd.started = true;
  start_round();
}

template <int D>
void Agent<D>::Impl::start_round() {
  rnd.ups_pending = static_cast<int>(atree.children.size());
  for (auto& p : rnd.up_parts) p.clear();
  rnd.own_ready = false;
  rnd.up_sent = false;
  const Message& m = rnd.down_parts[0];
  // The last hop-depth flood found no capable robot: if it reached me, neither does any flood at
  // a key at least as large (the motion components it covered hold none). Read before the next
  // flood resets the depths.
  if (carries_notice(rnd.kind) && (m.ids[2] & kNoticeBit) != 0 && bfs[kMotion].depth != kInf)
    my_incapable = std::min(my_incapable, m.values[notice_slot(rnd.kind)]);
  switch (rnd.kind) {
    case kFlood:
    case kQuery: start_query(m); break;
    case kCheck: start_check(); break;
    case kBfs: start_bfs(m); break;  // starts the hop-tree flood at the viewers; also its first wave
    case kWave: start_wave(); break;
    case kTreeRound: start_tree(m); break;
    case kCap: start_cap(m); break;
    case kDecide:
      // Nobody waits for an answer, so no convergecast: DECIDE only goes down (forwarded above).
      if (m.ids[0] == 1 && m.ids[1] == id) start_path(m.ids[2]);
      sent_decide();
      return;
    case kLabel:
      bridge.active = true;
      label_start();
      break;
    case kCount:
      bridge.mlabel = bfs[kLabels].depth;  // the flood has ended: final
      bridge.count = bridge.mlabel == id ? 1 : 0;
      rnd.own_ready = true;
      break;
  }
  maybe_up();
}

// An owned candidate whose possible viewers (its vertices) all lie in my motion component (me,
// or my motion neighbours) and that cannot win: in the bridge pass (it wants viewers in two
// components), or because its tail search cannot succeed: a flood of this step reached me and
// found no capable robot at a key no greater, or I am its only vertex and alone in my motion
// component (a flood from me reaches only me) and no tail myself (a cut vertex, known once my
// token work is over, or h <= key + eta). Its owner leaves it out of QUERY: at the root it
// would be rejected without a tree search either way, and the cap counts only those.
template <int D>
bool Agent<D>::Impl::owner_drops(const CandidateKey& k) const {
  bool alone = true;  // every vertex is me; else each other one is a motion neighbour (my component)
  for (const int v : k.simplex) {
    if (v < 0 || v == id) continue;
    alone = false;
    if (index_of(view.graph_nbrs[kMotion], v) < 0) return false;
  }
  // The bridge pass wants viewers in two motion components or more: these lie in one.
  if (bridge.active) return true;
  if (my_incapable <= k.key) return true;
  return alone && view.graph_nbrs[kMotion].empty() && sent.dfs && (dfs.is_cut || !(hv > k.key + def.planner.eta));
}

// On the echo tree the first QUERY (the fences, k = 1) needs no DOWN: every robot starts it as
// round 0 once its echo is over (its children known), the root once the echo is back, and the
// UPs climb the tree while the echo finishes. A child's UP that came before its ECHO waited.
template <int D>
void Agent<D>::Impl::start_first_query() {
  Message m = down_msg(kQuery);
  m.ids[0] = 0;  // the fences, no last key
  m.ids[2] = 1 << 1;
  m.ids[4] = 0;
  m.sender = atree.parent;
  rnd.round = 0;
  rnd.kind = kQuery;
  rnd.down_parts.assign(1, m);
  rnd.down_expected = 1;
  rnd.started = true;
  start_round();
  std::vector<Message> early;
  early.swap(early_ups);
  for (const Message& u : early) on_up(u);
}

// My k least untried owned candidates of the kind (above the last key), or the flood's winner.
template <int D>
void Agent<D>::Impl::start_query(const Message& m) {
  query.list.clear();
  const int k = m.ids[0];
  ctl.ki = k;
  if (k == D) bridge.active = false;  // the passage pass (after a bridge pass that found nothing)
  build_owned(k);
  const bool hl = m.ids[1] != 0;
  const CandidateKey lk = get_key(m);
  const bool exact = (m.ids[2] & 1) != 0;  // fetch the flood's winner from its owner
  query.k = std::clamp((m.ids[2] >> 1) & 63, 1, kMaxBatch);
  for (const Cand& c : cands.owned[k]) {
    if (static_cast<int>(query.list.size()) >= query.k) break;
    if (!exact && owner_drops(c.key)) {
      ++cands.dropped;
      continue;
    }
    if (exact ? c.key == lk : (!hl || lk < c.key)) query.list.push_back(owned_current(c));
    if (exact && !query.list.empty()) break;
  }
  if (rk_of(m.ids[3]) == kFlood) {
    cons_start();
    return;
  }
  rnd.own_ready = true;
}

// The batch: every robot witnesses for each candidate. The tail stage's state is reset here and
// again when the root selects a candidate of the batch for the tail search (select).
template <int D>
void Agent<D>::Impl::start_check() {
  parse_list(rnd.down_parts, batch.c);
  batch.round = rnd.round;
  reset_tail_state();
  cur = Current{};
  cur.serial = serial_of(rnd.round, -1);
  for (int& l : check.slot_labels) l = -1;
  batch.bits.assign(batch.c.size(), 0);
  // One sensing batch for the whole CHECK: the queries of every candidate, then the bits.
  std::size_t at = 0;
  sense_q.clear();
  for (const Current& c : batch.c) witness(c, true, at);
  sense_batch();
  for (std::size_t i = 0; i < batch.c.size(); ++i) batch.bits[i] = witness(batch.c[i], false, at);
  if (bridge.active && batch.c.size() == 1 && slot_in(batch.c[0]) >= 0)
    check.slot_labels[slot_in(batch.c[0])] = bridge.mlabel;
  rnd.own_ready = true;
}

template <int D>
void Agent<D>::Impl::reset_tail_state() {
  for (Bfs& b : bfs) b = Bfs{};
  for (Tree& t : tail.tree) t = Tree{};
  for (auto& pp : tail.pending_parent) pp.clear();
  for (int g = 0; g < 2; ++g) bfs[g].nd.assign(view.graph_nbrs[g].size(), kInf);
  wave.flood_sent = wave.flood_recv = 0;
}

// The tail search's candidate: the batch's idx-th (from the BFS round, or from a neighbour's
// DEPTH that arrived first). Idempotent.
template <int D>
void Agent<D>::Impl::select(int idx) {
  const int serial = serial_of(batch.round, idx);
  if (cur.serial == serial) return;
  RIPSNAV_ASSERT(idx >= 0 && idx < static_cast<int>(batch.c.size()) && serial > cur.serial,
                 "the tail search's candidate is a later one of the batch");
  reset_tail_state();
  cur = batch.c[static_cast<std::size_t>(idx)];
  cur.serial = serial;
}

template <int D>
int Agent<D>::Impl::slot_in(const Current& c) const {
  for (int s = 0; s < c.nv; ++s)
    if (c.key.simplex[static_cast<std::size_t>(s)] == id) return s;
  return -1;
}

template <int D>
bool Agent<D>::Impl::progress_noncut() const {
  return !dfs.is_cut && hv > cur.key.key + def.planner.eta;
}

// A leaf the tail search examines: progressing and not a cut vertex; in the bridge pass any
// leaf that is not a cut vertex.
template <int D>
bool Agent<D>::Impl::tail_candidate() const {
  return bridge.active ? !dfs.is_cut : progress_noncut();
}

template <int D>
void Agent<D>::Impl::on_up(const Message& m) {
  if (m.ids[4] == 0 && rnd.round < 0) {  // the first QUERY's, before my echo is over
    early_ups.push_back(m);
    return;
  }
  if (m.ids[4] != rnd.round || rnd.up_sent) return;
  auto it = std::find(atree.children.begin(), atree.children.end(), m.sender);
  if (it == atree.children.end()) return;
  auto& parts = rnd.up_parts[static_cast<std::size_t>(it - atree.children.begin())];
  for (const Message& q : parts)
    if (part_of(q.ids[3]) == part_of(m.ids[3])) return;
  parts.push_back(m);
  const int need = rnd.kind == kQuery ? m.ids[0] : 1;
  if (static_cast<int>(parts.size()) < need) return;
  std::sort(parts.begin(), parts.end(), [](const Message& a, const Message& b) { return part_of(a.ids[3]) < part_of(b.ids[3]); });
  combine(parts);
  --rnd.ups_pending;
  maybe_up();
}

template <int D>
void Agent<D>::Impl::combine(std::span<const Message> parts) {
  const Message& m = parts[0];
  switch (rnd.kind) {
    case kQuery: {
      // Merge the child's k least into mine (both ascending), keep the k least.
      std::vector<Current> theirs, merged;
      parse_list(parts, theirs);
      std::merge(query.list.begin(), query.list.end(), theirs.begin(), theirs.end(), std::back_inserter(merged),
                 [](const Current& a, const Current& b) { return a.key < b.key; });
      if (static_cast<int>(merged.size()) > query.k) merged.resize(static_cast<std::size_t>(query.k));
      query.list.swap(merged);
      break;
    }
    case kCheck:
      for (std::size_t i = 0; i < batch.bits.size(); ++i)
        batch.bits[i] |= static_cast<int>(static_cast<std::int64_t>(m.values[i / 4]) >> (kWitnessBits * (i % 4)) &
                                          ((1 << kWitnessBits) - 1));
      for (int q = 0; q < 3; ++q) check.slot_labels[q] = std::max(check.slot_labels[q], m.ids[static_cast<std::size_t>(q)]);
      break;
    case kCount: bridge.count += m.ids[0]; break;
    case kBfs:
    case kWave:
      wave.capable = wave.capable || m.ids[0] != 0;
      wave.acc_pending += m.ids[1];
      wave.acc_sent += m.values[1];
      wave.acc_recv += m.values[2];
      break;
    case kTreeRound:
      tail.count += m.ids[2];
      if (m.ids[0] > 0) {
        const LeafKey k{m.ids[0], m.values[0], m.ids[1], bridge.active};
        if (!tail.best || k.before(*tail.best)) tail.best = k;
      }
      break;
    case kCap: tail.cap_count += m.ids[0]; break;
    default: break;
  }
}

template <int D>
void Agent<D>::Impl::maybe_up() {
  if (rnd.up_sent || poisoned || !rnd.own_ready || rnd.ups_pending > 0) return;
  rnd.up_sent = true;
  if (id == root) {
    round_done();
    return;
  }
  std::vector<Message> out;
  if (rnd.kind == kQuery) {
    out = list_messages(round_stage(kQuery), kUp, kQuery, query.list);
  } else {
    Message m = msg(round_stage(rnd.kind), kUp);
    m.ids[4] = rnd.round;
    m.ids[3] = rnd.kind;
    switch (rnd.kind) {
      case kCheck: {
        std::int64_t w[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        for (std::size_t i = 0; i < batch.bits.size(); ++i)
          w[i / 4] |= static_cast<std::int64_t>(batch.bits[i]) << (kWitnessBits * (i % 4));
        for (std::size_t j = 0; j < 8; ++j) m.values[j] = static_cast<double>(w[j]);  // below 2^52: exact
        for (int q = 0; q < 3; ++q) m.ids[static_cast<std::size_t>(q)] = check.slot_labels[q];
        break;
      }
      case kCount: m.ids[0] = bridge.count; break;
      case kBfs:
      case kWave:
        add_own_wave();
        m.ids[0] = wave.capable ? 1 : 0;
        m.ids[1] = wave.acc_pending;
        m.values[1] = wave.acc_sent;
        m.values[2] = wave.acc_recv;
        break;
      case kTreeRound:
        m.ids[2] = tail.count;
        if (tail.best) {
          m.ids[0] = tail.best->depth;
          m.ids[1] = tail.best->id;
          m.values[0] = tail.best->h;
        }
        break;
      case kCap: m.ids[0] = tail.cap_count; break;
      default: break;
    }
    out.push_back(m);
  }
  for (const Message& m : out) net.send(atree.parent, m);
}

#define RIPSNAV_AGENT_ROUNDS(D)                                                                     \
  template int Agent<D>::Impl::simplex_size(const CandidateKey&);                                   \
  template void Agent<D>::Impl::put_cand(const Current&, std::vector<double>&);                     \
  template std::size_t Agent<D>::Impl::get_cand(std::span<const double>, std::size_t, Current&) const; \
  template std::vector<Message> Agent<D>::Impl::list_messages(Stage, Mt, int, std::span<const Current>) \
      const;                                                                                        \
  template void Agent<D>::Impl::parse_list(std::span<const Message>, std::vector<Current>&) const;  \
  template auto Agent<D>::Impl::owned_current(const Cand&) const -> Current;                        \
  template Stage Agent<D>::Impl::round_stage(int) const;                                            \
  template void Agent<D>::Impl::root_round(int, std::vector<Message>);                              \
  template Message Agent<D>::Impl::down_msg(int) const;                                             \
  template void Agent<D>::Impl::on_down(const Message&);                                            \
  template void Agent<D>::Impl::start_round();                                                      \
  template void Agent<D>::Impl::start_query(const Message&);                                        \
  template void Agent<D>::Impl::start_first_query();                                                \
  template bool Agent<D>::Impl::owner_drops(const CandidateKey&) const;                    \
  template void Agent<D>::Impl::start_check();                                                      \
  template void Agent<D>::Impl::reset_tail_state();                                                 \
  template void Agent<D>::Impl::select(int);                                                        \
  template int Agent<D>::Impl::slot_in(const Current&) const;                                       \
  template bool Agent<D>::Impl::progress_noncut() const;                                            \
  template bool Agent<D>::Impl::tail_candidate() const;                                             \
  template void Agent<D>::Impl::on_up(const Message&);                                              \
  template void Agent<D>::Impl::combine(std::span<const Message>);                                  \
  template void Agent<D>::Impl::maybe_up();
RIPSNAV_AGENT_ROUNDS(2)
RIPSNAV_AGENT_ROUNDS(3)
#undef RIPSNAV_AGENT_ROUNDS

}  // namespace ripsnav
