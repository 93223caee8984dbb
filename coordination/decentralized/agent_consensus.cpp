// Stage 3 with Consensus::Flood: flooding consensus on the least candidate key (a kFlood round
// replaces QUERY's convergecast). The robot decides the least key it knows from its own least
// owned candidate and the CONS messages of its sensing neighbours, re-sending on every
// improvement; CONSACKs (Dijkstra-Scholten) tell the root that the flood has ended. The root
// then fetches the winner's node and vertices from its owner with an exact QUERY.
#include "coordination/decentralized/agent_impl.hpp"

namespace ripsnav {

using namespace agent_detail;

// The thesis's Alg. 2 scheme, kept for reproduction: every robot floods its least candidate
// key over the sensing graph and re-sends on every improvement; instead of the thesis's time
// limit, Dijkstra-Scholten acknowledgments tell the root (the initiator) that the flood has
// ended, when every robot holds the team's least key. Decisions equal the tree scheme's.
template <int D>
void Agent<D>::Impl::cons_start() {
  cons.now = Cons{};
  cons.now.has = !query.list.empty();
  if (cons.now.has) cons.now.key = query.list.front().key;
  rnd.ups_pending = 0;  // no convergecast: the root learns the end from the acknowledgments
  if (id != root) rnd.up_sent = true;
  if (id == root) {
    cons.now.ds_parent = -1;
    cons_send();
    cons_try_finish();
  }
  std::vector<Message> early;
  early.swap(cons.early);
  for (const Message& e : early) on_cons(e);
}

template <int D>
void Agent<D>::Impl::cons_send() {
  Message m = msg(cand_stage(), kCons);
  m.ids[0] = cons.now.has ? 1 : 0;
  m.ids[3] = kFlood;
  m.ids[4] = rnd.round;
  put_key(m, cons.now.key);
  cons.now.sent = true;
  cons.now.deficit += static_cast<int>(view.sens.size());
  if (!view.sens.empty()) net.broadcast_to(m, view.sens);
}

template <int D>
void Agent<D>::Impl::on_cons(const Message& m) {
  if (index_of(view.sens, m.sender) < 0) return;  // heard in range, not a sensing neighbour
  const int r = m.ids[4];
  if (r > rnd.round || (r == rnd.round && !rnd.started)) {
    cons.early.push_back(m);
    return;
  }
  if (r < rnd.round || rnd.kind != kFlood) return;
  bool improved = false;
  if (m.ids[0] != 0) {
    const CandidateKey k = get_key(m);
    if (!cons.now.has || k < cons.now.key) {
      cons.now.has = true;
      cons.now.key = k;
      improved = true;
    }
  }
  const bool idle = cons.now.ds_parent == -2;
  if (improved || !cons.now.sent) cons_send();
  if (idle) {
    cons.now.ds_parent = m.sender;
  } else {
    Message a = msg(cand_stage(), kConsAck);
    a.ids[4] = rnd.round;
    net.send(m.sender, a);
  }
  cons_try_finish();
}

template <int D>
void Agent<D>::Impl::on_cons_ack(const Message& m) {
  if (m.ids[4] != rnd.round || rnd.kind != kFlood) return;
  --cons.now.deficit;
  cons_try_finish();
}

template <int D>
void Agent<D>::Impl::cons_try_finish() {
  if (cons.now.ds_parent == -2 || cons.now.deficit > 0) return;
  const int parent = cons.now.ds_parent;
  cons.now.ds_parent = -2;
  if (parent == -1) {
    rnd.own_ready = true;
    maybe_up();
    return;
  }
  Message a = msg(cand_stage(), kConsAck);
  a.ids[4] = rnd.round;
  net.send(parent, a);
}

// Root: the flood agreed on a key; its owner alone knows the node and the vertices.
template <int D>
void Agent<D>::Impl::cons_done() {
  if (!cons.now.has) {
    next_kind();
    return;
  }
  Message m = down_msg(kQuery);
  m.ids[0] = ctl.ki;
  m.ids[1] = 1;
  m.ids[2] = 1 | (1 << 1);  // exact, a batch of one
  put_key(m, cons.now.key);
  root_round(kQuery, {m});
}

#define RIPSNAV_AGENT_CONSENSUS(D)                          \
  template void Agent<D>::Impl::cons_start();               \
  template void Agent<D>::Impl::cons_send();                \
  template void Agent<D>::Impl::on_cons(const Message&);    \
  template void Agent<D>::Impl::on_cons_ack(const Message&); \
  template void Agent<D>::Impl::cons_try_finish();          \
  template void Agent<D>::Impl::cons_done();
RIPSNAV_AGENT_CONSENSUS(2)
RIPSNAV_AGENT_CONSENSUS(3)
#undef RIPSNAV_AGENT_CONSENSUS

}  // namespace ripsnav
