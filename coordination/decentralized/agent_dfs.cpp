// Stage 2, the DFS token. The robot decides its place in the team's aggregation tree (its DFS
// parent and children) and whether it is a cut vertex (Tarjan's low values), from the token
// messages over its sensing edges: TOKEN (visit me), BOUNCE (already visited), RETURN (a child's
// low and subtree sums), VISITED (a neighbour's discovery number). The root then checks that the
// token reached the whole roster and starts the rounds. A robot's first token message after its
// visit (TOKEN to the next neighbour, or RETURN) goes to all its sensing neighbours and names its
// addressee: to the others it is the VISITED news (ids[2] addressee, ids[3] sender's number), so
// no separate VISITED is sent (one message less per robot; the news arrives as before).
#include <algorithm>

#include "coordination/decentralized/agent_impl.hpp"

namespace ripsnav {

using namespace agent_detail;

template <int D>
void Agent<D>::Impl::dfs_start() {
  if (!skip_token()) ctl.stats.token = true;
  dfs.disc = 0;
  dfs.low = 0;
  dfs.counter = 1;
  dfs_advance(true);
}

template <int D>
void Agent<D>::Impl::dfs_visited_broadcast() {
  Message m = msg(Stage::Tree, kVisited);
  m.ids[0] = dfs.disc;
  if (!view.sens.empty()) net.broadcast_to(m, view.sens);
}

// announce: the robot was just visited, so this message also tells its other sensing
// neighbours (a multicast to all of them, naming the addressee).
template <int D>
void Agent<D>::Impl::dfs_send(Message& m, int to, bool announce) {
  m.ids[2] = to;
  m.ids[3] = dfs.disc;
  if (announce) net.broadcast_to(m, view.sens);
  else net.send(to, m);
}

template <int D>
void Agent<D>::Impl::dfs_advance(bool announce) {
  const std::vector<int>& sens = view.sens;
  while (dfs.next_try < sens.size() && (dfs.sens_disc[dfs.next_try] >= 0 || dfs.sens_child[dfs.next_try])) ++dfs.next_try;
  if (dfs.next_try < sens.size()) {
    dfs.trying = sens[dfs.next_try];
    dfs.trying_disc = dfs.counter;
    Message m = msg(Stage::Tree, kToken);
    m.ids[0] = dfs.counter;
    m.ids[1] = dfs.disc;
    dfs_send(m, dfs.trying, announce);
    return;
  }
  // A root with no neighbour left to try at its start has no neighbour (or all were visited):
  // the news still goes out as before.
  if (announce && id == root) dfs_visited_broadcast();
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
    sent_dfs();
    return;
  }
  Message m = msg(Stage::Tree, kReturn);
  m.ids[0] = dfs.counter;
  m.ids[1] = dfs.low;
  for (int k = 0; k < 4; ++k) m.values[static_cast<std::size_t>(k)] = dfs.agg[k];
  if (!dfs.is_cut) dfs.max_h = std::max(dfs.max_h, hv);
  m.values[4] = dfs.max_h;
  dfs_send(m, dfs.parent, announce);
  if (!def.echo_tree) tree_done();
  sent_dfs();  // every neighbour was tried: no token comes back here this epoch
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
  if (implicit_first_query()) start_first_query();
  else next_query();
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
  for (int q = 0; q < 3; ++q) atree.sum[q] += m.values[static_cast<std::size_t>(q)];
  atree.max_h = std::max(atree.max_h, m.values[3]);
  atree.unsure += m.ids[0];
  ++atree.heard;
  echo_check();
}

template <int D>
void Agent<D>::Impl::echo_check() {
  if (atree.done || !atree.joined || atree.heard < view.sens.size()) return;
  tree_done();
  // My own part (dfs.agg may hold the token's subtree sums by now): me, my edges to higher ids.
  atree.sum[0] += 1;
  for (int g = 0; g < 2; ++g)
    for (int j : view.graph_nbrs[g]) atree.sum[1 + g] += j > id ? 1 : 0;
  const int cut = skip_token() ? local_cut() : -1;
  if (cut < 0) ++atree.unsure;
  if (cut == 1) dfs.is_cut = true;  // the token, if it runs, finds the same
  if (cut == 0) atree.max_h = std::max(atree.max_h, hv);
  if (id == root) {
    echo_root_done();
    root_start();
    return;
  }
  Message e = msg(Stage::Tree, kEcho);
  for (int q = 0; q < 3; ++q) e.values[static_cast<std::size_t>(q)] = atree.sum[q];
  e.values[3] = atree.max_h;
  e.ids[0] = atree.unsure;
  net.send(atree.parent, e);
  if (implicit_first_query() && !poisoned) start_first_query();
}

template <int D>
bool Agent<D>::Impl::skip_token() const {
  return def.echo_tree && def.token_when_needed;
}

