// Stage 3, rounds on the aggregation tree (the DFS tree of stage 2). A round's DOWN travels from
// the root to the leaves and its UP (the subtree's result) back. The robot decides its own part
// of each round from the DOWN and its own state, and combines its children's UPs: QUERY, its
// least untried owned candidate of the current kind (above the last key the root sent); CHECK,
// its witness bits for the candidate the DOWN carries. The other kinds' own parts live with their
// stages (hop depths, hop trees, bridge, path); the root decides from the results
// (agent_controller.cpp).
#include <algorithm>

#include "coordination/decentralized/agent_impl.hpp"

namespace ripsnav {

using namespace agent_detail;

// Candidate payload: doubles (key, p, vertices) over ceil(len / 8) parts; ints = simplex.
template <int D>
std::vector<double> Agent<D>::Impl::cand_doubles(const CandidateKey& k, const Vec<D>& p, int nv,
                                                 const std::array<Vec<D>, 3>& verts) {
  std::vector<double> v;
  v.push_back(k.key);
  for (int d = 0; d < D; ++d) v.push_back(p[d]);
  for (int q = 0; q < nv; ++q)
    for (int d = 0; d < D; ++d) v.push_back(verts[static_cast<std::size_t>(q)][d]);
  return v;
}

template <int D>
int Agent<D>::Impl::simplex_size(const CandidateKey& k) {
  int c = 0;
  for (const int s : k.simplex) c += s >= 0;
  return c;
}

template <int D>
int Agent<D>::Impl::parts_for(const CandidateKey& k, bool has) {
  if (!has) return 1;
  const int len = 1 + D + D * simplex_size(k);
  return (len + 7) / 8;
}

template <int D>
int Agent<D>::Impl::parts_for_msg(const Message& m) {
  CandidateKey k;
  for (int s = 0; s < 3; ++s) k.simplex[static_cast<std::size_t>(s)] = m.ids[static_cast<std::size_t>(s)];
  return parts_for(k, has_of(m.ids[3]));
}

template <int D>
std::vector<Message> Agent<D>::Impl::cand_messages(Stage st, Mt t, int rk, bool has, const CandidateKey& k,
                                                   const Vec<D>& p, int nv,
                                                   const std::array<Vec<D>, 3>& verts) const {
  std::vector<Message> out;
  const std::vector<double> v = has ? cand_doubles(k, p, nv, verts) : std::vector<double>{};
  const int parts = parts_for(k, has);
  for (int q = 0; q < parts; ++q) {
    Message m = msg(st, t);
    m.ids[4] = rnd.round;
    m.ids[3] = pack(rk, q, k, has);
    for (int s = 0; s < 3; ++s) m.ids[static_cast<std::size_t>(s)] = k.simplex[static_cast<std::size_t>(s)];
    for (std::size_t i = 0; i < 8 && q * 8 + i < v.size(); ++i) m.values[i] = v[q * 8 + i];
    out.push_back(m);
  }
  return out;
}

template <int D>
void Agent<D>::Impl::parse_cand(std::span<const Message> parts, CandidateKey& k, Vec<D>& p, int& nv,
                                std::array<Vec<D>, 3>& verts) {
  const Message& m0 = parts[0];
  for (int s = 0; s < 3; ++s) k.simplex[static_cast<std::size_t>(s)] = m0.ids[static_cast<std::size_t>(s)];
  unpack_key(m0.ids[3], k);
  std::vector<double> v(parts.size() * 8);
  for (const Message& m : parts)
    for (std::size_t i = 0; i < 8; ++i) v[static_cast<std::size_t>(part_of(m.ids[3])) * 8 + i] = m.values[i];
  k.key = v[0];
  for (int d = 0; d < D; ++d) p[d] = v[static_cast<std::size_t>(1 + d)];
  nv = simplex_size(k);
  for (int q = 0; q < nv; ++q)
    for (int d = 0; d < D; ++d) verts[static_cast<std::size_t>(q)][d] = v[static_cast<std::size_t>(1 + D + q * D + d)];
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
    rnd.down_expected = rnd.kind == kCheck ? parts_for_msg(m) : 1;
    rnd.started = false;
  }
  if (rnd.started) return;
  for (const Message& q : rnd.down_parts)
    if (part_of(q.ids[3]) == part_of(m.ids[3])) return;
  rnd.down_parts.push_back(m);
  for (const int c : dfs.children) net.send(c, m);
  if (static_cast<int>(rnd.down_parts.size()) < rnd.down_expected) return;
  std::sort(rnd.down_parts.begin(), rnd.down_parts.end(),
            [](const Message& a, const Message& b) { return part_of(a.ids[3]) < part_of(b.ids[3]); });
  rnd.started = true;
  start_round();
}

