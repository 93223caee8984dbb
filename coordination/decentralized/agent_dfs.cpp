// Stage 2, the DFS token. The robot decides its place in the team's aggregation tree (its DFS
// parent and children) and whether it is a cut vertex (Tarjan's low values), from the token
// messages over its sensing edges: TOKEN (visit me), BOUNCE (already visited), RETURN (a child's
// low and subtree sums), VISITED (a neighbour's discovery number). The root then checks that the
// token reached the whole roster and starts the rounds.
#include <algorithm>

#include "coordination/decentralized/agent_impl.hpp"

namespace ripsnav {

using namespace agent_detail;

template <int D>
void Agent<D>::Impl::dfs_start() {
  dfs.disc = 0;
  dfs.low = 0;
  dfs.counter = 1;
  dfs_visited_broadcast();
  dfs_advance();
}

template <int D>
void Agent<D>::Impl::dfs_visited_broadcast() {
  Message m = msg(Stage::Tree, kVisited);
  m.ids[0] = dfs.disc;
  if (!view.sens.empty()) net.broadcast_to(m, view.sens);
}

template <int D>
void Agent<D>::Impl::dfs_advance() {
  const std::vector<int>& sens = view.sens;
  while (dfs.next_try < sens.size() && (dfs.sens_disc[dfs.next_try] >= 0 || dfs.sens_child[dfs.next_try])) ++dfs.next_try;
  if (dfs.next_try < sens.size()) {
    dfs.trying = sens[dfs.next_try];
    dfs.trying_disc = dfs.counter;
    Message m = msg(Stage::Tree, kToken);
    m.ids[0] = dfs.counter;
    m.ids[1] = dfs.disc;
    net.send(dfs.trying, m);
    return;
  }
  // Finished: back edges lower low; the parent learns low with the token.
  for (std::size_t k = 0; k < sens.size(); ++k)
    if (sens[k] != dfs.parent && !dfs.sens_child[k] && dfs.sens_disc[k] >= 0) dfs.low = std::min(dfs.low, dfs.sens_disc[k]);
  if (id == root) {
    // The token must have visited the whole roster: a robot that heard nobody (or a team
    // whose discovery lost a link) would otherwise plan for a part of the team.
    if (static_cast<int>(dfs.agg[0]) != n) {
      poison();
      return;
    }
    dfs.is_cut = dfs.children.size() >= 2;
    if (!dfs.is_cut) dfs.max_h = std::max(dfs.max_h, hv);
    ctl.motion_edges = static_cast<std::uint64_t>(dfs.agg[1]);
    ctl.push_edges = static_cast<std::uint64_t>(dfs.agg[2]);
    atree.dfs_done = true;
    if (!def.echo_tree) {
      tree_done();
      root_start();
    } else if (atree.resume != nullptr) {
      const auto fn = atree.resume;
      atree.resume = nullptr;
      (this->*fn)();
    }
    return;
  }
  Message m = msg(Stage::Tree, kReturn);
  m.ids[0] = dfs.counter;
  m.ids[1] = dfs.low;
  for (int k = 0; k < 4; ++k) m.values[static_cast<std::size_t>(k)] = dfs.agg[k];
  if (!dfs.is_cut) dfs.max_h = std::max(dfs.max_h, hv);
  m.values[4] = dfs.max_h;
  net.send(dfs.parent, m);
  if (!def.echo_tree) tree_done();
}

// This robot's place in the aggregation tree is final (its children are known).
template <int D>
void Agent<D>::Impl::tree_done() {
  if (!def.echo_tree) {
    atree.parent = dfs.parent;
    atree.children = dfs.children;
    std::sort(atree.children.begin(), atree.children.end());
  }
  atree.done = true;
  rnd.up_parts.assign(atree.children.size(), {});
}

// Root: the rounds start once the aggregation tree is complete, and (DFS tree) the token is
// back. On the echo tree they start before: QUERY and CHECK need no token result.
template <int D>
void Agent<D>::Impl::root_start() {
  if ((!def.echo_tree && !atree.dfs_done) || !atree.done || poisoned) return;
  start_kind(0);
  next_query();
}

// Root: `fn` needs the token's results (the cut vertices' largest h, the roster check, the edge
// counts): true when it must wait for them (it runs when the token is back).
template <int D>
bool Agent<D>::Impl::await_dfs(void (Impl::*fn)()) {
  if (atree.dfs_done) return false;
  atree.resume = fn;
  return true;
}

// The echo flood (Chang's echo algorithm over the sensing edges): a robot joins the tree under
// the first JOIN it hears and forwards JOIN to its other sensing neighbours; each neighbour
// answers with exactly one message (its own JOIN, or an ECHO when it joined under us), and once
// all have, the robot's children are known and it echoes to its parent. The root's echo ends
// only when every robot of its component has its children: no DOWN can precede them.
template <int D>
void Agent<D>::Impl::echo_start() {
  atree.joined = true;
  Message m = msg(Stage::Tree, kJoin);
  m.ids[0] = -1;
  if (!view.sens.empty()) net.broadcast_to(m, view.sens);
  echo_check();
}

template <int D>
void Agent<D>::Impl::on_join(const Message& m) {
  if (index_of(view.sens, m.sender) < 0 || m.ids[0] == id) return;  // not an edge, or my child's
  if (!atree.joined) {
    atree.joined = true;
    atree.parent = m.sender;
    Message j = msg(Stage::Tree, kJoin);
    j.ids[0] = m.sender;
    net.broadcast_to(j, view.sens);
  }
  ++atree.heard;
  echo_check();
}

template <int D>
void Agent<D>::Impl::on_echo(const Message& m) {
  if (index_of(view.sens, m.sender) < 0) return;
  atree.children.insert(std::upper_bound(atree.children.begin(), atree.children.end(), m.sender), m.sender);
  ++atree.heard;
  echo_check();
}

template <int D>
void Agent<D>::Impl::echo_check() {
  if (atree.done || !atree.joined || atree.heard < view.sens.size()) return;
  tree_done();
  if (id == root) root_start();
  else net.send(atree.parent, msg(Stage::Tree, kEcho));
}

template <int D>
void Agent<D>::Impl::on_token(const Message& m) {
  if (dfs.disc >= 0) {
    Message b = msg(Stage::Tree, kBounce);
    b.ids[0] = dfs.disc;
    net.send(m.sender, b);
    return;
  }
  const int k = index_of(view.sens, m.sender);
  if (k < 0) {  // not a sensing neighbour of ours: the views disagree
    poison();
    return;
  }
  dfs.disc = m.ids[0];
  dfs.low = dfs.disc;
  dfs.counter = dfs.disc + 1;
  dfs.parent = m.sender;
  dfs.sens_disc[static_cast<std::size_t>(k)] = m.ids[1];
  dfs_visited_broadcast();
  dfs_advance();
}

template <int D>
void Agent<D>::Impl::on_visited(const Message& m) {
  const int k = index_of(view.sens, m.sender);
  if (k >= 0 && !dfs.sens_child[static_cast<std::size_t>(k)]) dfs.sens_disc[static_cast<std::size_t>(k)] = m.ids[0];
}

template <int D>
void Agent<D>::Impl::on_bounce(const Message& m) {
  if (m.sender != dfs.trying) return;
  const int k = index_of(view.sens, m.sender);
  dfs.sens_disc[static_cast<std::size_t>(k)] = m.ids[0];
  dfs.trying = -1;
  dfs_advance();
}

template <int D>
void Agent<D>::Impl::on_return(const Message& m) {
  if (m.sender != dfs.trying) return;
  const int k = index_of(view.sens, m.sender);
  dfs.sens_child[static_cast<std::size_t>(k)] = 1;
  dfs.sens_disc[static_cast<std::size_t>(k)] = dfs.trying_disc;
  dfs.children.push_back(m.sender);
  dfs.counter = m.ids[0];
  const int lc = m.ids[1];
  dfs.low = std::min(dfs.low, lc);
  if (id != root && lc >= dfs.disc) dfs.is_cut = true;
  for (int q = 0; q < 4; ++q) dfs.agg[q] += m.values[static_cast<std::size_t>(q)];
  dfs.max_h = std::max(dfs.max_h, m.values[4]);
  dfs.trying = -1;
  dfs_advance();
}

#define RIPSNAV_AGENT_DFS(D)                                 \
  template void Agent<D>::Impl::dfs_start();                 \
  template void Agent<D>::Impl::dfs_visited_broadcast();     \
  template void Agent<D>::Impl::dfs_advance();               \
  template void Agent<D>::Impl::on_token(const Message&);    \
  template void Agent<D>::Impl::on_visited(const Message&);  \
  template void Agent<D>::Impl::on_bounce(const Message&);   \
  template void Agent<D>::Impl::on_return(const Message&); \
  template void Agent<D>::Impl::tree_done();                \
  template void Agent<D>::Impl::root_start();               \
  template bool Agent<D>::Impl::await_dfs(void (Impl::*)());  \
  template void Agent<D>::Impl::echo_start();               \
  template void Agent<D>::Impl::on_join(const Message&);    \
  template void Agent<D>::Impl::on_echo(const Message&);    \
  template void Agent<D>::Impl::echo_check();
RIPSNAV_AGENT_DFS(2)
RIPSNAV_AGENT_DFS(3)
#undef RIPSNAV_AGENT_DFS

}  // namespace ripsnav