// My cut-vertex status from what discovery told me (0 no, 1 yes, -1 cannot tell): the graph of
// the robots I hear, without me, with the sensing edges between them (both halves came with
// their FLAGS: view.nbr_edges). One component holding all my sensing neighbours: every path
// through me has a way around me. Otherwise, a component none of whose robots lists a sight
// half to a robot I do not hear is a whole component of the team without me: I am a cut vertex.
// Else a longer way around me may exist, and the token decides.
template <int D>
int Agent<D>::Impl::local_cut() const {
  const std::vector<Nbr>& nb = view.nbrs;
  std::vector<std::size_t> up(nb.size());
  for (std::size_t k = 0; k < nb.size(); ++k) up[k] = k;
  const auto find = [&up](std::size_t k) {
    while (up[k] != k) k = up[k] = up[up[k]];
    return k;
  };
  const auto at = [this](int j) { return static_cast<std::size_t>(nbr(j) - view.nbrs.data()); };
  for (const auto& [a, b] : view.nbr_edges) up[find(at(a))] = find(at(b));
  std::vector<std::uint8_t> open(nb.size(), 0);  // by component: may reach a robot I do not hear
  for (std::size_t k = 0; k < nb.size(); ++k)
    for (const auto& [x, half] : nb[k].listed)
      if (x != id && (half & kLos) && nbr(x) == nullptr) open[find(k)] = 1;
  std::vector<std::size_t> roots;
  for (int s : view.sens) roots.push_back(find(at(s)));
  std::sort(roots.begin(), roots.end());
  roots.erase(std::unique(roots.begin(), roots.end()), roots.end());
  if (roots.size() <= 1) return 0;
  for (std::size_t r : roots)
    if (!open[r]) return 1;
  return -1;
}

// Root, the echo is back (token_when_needed): the roster check, and when every robot knows alone
// whether it is a cut vertex, the token's results without waiting for it (the largest h of a
// non-cut robot, the edge counts). The token still runs beside the rounds (started with the
// echo, so a step that needs it waits no longer than before); its results are the same.
template <int D>
void Agent<D>::Impl::echo_root_done() {
  if (!skip_token()) return;
  if (static_cast<int>(atree.sum[0]) != n) {
    poison();
    return;
  }
  if (atree.unsure > 0) {
    ctl.stats.token = true;  // the controller waits for the token
    return;
  }
  dfs.max_h = atree.max_h;
  ctl.motion_edges = static_cast<std::uint64_t>(atree.sum[1]);
  ctl.push_edges = static_cast<std::uint64_t>(atree.sum[2]);
  atree.dfs_done = true;
}

template <int D>
void Agent<D>::Impl::on_token(const Message& m) {
  if (m.ids[2] != id) {  // a neighbour's first message after its visit, addressed to another
    note_visited(m.sender, m.ids[3]);
    return;
  }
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
  dfs_advance(true);
}

template <int D>
void Agent<D>::Impl::on_visited(const Message& m) {
  note_visited(m.sender, m.ids[0]);
}

template <int D>
void Agent<D>::Impl::note_visited(int sender, int disc) {
  const int k = index_of(view.sens, sender);
  if (k >= 0 && !dfs.sens_child[static_cast<std::size_t>(k)]) dfs.sens_disc[static_cast<std::size_t>(k)] = disc;
}

template <int D>
void Agent<D>::Impl::on_bounce(const Message& m) {
  if (m.sender != dfs.trying) return;
  const int k = index_of(view.sens, m.sender);
  dfs.sens_disc[static_cast<std::size_t>(k)] = m.ids[0];
  dfs.trying = -1;
  dfs_advance(false);
}

template <int D>
void Agent<D>::Impl::on_return(const Message& m) {
  if (m.ids[2] != id) {  // a neighbour returning to its parent right after its visit
    note_visited(m.sender, m.ids[3]);
    return;
  }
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
  dfs_advance(false);
}

#define RIPSNAV_AGENT_DFS(D)                                 \
  template void Agent<D>::Impl::dfs_start();                 \
  template void Agent<D>::Impl::dfs_visited_broadcast();     \
  template void Agent<D>::Impl::dfs_advance(bool);           \
  template void Agent<D>::Impl::dfs_send(Message&, int, bool); \
  template void Agent<D>::Impl::note_visited(int, int);      \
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
  template void Agent<D>::Impl::echo_check();             \
  template bool Agent<D>::Impl::skip_token() const;       \
  template int Agent<D>::Impl::local_cut() const;        \
  template void Agent<D>::Impl::echo_root_done();
RIPSNAV_AGENT_DFS(2)
RIPSNAV_AGENT_DFS(3)
#undef RIPSNAV_AGENT_DFS

}  // namespace ripsnav
