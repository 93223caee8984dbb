#include "coordination/decentralized/decentralized.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"
#include "coordination/decentralized/reliable_link.hpp"
#include "coordination/mission/step_decision.hpp"
#include "topology/graph.hpp"

namespace ripsnav {

template <int D>
void WorldSensor<D>::check(const Vec<D>& p) const {
  ++queries_;
  if (!within<D>(p, self_, R_)) ++out_of_range_;
}
template <int D>
bool WorldSensor<D>::body_fits(const Vec<D>& p) const {
  check(p);
  return env_.body_fits(p);
}
template <int D>
bool WorldSensor<D>::swept_clear(const Vec<D>& a, const Vec<D>& b) const {
  check(a);
  check(b);
  return env_.swept_clear(a, b);
}
template <int D>
bool WorldSensor<D>::sight_clear(const Vec<D>& a, const Vec<D>& b) const {
  check(a);
  check(b);
  return env_.sight_clear(a, b);
}

namespace {

// Latency bound for the discovery window: the largest latency const/uniform can draw; for exp
// the 1 - 1e-9 quantile (a later HELLO makes its receiver refuse the step: cancelled, safe).
double latency_bound(const Latency& l) {
  switch (l.kind) {
    case LatencyKind::Const: return l.a;
    case LatencyKind::Uniform: return l.b;
    case LatencyKind::Exp: return l.a * 20.7;
  }
  return l.b;
}

// Re-send period of the link layer: a round trip at the latency bound, plus slack (exp: six
// means, not the far quantile, so that a slow copy is simply re-sent).
double retry_ms(const Latency& l) {
  const double one = l.kind == LatencyKind::Exp ? 3.0 * l.a : latency_bound(l);
  return 2.0 * one + 0.05;
}

// HELLO copies so that a link misses all of them with probability <= 1e-9.
int hello_repeats(double loss) {
  if (loss <= 0) return 1;
  if (loss >= 1) return 1;
  return std::max(1, static_cast<int>(std::ceil(std::log(1e-9) / std::log(loss))));
}

class Port final : public AgentNet {
 public:
  Port(ReliableLink& link, SimNetwork& net, int id) : link_(link), net_(net), id_(id) {}
  void send(int to, const Message& m) override { link_.send(id_, to, m); }
  void broadcast(const Message& m) override { link_.broadcast(id_, m); }
  void broadcast_to(const Message& m, std::span<const int> to) override { link_.broadcast_to(id_, m, to); }
  double now() const override { return net_.now(); }
  void call_at(double t, std::function<void()> fn) override { net_.call_at(t, std::move(fn)); }

 private:
  ReliableLink& link_;
  SimNetwork& net_;
  int id_;
};

}  // namespace

template <int D>
struct DecentralizedPlanner<D>::Impl final : public Actuator<D> {
  PlannerDef pdef;
  RobotDef rdef;
  Environment<D>& env;
  DecentralizedDef def;
  const GoalHeuristic<D>* h = nullptr;

  std::unique_ptr<SimNetwork> net;
  std::unique_ptr<ReliableLink> link;
  std::vector<std::unique_ptr<WorldSensor<D>>> sensors;
  std::vector<std::unique_ptr<Port>> ports;
  std::vector<std::unique_ptr<Agent<D>>> agents;
  std::uint64_t epoch = 0;
  std::uint64_t retired_queries = 0, retired_out = 0;

  // This epoch's outcome, as the agents reported it.
  bool decided_ = false;
  int tail_ = -1, examined_ = 0, head_ = -1;
  CandidateKey key_;
  Vec<D> f_ = Vec<D>::Zero();
  std::map<int, Move<D>> committed_;
  std::vector<int> viewers_;
  bool bridge_ = false;
  double done_ms_ = -1;  // simulated time of the push's start or of the fixed point
  double push_sim_ms = 0;

  Impl(const PlannerDef& p, const RobotDef& r, Environment<D>& e, const DecentralizedDef& d)
      : pdef(p), rdef(r), env(e), def(d) {
    def.net.R = pdef.R;
  }

  void commit_move(int robot, std::uint64_t e, const Move<D>& mv) override {
    if (e == epoch) committed_[robot] = mv;
  }
  void start_push(int head, std::uint64_t e) override {
    if (e != epoch) return;
    head_ = head;
    done_ms_ = net->now();
  }
  void decided(std::uint64_t e, int tail, const CandidateKey& key, const Vec<D>& f,
               std::span<const int> viewers, int examined, bool bridge) override {
    if (e != epoch) return;
    bridge_ = bridge;
    viewers_.assign(viewers.begin(), viewers.end());
    decided_ = true;
    tail_ = tail;
    key_ = key;
    f_ = f;
    examined_ = examined;
    if (tail < 0) done_ms_ = net->now();
  }