template <int D>
void Agent<D>::Impl::start_round() {
  rnd.ups_pending = static_cast<int>(dfs.children.size());
  for (auto& p : rnd.up_parts) p.clear();
  rnd.own_ready = false;
  rnd.up_sent = false;
  const Message& m = rnd.down_parts[0];
  switch (rnd.kind) {
    case kFlood:
    case kQuery: start_query(m); break;
    case kCheck: start_check(); break;
    case kBfs: start_bfs(m); break;  // starts the hop-tree flood at the viewers; also its first wave
    case kWave: start_wave(); break;
    case kTreeRound: start_tree(m); break;
    case kCap: start_cap(m); break;
    case kDecide:
      rnd.own_ready = true;
      if (m.ids[0] == 1 && m.ids[1] == id) start_path(m.ids[2]);
      break;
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

template <int D>
void Agent<D>::Impl::start_query(const Message& m) {
  query.best.reset();
  const int k = m.ids[0];
  ctl.ki = k;
  build_owned(k);
  const bool hl = m.ids[1] != 0;
  const CandidateKey lk = get_key(m);
  const bool exact = m.ids[2] != 0;  // fetch the flood's winner from its owner
  for (const Cand& c : cands.owned[k])
    if (exact ? c.key == lk : (!hl || lk < c.key)) {
      query.best = c;
      break;
    }
  query.nv = 0;
  if (query.best) {
    query.nv = simplex_size(query.best->key);
    for (int v = 0; v < query.nv; ++v)
      query.verts[static_cast<std::size_t>(v)] = vertex_pos(query.best->key.simplex[static_cast<std::size_t>(v)]);
  }
  if (rk_of(m.ids[3]) == kFlood) {
    cons_start();
    return;
  }
  rnd.own_ready = true;
}

template <int D>
void Agent<D>::Impl::start_check() {
  cur = Current{};
  parse_cand(rnd.down_parts, cur.key, cur.p, cur.nv, cur.verts);
  cur.serial = rnd.round;
  for (Bfs& b : bfs) b = Bfs{};
  for (Tree& t : tail.tree) t = Tree{};
  for (auto& pp : tail.pending_parent) pp.clear();
  for (int g = 0; g < 2; ++g) bfs[g].nd.assign(view.graph_nbrs[g].size(), kInf);
  wave.flood_sent = wave.flood_recv = 0;
  for (int& l : check.slot_labels) l = -1;
  check.bits = witness();
  if (bridge.active && my_slot() >= 0) check.slot_labels[my_slot()] = bridge.mlabel;
  rnd.own_ready = true;
}

template <int D>
int Agent<D>::Impl::my_slot() const {
  for (int s = 0; s < cur.nv; ++s)
    if (cur.key.simplex[static_cast<std::size_t>(s)] == id) return s;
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
  if (m.ids[4] != rnd.round || rnd.up_sent) return;
  auto it = std::find(dfs.children.begin(), dfs.children.end(), m.sender);
  if (it == dfs.children.end()) return;
  auto& parts = rnd.up_parts[static_cast<std::size_t>(it - dfs.children.begin())];
  for (const Message& q : parts)
    if (part_of(q.ids[3]) == part_of(m.ids[3])) return;
  parts.push_back(m);
  const int need = rnd.kind == kQuery ? parts_for_msg(m) : 1;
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
    case kQuery:
      if (has_of(m.ids[3])) {
        Cand c;
        int nv = 0;
        std::array<Vec<D>, 3> verts{};
        parse_cand(parts, c.key, c.p, nv, verts);
        if (!query.best || c.key < query.best->key) {
          query.best = c;
          query.nv = nv;
          query.verts = verts;
        }
      }
      break;
    case kCheck:
      check.bits |= m.ids[0];
      for (int q = 0; q < 3; ++q) check.slot_labels[q] = std::max(check.slot_labels[q], m.ids[static_cast<std::size_t>(1 + q)]);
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
    const CandidateKey k = query.best ? query.best->key : CandidateKey{};
    out = cand_messages(round_stage(kQuery), kUp, kQuery, query.best.has_value(), k,
                        query.best ? query.best->p : Vec<D>::Zero(), query.nv, query.verts);
  } else {
    Message m = msg(round_stage(rnd.kind), kUp);
    m.ids[4] = rnd.round;
    m.ids[3] = rnd.kind;
    switch (rnd.kind) {
      case kCheck:
        m.ids[0] = check.bits;
        for (int q = 0; q < 3; ++q) m.ids[static_cast<std::size_t>(1 + q)] = check.slot_labels[q];
        break;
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
  for (const Message& m : out) net.send(dfs.parent, m);
}

#define RIPSNAV_AGENT_ROUNDS(D)                                                                     \
  template std::vector<double> Agent<D>::Impl::cand_doubles(const CandidateKey&, const Vec<D>&, int, \
                                                            const std::array<Vec<D>, 3>&);          \
  template int Agent<D>::Impl::simplex_size(const CandidateKey&);                                   \
  template int Agent<D>::Impl::parts_for(const CandidateKey&, bool);                                \
  template int Agent<D>::Impl::parts_for_msg(const Message&);                                       \
  template std::vector<Message> Agent<D>::Impl::cand_messages(                                      \
      Stage, Mt, int, bool, const CandidateKey&, const Vec<D>&, int, const std::array<Vec<D>, 3>&)  \
      const;                                                                                        \
  template void Agent<D>::Impl::parse_cand(std::span<const Message>, CandidateKey&, Vec<D>&, int&,  \
                                           std::array<Vec<D>, 3>&);                                 \
  template Stage Agent<D>::Impl::round_stage(int) const;                                            \
  template void Agent<D>::Impl::root_round(int, std::vector<Message>);                              \
  template Message Agent<D>::Impl::down_msg(int) const;                                             \
  template void Agent<D>::Impl::on_down(const Message&);                                            \
  template void Agent<D>::Impl::start_round();                                                      \
  template void Agent<D>::Impl::start_query(const Message&);                                        \
  template void Agent<D>::Impl::start_check();                                                      \
  template int Agent<D>::Impl::my_slot() const;                                                     \
  template bool Agent<D>::Impl::progress_noncut() const;                                            \
  template bool Agent<D>::Impl::tail_candidate() const;                                             \
  template void Agent<D>::Impl::on_up(const Message&);                                              \
  template void Agent<D>::Impl::combine(std::span<const Message>);                                  \
  template void Agent<D>::Impl::maybe_up();
RIPSNAV_AGENT_ROUNDS(2)
RIPSNAV_AGENT_ROUNDS(3)
#undef RIPSNAV_AGENT_ROUNDS

}  // namespace ripsnav
