// Stage 5, path and commit (Alg. 4, fixed). The DECIDE round names the tail; the robots on its
// path decide their moves from their hop tree (the head moves to the frontier node, every other
// robot into its parent's position) and commit in order: PREPARE tail -> head, COMMIT head ->
// tail (each robot commits its move as COMMIT reaches it), READY tail -> head. Nobody moves
// before READY reached the head, which then starts the push. Also what a robot has finished
// sending (Actuator::sent_all).
#include "coordination/decentralized/agent_impl.hpp"

namespace ripsnav {

using namespace agent_detail;

template <int D>
Move<D> Agent<D>::Impl::my_move(int g) const {
  Move<D> mv;
  mv.robot = id;
  mv.from = pos;
  mv.to = bfs[g].depth == 1 ? cur.p : nbr(tail.tree[g].parent)->p;
  return mv;
}

template <int D>
void Agent<D>::Impl::start_path(int g) {
  path.graph = g;
  path.child = -1;
  if (bfs[g].depth == 1) {  // tail = head
    commit(g);
    act.start_push(id, epoch);
    act.sent_all(id, epoch, SentPart::Path);
    return;
  }
  Message m = msg(Stage::Path, kPrepare);
  m.ids[0] = g;
  net.send(tail.tree[g].parent, m);
}

template <int D>
void Agent<D>::Impl::commit(int g) {
  act.commit_move(id, epoch, my_move(g));
}

template <int D>
void Agent<D>::Impl::on_prepare(const Message& m) {
  const int g = m.ids[0];
  path.graph = g;
  path.child = m.sender;
  if (bfs[g].depth == 1) {  // the head: confirm down the path
    commit(g);
    Message c = msg(Stage::Path, kCommit);
    c.ids[0] = g;
    net.send(path.child, c);
    return;
  }
  Message f = msg(Stage::Path, kPrepare);
  f.ids[0] = g;
  net.send(tail.tree[g].parent, f);
}

template <int D>
void Agent<D>::Impl::on_commit(const Message& m) {
  const int g = m.ids[0];
  path.graph = g;
  commit(g);
  if (path.child >= 0) {
    Message c = msg(Stage::Path, kCommit);
    c.ids[0] = g;
    net.send(path.child, c);
  } else {
    Message rd = msg(Stage::Path, kReady);
    rd.ids[0] = g;
    net.send(tail.tree[g].parent, rd);
    act.sent_all(id, epoch, SentPart::Path);  // the tail
  }
}

template <int D>
void Agent<D>::Impl::on_ready(const Message& m) {
  const int g = m.ids[0];
  if (bfs[g].depth == 1) {
    act.start_push(id, epoch);
    act.sent_all(id, epoch, SentPart::Path);
    return;
  }
  Message rd = msg(Stage::Path, kReady);
  rd.ids[0] = g;
  net.send(tail.tree[g].parent, rd);
  act.sent_all(id, epoch, SentPart::Path);
}

// Decide is said once both are over, whichever ends last.
template <int D>
void Agent<D>::Impl::sent_part(bool& done) {
  done = true;
  if (!sent.dfs || !sent.decide || sent.reported) return;
  sent.reported = true;
  act.sent_all(id, epoch, SentPart::Decide);
}

#define RIPSNAV_AGENT_COMMIT(D)                              \
  template Move<D> Agent<D>::Impl::my_move(int) const;       \
  template void Agent<D>::Impl::start_path(int);             \
  template void Agent<D>::Impl::commit(int);                 \
  template void Agent<D>::Impl::on_prepare(const Message&);  \
  template void Agent<D>::Impl::on_commit(const Message&);   \
  template void Agent<D>::Impl::on_ready(const Message&);    \
  template void Agent<D>::Impl::sent_part(bool&);
RIPSNAV_AGENT_COMMIT(2)
RIPSNAV_AGENT_COMMIT(3)
#undef RIPSNAV_AGENT_COMMIT

}  // namespace ripsnav
