// One robot: construction, the start of an epoch, the dispatch of messages to the stages
// (agent_<stage>.cpp) and the public Agent<D> methods. Nothing is decided here: a message goes to
// its stage's handler once its epoch is current, and every message but HELLO and FLAGS waits
// until the robot's own discovery (stage 1) is complete.
#include "coordination/decentralized/agent.hpp"

#include <string>

#include "coordination/decentralized/agent_impl.hpp"
#include "geometry/assert.hpp"

namespace ripsnav {

using namespace agent_detail;

const char* to_string(Stage s) {
  switch (s) {
    case Stage::Discover: return "discover";
    case Stage::Tree: return "tree";
    case Stage::Frontier: return "frontier";
    case Stage::Tail: return "tail";
    case Stage::Path: return "path";
    case Stage::Degenerate: return "degenerate";
  }
  return "?";
}

template <int D>
Agent<D>::Impl::Impl(int id_, int n_, const AgentDef& d, const LocalSensor<D>& s,
                     const GoalHeuristic<D>& h_, AgentNet& net_, Actuator<D>& a)
    : id(id_), n(n_), def(d), sensor(s), h(&h_), net(net_), act(a) {
  RIPSNAV_ASSERT(n_ >= 1 && n_ <= (1 << 26), "team size outside 1..2^26 (FLAGS packs two ids per double)");
}

// Every stage's per-epoch state starts over; the memos (stage 1's, the fences') persist.
template <int D>
void Agent<D>::Impl::begin(std::uint64_t e, int roster_min) {
  epoch = e;
  root = roster_min;
  poisoned = false;
  view.flags_sent = false;
  pos = sensor.self();
  hv = h->value(pos);
  view.nbrs.clear();
  view.nbrs_complete = 0;
  view.flags_ready = false;
  view.comm_ids.clear();
  view.sens.clear();
  view.graph_nbrs[0].clear();
  view.graph_nbrs[1].clear();
  view.deferred.clear();
  cands.owned_fences = 0;
  cands.dropped = 0;
  dfs.disc = -1;
  dfs.low = 0;
  dfs.parent = -1;
  dfs.counter = 0;
  dfs.sens_disc.clear();
  dfs.sens_child.clear();
  dfs.children.clear();
  atree = AggTree{};
  dfs.next_try = 0;
  dfs.trying = -1;
  dfs.is_cut = false;
  std::fill(std::begin(dfs.agg), std::end(dfs.agg), 0.0);
  dfs.max_h = std::numeric_limits<double>::lowest();
  rnd.round = -1;
  early_ups.clear();
  for (int k = 0; k < 4; ++k) {
    cands.owned[k].clear();
    cands.built[k] = false;
  }
  cur = Current{};
  batch = Batch{};
  query.list.clear();
  for (Bfs& b : bfs) b = Bfs{};
  for (Tree& t : tail.tree) t = Tree{};
  for (auto& pp : tail.pending_parent) pp.clear();
  cons.now = Cons{};
  cons.early.clear();
  bridge.active = false;
  bridge.mlabel = -1;
  rnd.down_parts.clear();
  rnd.kind = 0;
  rnd.started = false;
  rnd.up_sent = false;
  rnd.own_ready = false;
  ctl.ki = ctl.searched = ctl.examined = 0;
  ctl.cap = def.planner.max_candidates;
  ctl.cap_hit = ctl.retried = ctl.passage = ctl.in_passage = false;
  ctl.k = 1;  // ctl.hint stays: last epoch's
  ctl.next = 0;
  ctl.stats = BatchStats{};
  ctl.has_last = false;
  if (id == root) ctl.incapable.assign(static_cast<std::size_t>(n), std::numeric_limits<double>::infinity());
  ctl.notice = false;
  my_incapable = std::numeric_limits<double>::infinity();
  path.child = -1;
  sent = Sent{};
  discover_start();
}

template <int D>
void Agent<D>::Impl::receive(const Message& m) {
  if (m.epoch != epoch || poisoned) return;
  const int t = m.ids[5];
  if (t == kHello) {
    on_hello(m);
    return;
  }
  if (t == kFlags) {
    on_flags(m);
    return;
  }
  if (!view.flags_ready) {
    view.deferred.push_back(m);
    return;
  }
  switch (t) {
    case kVisited: on_visited(m); break;
    case kToken: on_token(m); break;
    case kBounce: on_bounce(m); break;
    case kReturn: on_return(m); break;
    case kJoin: on_join(m); break;
    case kEcho: on_echo(m); break;
    case kDown:
      if (m.sender != atree.parent) return;
      on_down(m);
      break;
    case kUp: on_up(m); break;
    case kDepth: on_depth(m); break;
    case kDsAck: on_dsack(m); break;
    case kParent: on_parent(m); break;
    case kPathOk: on_pathok(m); break;
    case kPrepare: on_prepare(m); break;
    case kCommit: on_commit(m); break;
    case kReady: on_ready(m); break;
    case kCons: on_cons(m); break;
    case kConsAck: on_cons_ack(m); break;
    default: break;
  }
}

template <int D>
Agent<D>::Agent(int id, int team_size, const AgentDef& def, const LocalSensor<D>& sensor,
                const GoalHeuristic<D>& h, AgentNet& net, Actuator<D>& act)
    : impl_(std::make_unique<Impl>(id, team_size, def, sensor, h, net, act)) {}
template <int D>
Agent<D>::~Agent() = default;
template <int D>
void Agent<D>::begin_epoch(std::uint64_t e, int roster_min) {
  impl_->begin(e, roster_min);
}
template <int D>
void Agent<D>::receive(const Message& m) {
  impl_->receive(m);
}
template <int D>
void Agent<D>::set_heuristic(const GoalHeuristic<D>* h) {
  impl_->h = h;
  ++impl_->cands.h_gen;  // fence keys change with the heuristic
}
template <int D>
int Agent<D>::id() const {
  return impl_->id;
}
template <int D>
std::string Agent<D>::debug_state() const {
  const Impl& m = *impl_;
  return "id " + std::to_string(m.id) + " flags_ready " + std::to_string(m.view.flags_ready) +
         " disc " + std::to_string(m.dfs.disc) + " round " + std::to_string(m.rnd.round) + " kind " +
         std::to_string(m.rnd.kind) + " own_ready " + std::to_string(m.rnd.own_ready) +
         " ups_pending " + std::to_string(m.rnd.ups_pending) + " up_sent " + std::to_string(m.rnd.up_sent) +
         " poisoned " + std::to_string(m.poisoned) + " nbrs " + std::to_string(m.view.nbrs.size()) +
         " cut " + std::to_string(m.dfs.is_cut) + " depth m/p " + std::to_string(m.bfs[0].depth) + "/" +
         std::to_string(m.bfs[1].depth) + " tree m children " + std::to_string(m.tail.tree[0].children) +
         " leaf_known " + std::to_string(m.tail.tree[0].leaf_known) + " pathok " +
         std::to_string(m.tail.tree[0].path_ok.value_or(-1)) + " parent " + std::to_string(m.tail.tree[0].parent) +
         " | p children " + std::to_string(m.tail.tree[1].children) + " pathok " +
         std::to_string(m.tail.tree[1].path_ok.value_or(-1)) + " parent " + std::to_string(m.tail.tree[1].parent);
}
template <int D>
bool Agent<D>::poisoned() const {
  return impl_->poisoned;
}
template <int D>
std::span<const int> Agent<D>::communication_neighbours() const {
  return impl_->view.comm_ids;
}
template <int D>
std::span<const int> Agent<D>::sensing_neighbours() const {
  return impl_->view.sens;
}
template <int D>
std::span<const int> Agent<D>::motion_neighbours() const {
  return impl_->view.graph_nbrs[kMotion];
}
template <int D>
int Agent<D>::owned_fences() const {
  return impl_->cands.owned_fences;
}
template <int D>
int Agent<D>::dropped_candidates() const {
  return impl_->cands.dropped;
}

template <int D>
BatchStats Agent<D>::batch_stats() const {
  return impl_->ctl.stats;
}

// Also instantiates the Impl members defined above (the stage files instantiate their own).
template class Agent<2>;
template class Agent<3>;

}  // namespace ripsnav