  // Actuator::sent_all, checked (sent_check): per robot the parts it said and its sent count then.
  std::vector<std::uint8_t> said_;
  std::vector<std::uint64_t> sent_at_;
  void sent_all(int robot, std::uint64_t e, SentPart part) override {
    if (e != epoch) return;
    const auto r = static_cast<std::size_t>(robot);
    said_[r] |= part == SentPart::Decide ? 1 : 2;
    sent_at_[r] = net->counters().robot(robot).sent;
  }
  SentCheck sent_check() const {
    SentCheck c;
    for (int i = 0; i < net->robots(); ++i) {
      const auto r = static_cast<std::size_t>(i);
      if ((said_[r] & 1) == 0) ++c.no_decide;
      if (committed_.count(i) != 0 && (said_[r] & 2) == 0) ++c.no_path;
      c.late += net->counters().robot(i).sent - sent_at_[r];
    }
    return c;
  }

  void build(int n) {
    for (const auto& s : sensors) {
      retired_queries += s->queries();
      retired_out += s->out_of_range();
    }
    agents.clear();
    ports.clear();
    sensors.clear();
    link.reset();
    net = std::make_unique<SimNetwork>(n, def.net);
    ReliableDef rd;
    rd.enabled = def.net.loss > 0 || def.net.dup > 0;  // lossless runs count protocol messages only
    rd.timeout_ms = retry_ms(def.net.latency);
    rd.max_attempts = def.max_attempts;
    link = std::make_unique<ReliableLink>(*net, *net, rd);
    AgentDef ad;
    ad.planner = pdef;
    ad.robot = rdef;
    ad.latency_bound_ms = latency_bound(def.net.latency);
    ad.hello_repeats = hello_repeats(def.net.loss);
    ad.flood_hold_ms = def.flood_hold * ad.latency_bound_ms;
    ad.consensus = def.consensus;
    ad.echo_tree = def.echo_tree;
    ad.token_when_needed = def.token_when_needed;
    for (int i = 0; i < n; ++i) {
      sensors.push_back(std::make_unique<WorldSensor<D>>(env, pdef.R));
      ports.push_back(std::make_unique<Port>(*link, *net, i));
      agents.push_back(std::make_unique<Agent<D>>(i, n, ad, *sensors.back(), *h, *ports.back(), *this));
      Agent<D>* a = agents.back().get();
      // Without the link layer its receive side is a pass-through: skip that hop.
      if (rd.enabled) link->on_receive(i, [a](const Message& m) { a->receive(m); });
      else net->on_receive(i, [a](const Message& m) { a->receive(m); });
    }
  }

  StepPlan<D> plan(std::span<const Vec<D>> pos) {
    RIPSNAV_ASSERT(h != nullptr, "decentralized planner needs a heuristic");
    const int n = static_cast<int>(pos.size());
    if (!net || net->robots() != n) build(n);
    net->set_positions(pos);
    for (int i = 0; i < n; ++i) sensors[static_cast<std::size_t>(i)]->place(pos[static_cast<std::size_t>(i)]);
    ++epoch;
    decided_ = false;
    done_ms_ = -1;
    tail_ = head_ = -1;
    committed_.clear();
    net->reset_counters();
    said_.assign(static_cast<std::size_t>(n), 0);
    sent_at_.assign(static_cast<std::size_t>(n), 0);
    link->cancel_before(epoch);
    for (auto& a : agents) a->begin_epoch(epoch, 0);
    net->run_until_idle();

    StepPlan<D> plan;
    plan.decentralized = true;
    fill_traffic(plan.net, n);
    const double first = net->counters().first_send_ms;
    push_sim_ms = first < 0 || done_ms_ < 0 ? 0.0 : done_ms_ - first;
    fill_components(plan, n);
    plan.candidates_examined = examined_;
    if (!decided_) {
      if (std::getenv("RIPSNAV_DEBUG_DEC"))
        for (const auto& a : agents) std::fprintf(stderr, "%s\n", a->debug_state().c_str());
      plan.status = PlanStatus::Cancelled;
      return plan;
    }
    if (tail_ < 0) {
      plan.status = PlanStatus::FixedPoint;
      return plan;
    }
    if (head_ < 0) {
      plan.status = PlanStatus::Cancelled;
      return plan;
    }
    std::optional<std::vector<Move<D>>> moves = push_chain<D>(committed_, head_, tail_);
    RIPSNAV_ASSERT(moves.has_value(), "the push chain reaches an uncommitted robot");
    RIPSNAV_ASSERT(moves->size() == committed_.size(), "committed robots off the path");
    fill_moved_plan<D>(plan, key_, f_, tail_, viewers_, bridge_, std::move(*moves));
    return plan;
  }

