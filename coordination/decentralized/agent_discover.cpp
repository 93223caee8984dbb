// Stage 1, discovery (Alg. 1). The robot decides who its neighbours are (the HELLOs it hears
// within the latency window: their positions and heuristic values) and its half of every edge's
// facts (sight, swept clearance, 2r push clearance) from its own obstacle sensing and the bodies
// it knows; FLAGS carries the halves to the neighbours, and an edge's facts are the AND of both.
// A FLAGS from a robot it did not hear, or a HELLO after its own FLAGS, poisons the epoch.
#include <algorithm>
#include <bit>
#include <cmath>

#include "coordination/decentralized/agent_impl.hpp"
#include "geometry/predicates.hpp"

namespace ripsnav {

using namespace agent_detail;

template <int D>
void Agent<D>::Impl::discover_start() {
  const std::uint64_t e = epoch;
  Message m = msg(Stage::Discover, kHello);
  for (int d = 0; d < D; ++d) m.values[static_cast<std::size_t>(d)] = pos[d];
  m.values[3] = hv;
  const double L = def.latency_bound_ms;
  const double t0 = net.now();
  net.broadcast(m);
  for (int k = 1; k < def.hello_repeats; ++k)
    net.call_at(t0 + k * L, [this, e, m] {
      if (epoch == e) net.broadcast(m);
    });
  // Strictly after the last copy can arrive (equal times would order by scheduling).
  const double window = def.hello_repeats * L + std::max(1e-3, 1e-3 * L);
  net.call_at(t0 + window, [this, e] {
    if (epoch == e) send_flags();
  });
}

template <int D>
void Agent<D>::Impl::on_hello(const Message& m) {
  if (nbr(m.sender) != nullptr) return;  // a repeat
  if (view.flags_sent) {                 // too late: our FLAGS did not cover this robot
    poison();
    return;
  }
  Nbr w;
  w.id = m.sender;
  for (int d = 0; d < D; ++d) w.p[d] = m.values[static_cast<std::size_t>(d)];
  w.h = m.values[3];
  auto it = std::lower_bound(view.nbrs.begin(), view.nbrs.end(), w.id, [](const Nbr& a, int b) { return a.id < b; });
  view.nbrs.insert(it, w);
}

template <int D>
auto Agent<D>::Impl::recall(int j, const Vec<D>& other) const -> const EdgeMemo* {
  auto it = std::lower_bound(memo.edges.begin(), memo.edges.end(), j, [](const EdgeMemo& a, int b) { return a.id < b; });
  if (it == memo.edges.end() || it->id != j || it->self != pos || it->other != other) return nullptr;
  return &*it;
}

// One pass over the known bodies but mine and the other end's: none within r of the edge
// (sight), and none strictly within 2r (push clearance; only asked when the first holds).
template <int D>
std::pair<bool, bool> Agent<D>::Impl::bodies_clear_of_edge(const Vec<D>& b, int skip) const {
  const double r = def.robot.radius;
  const SegmentBox<D> box(pos, b, 2 * r);
  bool push = true;
  for (const Nbr& w : view.nbrs) {
    if (w.id == skip || box.far(w.p)) continue;
    if (compare_point_segment_distance<D>(w.p, pos, b, r) != Sign::Positive) return {false, false};
    if (push && compare_point_segment_distance<D>(w.p, pos, b, 2 * r) == Sign::Negative) push = false;
  }
  return {true, push};
}

// My half of each edge's facts: sight (no obstacle, no known body within r), swept clearance,
// and 2r clearance from every known body. Bodies that matter lie within R of an endpoint.
template <int D>
void Agent<D>::Impl::my_halves(std::vector<int>& ids, std::vector<std::uint8_t>& fl) {
  memo.seen_now.clear();
  for (const Nbr& w : view.nbrs) memo.seen_now.push_back({w.id, w.p});
  memo.same_neighbourhood = pos == memo.pos_prev && memo.seen_now == memo.seen_prev;
  if (memo.same_neighbourhood) {
    for (std::size_t k = 0; k < view.nbrs.size(); ++k) {
      view.nbrs[k].half = memo.halves_prev[k];
      ids.push_back(view.nbrs[k].id);
      fl.push_back(memo.halves_prev[k]);
    }
  }
  memo.edges_next.clear();
  // One sensing batch for the edges not recalled: sight, and swept clearance where sight holds.
  sense_q.clear();
  if (!memo.same_neighbourhood)
    for (const Nbr& w : view.nbrs)
      if (recall(w.id, w.p) == nullptr) {
        sense_q.push_back({SenseKind::SightClear, pos, w.p, false});
        sense_q.push_back({SenseKind::SweptClear, pos, w.p, true});
      }
  sense_batch();
  std::size_t at = 0;
  for (Nbr& w : view.nbrs) {
    if (memo.same_neighbourhood) break;
    std::uint8_t f = 0;
    const EdgeMemo* m = recall(w.id, w.p);
    const bool sight = m ? m->sight : sense_a[at] != 0;
    const bool swept = m ? m->swept : sense_a[at + 1] != 0;
    if (m == nullptr) at += 2;
    if (sight) memo.edges_next.push_back({w.id, pos, w.p, sight, swept});
    if (sight) {
      const auto [los, push] = bodies_clear_of_edge(w.p, w.id);
      if (los) {
        f |= kLos;
        if (swept) {
          f |= kClear;
          if (push) f |= kPushOk;
        }
      }
    }
    w.half = f;
    ids.push_back(w.id);
    fl.push_back(f);
  }
  if (!memo.same_neighbourhood) {
    memo.edges.swap(memo.edges_next);
    memo.seen_prev.swap(memo.seen_now);
    memo.pos_prev = pos;
    memo.halves_prev = fl;
  }
}

template <int D>
void Agent<D>::Impl::send_flags() {
  view.flags_sent = true;
  std::vector<int> ids;
  std::vector<std::uint8_t> fl;
  my_halves(ids, fl);
  // 16 neighbours per chunk: two ids per double (exact below 2^26 robots), 3 bits each in
  // ids[0] (entries 0-7) and ids[4] (8-15).
  const int total = std::max<int>(1, static_cast<int>((ids.size() + kFlagsPerChunk - 1) / kFlagsPerChunk));
  const std::vector<int> to = ids_of_nbrs();
  for (int c = 0; c < total; ++c) {
    Message m = msg(Stage::Discover, kFlags);
    m.ids[1] = c;
    m.ids[2] = total;
    std::int32_t bits[2] = {0, 0};
    int cnt = 0;
    for (std::size_t k = static_cast<std::size_t>(c) * kFlagsPerChunk; k < ids.size() && cnt < kFlagsPerChunk; ++k, ++cnt) {
      m.values[static_cast<std::size_t>(cnt / 2)] += cnt % 2 == 0 ? ids[k] * kIdShift : ids[k];
      bits[cnt / 8] |= fl[k] << (3 * (cnt % 8));
    }
    m.ids[0] = bits[0];
    m.ids[4] = bits[1];
    m.ids[3] = cnt;
    net.broadcast_to(m, to);
  }
  check_flags_ready();
}

template <int D>
std::vector<int> Agent<D>::Impl::ids_of_nbrs() const {
  std::vector<int> v;
  v.reserve(view.nbrs.size());
  for (const Nbr& w : view.nbrs) v.push_back(w.id);
  return v;
}

template <int D>
void Agent<D>::Impl::on_flags(const Message& m) {
  Nbr* w = nbr(m.sender);
  if (w == nullptr) {  // it heard us, we did not hear it
    poison();
    return;
  }
  const bool was_complete = w->chunks_total >= 0 && std::popcount(w->chunks_got) >= w->chunks_total;
  const std::uint64_t bit = std::uint64_t{1} << (m.ids[1] & 63);
  const bool new_chunk = (w->chunks_got & bit) == 0;
  w->chunks_total = m.ids[2];
  w->chunks_got |= bit;
  if (!was_complete && std::popcount(w->chunks_got) >= w->chunks_total) ++view.nbrs_complete;
  // The listed ids ascend (the sender's neighbours in id order): bisect for mine.
  const auto listed = [&m](int k) {
    const double v = m.values[static_cast<std::size_t>(k / 2)];
    const double hi = std::floor(v * (1.0 / kIdShift));
    return static_cast<int>(k % 2 == 0 ? hi : v - hi * kIdShift);
  };
  const auto bits_of = [&m](int k) {
    return static_cast<std::uint8_t>((m.ids[k / 8 == 0 ? 0 : 4] >> (3 * (k % 8))) & 7);
  };
  if (new_chunk)
    for (int k = 0; k < m.ids[3]; ++k) w->listed.emplace_back(listed(k), bits_of(k));
  int lo = 0, hi = m.ids[3];
  while (lo < hi) {
    const int mid = (lo + hi) / 2;
    if (listed(mid) < id) lo = mid + 1;
    else hi = mid;
  }
  if (lo < m.ids[3] && listed(lo) == id) {
    w->lists_me = true;
    w->theirs = bits_of(lo);
  }
  check_flags_ready();
}

// Every neighbour's FLAGS arrived and lists me: the edge facts, the sensing and motion graphs
// and my fences are known; the DFS token may start and the deferred messages are replayed.
template <int D>
void Agent<D>::Impl::check_flags_ready() {
  if (view.flags_ready || poisoned || !view.flags_sent) return;
  if (view.nbrs_complete < view.nbrs.size()) return;
  for (const Nbr& w : view.nbrs)
    if (!w.lists_me) {
      poison();
      return;
    }
  view.flags_ready = true;
  for (Nbr& w : view.nbrs) {
    w.flags = w.half & w.theirs;
    view.comm_ids.push_back(w.id);
    if (w.flags & kLos) view.sens.push_back(w.id);
    if (w.flags & kClear) view.graph_nbrs[kMotion].push_back(w.id);
    if (w.flags & kPushOk) view.graph_nbrs[kPush].push_back(w.id);
    if (w.id > id) {
      if (w.flags & kClear) dfs.agg[1] += 1;
      if (w.flags & kPushOk) dfs.agg[2] += 1;
    }
  }
  dfs.agg[0] = 1;
  dfs.sens_disc.assign(view.sens.size(), -1);
  dfs.sens_child.assign(view.sens.size(), 0);
  build_nbr_edges();
  build_owned(0);
  dfs.agg[3] = cands.owned_fences;
  std::vector<Message> later;
  later.swap(view.deferred);
  if (id == root) {
    if (def.echo_tree) echo_start();
    dfs_start();
  }
  for (const Message& m : later) receive(m);
}

// The sensing edges between two of my neighbours: each one's FLAGS gave its half of the edge.
// An edge passing near a candidate's node makes its lower end witness a cut in CHECK, so the
// owner drops that candidate (locally_infeasible) without a round.
template <int D>
void Agent<D>::Impl::build_nbr_edges() {
  view.nbr_edges.clear();
  view.nbr_edge_pos.clear();
  using Entry = std::pair<int, std::uint8_t>;
  const auto by_id = [](const Entry& a, const Entry& b) { return a.first < b.first; };
  for (Nbr& w : view.nbrs) std::sort(w.listed.begin(), w.listed.end(), by_id);
  for (const Nbr& a : view.nbrs)
    for (const auto& [b, ha] : a.listed) {
      if (b <= a.id || b == id || (ha & kLos) == 0) continue;
      const Nbr* nb = nbr(b);
      if (nb == nullptr) continue;
      const auto it = std::lower_bound(nb->listed.begin(), nb->listed.end(), Entry{a.id, 0}, by_id);
      if (it == nb->listed.end() || it->first != a.id || (it->second & kLos) == 0) continue;
      view.nbr_edges.emplace_back(a.id, b);
      view.nbr_edge_pos.emplace_back(a.p, nb->p);
    }
}

template <int D>
void Agent<D>::Impl::poison() {
  poisoned = true;  // never reports up: the root cannot finish, nobody moves this epoch
}

#define RIPSNAV_AGENT_DISCOVER(D)                                                              \
  template void Agent<D>::Impl::discover_start();                                              \
  template void Agent<D>::Impl::on_hello(const Message&);                                      \
  template auto Agent<D>::Impl::recall(int, const Vec<D>&) const -> const EdgeMemo*;           \
  template std::pair<bool, bool> Agent<D>::Impl::bodies_clear_of_edge(const Vec<D>&, int) const; \
  template void Agent<D>::Impl::my_halves(std::vector<int>&, std::vector<std::uint8_t>&);      \
  template void Agent<D>::Impl::send_flags();                                                  \
  template std::vector<int> Agent<D>::Impl::ids_of_nbrs() const;                               \
  template void Agent<D>::Impl::on_flags(const Message&);                                      \
  template void Agent<D>::Impl::check_flags_ready();                                           \
  template void Agent<D>::Impl::build_nbr_edges();                                             \
  template void Agent<D>::Impl::poison();
RIPSNAV_AGENT_DISCOVER(2)
RIPSNAV_AGENT_DISCOVER(3)
#undef RIPSNAV_AGENT_DISCOVER

}  // namespace ripsnav