  void fill_traffic(StepTraffic& t, int n) const {
    const NetworkCounters& c = net->counters();
    t.robots = n;
    t.messages = c.total.sent;
    for (std::size_t s = 0; s < c.by_stage.size() && s < t.by_stage.size(); ++s) {
      std::uint64_t sum = 0;
      for (const TrafficCounts& x : c.by_stage[s]) sum += x.sent;
      t.by_stage[s] = sum;
    }
    t.converge_sim_ms = c.first_send_ms < 0 ? 0.0 : c.last_idle_ms - c.first_send_ms;
  }

  // Reporting only: component counts from what the agents found (sensing, motion-clear).
  void fill_components(StepPlan<D>& plan, int n) const {
    std::vector<std::array<int, 2>> comm, sens, motion;
    int fences = 0;
    for (const auto& a : agents) {
      for (const int j : a->communication_neighbours())
        if (j > a->id()) comm.push_back({a->id(), j});
      for (const int j : a->sensing_neighbours())
        if (j > a->id()) sens.push_back({a->id(), j});
      for (const int j : a->motion_neighbours())
        if (j > a->id()) motion.push_back({a->id(), j});
      fences += a->owned_fences();
    }
    std::vector<int> scratch;
    plan.sensing_components = count_components(n, sens, scratch);
    plan.motion_components = count_components(n, motion, scratch);
    plan.comm_components = count_components(n, comm, scratch);
    plan.num_fences = fences;
  }
};

template <int D>
DecentralizedPlanner<D>::DecentralizedPlanner(const PlannerDef& pdef, const RobotDef& rdef,
                                              Environment<D>& env, const DecentralizedDef& def)
    : impl_(std::make_unique<Impl>(pdef, rdef, env, def)) {}
template <int D>
DecentralizedPlanner<D>::~DecentralizedPlanner() = default;
template <int D>
void DecentralizedPlanner<D>::set_heuristic(const GoalHeuristic<D>* h) {
  impl_->h = h;
  for (auto& a : impl_->agents) a->set_heuristic(h);
}
template <int D>
StepPlan<D> DecentralizedPlanner<D>::plan(std::span<const Vec<D>> pos, bool) {
  return impl_->plan(pos);
}
template <int D>
double DecentralizedPlanner<D>::push_sim_ms() const {
  return impl_->push_sim_ms;
}
template <int D>
std::uint64_t DecentralizedPlanner<D>::sensor_queries() const {
  std::uint64_t q = impl_->retired_queries;
  for (const auto& s : impl_->sensors) q += s->queries();
  return q;
}
template <int D>
std::uint64_t DecentralizedPlanner<D>::sensor_out_of_range() const {
  std::uint64_t q = impl_->retired_out;
  for (const auto& s : impl_->sensors) q += s->out_of_range();
  return q;
}
template <int D>
std::string DecentralizedPlanner<D>::agent_debug(int robot) const {
  return impl_->agents[static_cast<std::size_t>(robot)]->debug_state();
}
template <int D>
BatchStats DecentralizedPlanner<D>::batch_stats() const {
  return impl_->agents.empty() ? BatchStats{} : impl_->agents.front()->batch_stats();
}
template <int D>
int DecentralizedPlanner<D>::dropped_candidates() const {
  int d = 0;
  for (const auto& a : impl_->agents) d += a->dropped_candidates();
  return d;
}
template <int D>
auto DecentralizedPlanner<D>::sent_check() const -> SentCheck {
  return impl_->sent_check();
}
template <int D>
const SimNetwork& DecentralizedPlanner<D>::network() const {
  return *impl_->net;
}

template class WorldSensor<2>;
template class WorldSensor<3>;
template class DecentralizedPlanner<2>;
template class DecentralizedPlanner<3>;

}  // namespace ripsnav
