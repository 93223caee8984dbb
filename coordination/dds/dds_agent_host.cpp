#include "coordination/dds/dds_agent_host.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <queue>
#include <stdexcept>

#include "coordination/dds/dds_transport.hpp"
#include "coordination/dds/dds_world_protocol.hpp"
#include "coordination/dds/sense_memory.hpp"
#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"

namespace ripsnav {
namespace {

using Clock = std::chrono::steady_clock;

template <int D>
Vec3 to3(const Vec<D>& p) {
  Vec3 q = Vec3::Zero();
  for (int d = 0; d < D; ++d) q[d] = p[d];
  return q;
}

template <int D>
class Host;

// Messages held back by an injected delay. A message is released at max(its own random due time,
// the previous release on its link), so a link stays in order while links interleave.
class DelayLine {
 public:
  DelayLine(const Latency& l, std::uint64_t seed) : lat_(l), rng_(seed) {}
  void push(std::uint64_t link, int to, const Message& m, double now) {
    double t = now + draw();
    auto [it, fresh] = last_.try_emplace(link, t);
    if (!fresh) it->second = t = std::max(t, it->second);
    q_.push(Item{t, ++seq_, to, m});
  }
  // The next release time, or +inf.
  double next() const { return q_.empty() ? std::numeric_limits<double>::infinity() : q_.top().t; }
  template <class Fn>
  void release(double now, Fn fn) {
    while (!q_.empty() && q_.top().t <= now) {
      const Item it = q_.top();
      q_.pop();
      fn(it.to, it.m);
    }
  }

 private:
  double draw() {
    switch (lat_.kind) {
      case LatencyKind::Const: return lat_.a;
      case LatencyKind::Uniform: return rng_.uniform(lat_.a, lat_.b);
      case LatencyKind::Exp: return -lat_.a * std::log1p(-rng_.uniform());
    }
    return 0.0;
  }
  struct Item {
    double t;
    std::uint64_t seq;
    int to;
    Message m;
    bool operator>(const Item& o) const { return t != o.t ? t > o.t : seq > o.seq; }
  };
  Latency lat_;
  Rng rng_;
  std::uint64_t seq_ = 0;
  std::map<std::uint64_t, double> last_;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> q_;
};

struct QuitRequested {};  // thrown out of a sensing wait when the world sent QUIT

// The robot's obstacle sensing: every query is a request to the world process, answered there.
template <int D>
class RemoteSensor final : public LocalSensor<D> {
 public:
  RemoteSensor(Host<D>& host, int id) : host_(host), id_(id) {}
  Vec<D> self() const override { return self_; }
  bool body_fits(const Vec<D>& p) const override;
  bool swept_clear(const Vec<D>& a, const Vec<D>& b) const override;
  bool sight_clear(const Vec<D>& a, const Vec<D>& b) const override;
  void sense(std::span<const SenseQuery<D>> qs, std::vector<std::uint8_t>& out) const override;
  Vec<D> self_ = Vec<D>::Zero();

 private:
  bool ask(const SenseQuery<D>& q) const;
  Host<D>& host_;
  int id_;
};

template <int D>
class Port final : public AgentNet, public Actuator<D> {
 public:
  Port(Host<D>& host, int id) : host_(host), id_(id) {}
  void send(int to, const Message& m) override;
  void broadcast(const Message& m) override;
  // The DDS topic is reliable (no link layer): a plain broadcast, as ReliableLink when disabled.
  void broadcast_to(const Message& m, std::span<const int>) override { broadcast(m); }
  double now() const override;
  void call_at(double t, std::function<void()> fn) override;
  void commit_move(int robot, std::uint64_t epoch, const Move<D>& mv) override;
  void start_push(int head, std::uint64_t epoch) override;
  void decided(std::uint64_t epoch, int tail, const CandidateKey& key, const Vec<D>& f,
               std::span<const int> viewers, int examined, bool bridge) override;
  void sent_all(int robot, std::uint64_t epoch, SentPart part) override;
  std::array<std::uint64_t, 7> sent{};  // this step's protocol messages, by stage

 private:
  void count(const Message& m) {
    if (m.stage < sent.size()) ++sent[m.stage];
  }
  Host<D>& host_;
  int id_;
};

template <int D>
struct Robot {
  int id = -1;
  std::uint64_t epoch = 0;  // the step it runs (0: none yet)
  std::uint64_t reported = 0;  // the last step whose neighbour lists it sent (with its first REPORT)
  std::uint64_t refused = 0;   // the last step it told the world it refused
  std::unique_ptr<RemoteSensor<D>> sensor;
  std::unique_ptr<Port<D>> port;
  std::unique_ptr<Agent<D>> agent;
  std::vector<std::uint64_t> heard;  // [sender] the last step a message of it was delivered here
  SenseMemory<D> memory;  // its own sensing answers (static obstacles): batches it need not ask
};

template <int D>
class Host {
 public:
  Host(const AgentHostDef& def, const GoalHeuristic<D>& h, const GoalHeuristicFn<D>& heuristic_for)
      : def_(def), heuristic_for_(heuristic_for) {
    RIPSNAV_ASSERT(!def.robots.empty(), "an agent process hosts at least one robot");
    RIPSNAV_ASSERT(def.process_index >= 0 && def.process_index < def.processes,
                   "process index outside the team's processes");
    world_id_ = def.team;
    DdsDef team;
    team.domain_id = def.domain_id;
    team.local_robots = def.robots;
    team.robots = def.team;
    team.max_participants = ddsrun::participants_for(def.processes);
    team.config_file = def.config_file;
    team.partition = def.partition;
    // Range is decided here (deliver()), from the poses of the message's step.
    team_ = std::make_unique<DdsTransport>(team);
    DdsDef w = team;
    w.robots = def.team + 1;
    w.partition = ddsrun::world_partition(def.partition);
    world_ = std::make_unique<DdsTransport>(w);
    local_.assign(static_cast<std::size_t>(def.team), -1);
    for (std::size_t k = 0; k < def.robots.size(); ++k) {
      const int id = def.robots[k];
      local_[static_cast<std::size_t>(id)] = static_cast<int>(k);
      Robot<D> r;
      r.id = id;
      r.sensor = std::make_unique<RemoteSensor<D>>(*this, id);
      r.port = std::make_unique<Port<D>>(*this, id);
      r.agent = std::make_unique<Agent<D>>(id, def.team, def.agent, *r.sensor, h, *r.port, *r.port);
      r.heard.assign(static_cast<std::size_t>(def.team), 0);
      robots_.push_back(std::move(r));
    }
    if (def.inject_delay) {
      team_delay_ = std::make_unique<DelayLine>(*def.inject_delay, Rng::mix(def.delay_seed, 2 * def.process_index));
      world_delay_ = std::make_unique<DelayLine>(*def.inject_delay, Rng::mix(def.delay_seed, 2 * def.process_index + 1));
    }
    const auto link = [this](int from, int to) {
      return static_cast<std::uint64_t>(from) * static_cast<std::uint64_t>(def_.team + 1) +
             static_cast<std::uint64_t>(to);
    };
    for (const int id : def.robots) {
      team_->on_receive(id, [this, id, link](const Message& m) {
        if (team_delay_) team_delay_->push(link(m.sender, id), id, m, team_->now());
        else on_team(id, m);
      });
      // Sensing answers are not delayed: a query blocks its robot (delaying it only slows).
      world_->on_receive(id, [this, id, link](const Message& m) {
        if (world_delay_ && m.ids[5] != ddsrun::kAnswer) world_delay_->push(link(m.sender, id), id, m, team_->now());
        else world_inbox_.push_back(m);
      });
    }
  }

  // Hands over the messages whose injected delay has passed.
  void release_delayed() {
    const double now = team_->now();
    if (team_delay_) team_delay_->release(now, [this](int to, const Message& m) { on_team(to, m); });
    if (world_delay_) world_delay_->release(now, [this](int, const Message& m) { world_inbox_.push_back(m); });
  }

  HostExit run() {
    // Every agent process and the world: both topics matched both ways before anyone sends.
    if (team_->wait_for_transports(def_.processes, def_.start_timeout_ms) != WaitStatus::Ready ||
        world_->wait_for_transports(def_.processes + 1, def_.start_timeout_ms) != WaitStatus::Ready)
      throw std::runtime_error("the other processes of the team did not appear within " +
                               std::to_string(static_cast<int>(def_.start_timeout_ms / 1000)) + " s");
    Message ready = world_msg(ddsrun::kReady, 0);
    ready.ids[0] = def_.process_index;
    world_->send(def_.robots.front(), world_id_, ready);
    last_world_ = Clock::now();
    for (;;) {
      if (def_.stop && def_.stop()) return HostExit::Stopped;
      // Take what has arrived before firing due timers: a HELLO that arrived before the end of
      // a discovery window must be seen before that window's timer.
      team_->poll(0);
      world_->poll(0);
      release_delayed();
      if (!world_inbox_.empty()) last_world_ = Clock::now();
      if (handle_world()) return HostExit::Quit;
      retry_waiting();
      fire_timers(team_->now());
      fire_held();
      report_refusals();
      if (Clock::now() - last_world_ > std::chrono::duration<double, std::milli>(def_.world_timeout_ms))
        throw std::runtime_error("no message from the world process for " +
                                 std::to_string(static_cast<int>(def_.world_timeout_ms / 1000)) + " s");
      double next = team_->now() + 1.0;
      if (!timers_.empty()) next = std::min(next, timers_.top().t);
      if (team_delay_) next = std::min({next, team_delay_->next(), world_delay_->next()});
      // A held window waits for deliveries and poses (team samples) and for START (world).
      if (!held_.empty()) next = std::min(next, team_->now() + 0.2);
      const double wait = std::clamp(next - team_->now(), 0.0, 1.0);
      if (wait > 0) team_->poll(wait);
    }
  }

  // ---- used by RemoteSensor and Port
  // One sensing batch: its QUERY parts, then one wait for its ANSWER chunks.
  void query(int robot, std::span<const SenseQuery<D>> qs, std::vector<std::uint8_t>& out) {
    SenseMemory<D>& memory = robot_of(robot).memory;
    if (memory.recall(qs, out)) {
      ++prof_.recalled;
      return;
    }
    const auto t0 = Clock::now();
    ++prof_.queries;
    struct Done {  // the round trip, however query() leaves
      Profile& p;
      Clock::time_point t0;
      ~Done() { p.sense_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
    } done{prof_, t0};
    const std::int32_t seq = ++query_seq_;
    const int per = ddsrun::queries_per_part(D);
    for (std::size_t at = 0; at < qs.size(); at += static_cast<std::size_t>(per)) {
      Message q = world_msg(ddsrun::kQuery, robot_of(robot).epoch);
      q.ids[1] = seq;
      q.ids[4] = static_cast<std::int32_t>(qs.size());
      const int cnt = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(per), qs.size() - at));
      q.ids[3] = cnt;
      for (int j = 0; j < cnt; ++j) {
        const SenseQuery<D>& s = qs[at + static_cast<std::size_t>(j)];
        const std::int32_t kind = s.kind == SenseKind::BodyFits     ? ddsrun::kBodyFits
                                  : s.kind == SenseKind::SweptClear ? ddsrun::kSweptClear
                                                                    : ddsrun::kSightClear;
        q.ids[j == 0 ? 0 : 2] = kind | (s.if_prev ? ddsrun::kIfPrev : 0);
        const Vec<D>& b = s.kind == SenseKind::BodyFits ? s.a : s.b;
        for (int d = 0; d < D; ++d) {
          q.values[static_cast<std::size_t>(2 * D * j + d)] = s.a[d];
          q.values[static_cast<std::size_t>(2 * D * j + D + d)] = b[d];
        }
      }
      world_->send(robot, world_id_, q);  // inside the round trip's time
    }
    out.assign(qs.size(), 0);
    std::size_t got = 0;
    const auto deadline = Clock::now() + std::chrono::duration<double, std::milli>(def_.query_timeout_ms);
    for (;;) {
      // Other world messages (a START, END, QUIT) stay queued for the main loop, in order.
      for (auto it = world_inbox_.begin(); it != world_inbox_.end();) {
        if (it->ids[5] != ddsrun::kAnswer || it->ids[1] != seq || it->receiver != robot) {
          ++it;
          continue;
        }
        const std::size_t base = static_cast<std::size_t>(it->ids[2]) * ddsrun::kAnswersPerChunk;
        for (int i = 0; i < it->ids[3] && base + static_cast<std::size_t>(i) < out.size(); ++i) {
          const auto word = static_cast<std::uint64_t>(it->values[static_cast<std::size_t>(i / 32)]);
          out[base + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>((word >> (i % 32)) & 1);
        }
        got += static_cast<std::size_t>(it->ids[3]);
        it = world_inbox_.erase(it);
      }
      if (got >= qs.size()) {
        memory.remember(qs, out);
        return;
      }
      if (def_.stop && def_.stop()) throw std::runtime_error("stopped while sensing");
      // World messages only: a team message would reach an Agent in the middle of its query.
      if (world_delay_)
        world_delay_->release(team_->now(), [this](int, const Message& m) { world_inbox_.push_back(m); });
      // The world ended the mission while this robot waited (e.g. it cancelled the step).
      for (const Message& m : world_inbox_)
        if (m.ids[5] == ddsrun::kQuit) throw QuitRequested{};
      if (Clock::now() >= deadline)
        throw std::runtime_error("the world process did not answer a sensing query within " +
                                 std::to_string(static_cast<int>(def_.query_timeout_ms / 1000)) + " s");
      world_->poll(1.0);
    }
  }
  void send_team(int from, int to, const Message& m) { timed(prof_.write_ms, [&] { team_->send(from, to, m); }); }
  void broadcast_team(int from, const Message& m) { timed(prof_.write_ms, [&] { team_->broadcast(from, m); }); }
  void to_world(int from, const Message& m) { timed(prof_.write_ms, [&] { world_->send(from, world_id_, m); }); }
  double now() const { return team_->now(); }
  void call_at(int robot, double t, std::function<void()> fn) {
    timers_.push(Timer{t, ++timer_seq_, robot, robot_of(robot).epoch, std::move(fn)});
  }
  static Message world_msg(ddsrun::Kind k, std::uint64_t epoch) {
    Message m;
    m.stage = ddsrun::kWorldStage;
    m.epoch = epoch;
    m.ids[5] = k;
    return m;
  }

 private:
  struct Timer {
    double t;
    std::uint64_t seq;
    int robot;
    std::uint64_t epoch;  // the robot's step when it was set
    std::function<void()> fn;
    bool operator>(const Timer& o) const { return t != o.t ? t > o.t : seq > o.seq; }
  };

  Robot<D>& robot_of(int id) {
    const int k = local_[static_cast<std::size_t>(id)];
    RIPSNAV_ASSERT(k >= 0, "robot not hosted by this process");
    return robots_[static_cast<std::size_t>(k)];
  }

  // Decides whether m (to local robot `to`) can be delivered now: true when handled (delivered
  // or dropped), false when it must wait.
  bool deliver(int to, const Message& m) {
    Robot<D>& r = robot_of(to);
    if (m.epoch < r.epoch) return true;  // an earlier step's: the Agent ignores it anyway
    if (m.epoch > r.epoch) return false;  // r has not started that step yet
    const auto se = team_->state_epoch(m.sender);
    if (!se || *se < m.epoch) return false;  // the sender's pose of that step is on its way
    if (*se > m.epoch) return true;          // the sender is already in a later step
    if (!within<3>(*team_->state(m.sender), *team_->state(to), def_.agent.planner.R)) return true;
    r.heard[static_cast<std::size_t>(m.sender)] = m.epoch;
    in_agent([&] { r.agent->receive(m); });
    return true;
  }

  // A link stays in order: behind a waiting message of the same sender to the same robot (its
  // HELLO waiting for the pose, say), a later one (its FLAGS) waits too.
  void on_team(int to, const Message& m) {
    for (const auto& [t, w] : waiting_)
      if (t == to && w.sender == m.sender) {
        waiting_.push_back({to, m});
        return;
      }
    if (!deliver(to, m)) waiting_.push_back({to, m});
  }

  void retry_waiting() {
    if (waiting_.empty()) return;
    std::vector<std::pair<int, Message>> again;
    again.swap(waiting_);
    // In arrival order; deliveries may add new waiting messages (they go behind).
    std::vector<std::pair<int, Message>> keep;
    for (auto& [to, m] : again)
      if (!deliver(to, m)) keep.push_back({to, m});
    keep.insert(keep.end(), waiting_.begin(), waiting_.end());
    waiting_.swap(keep);
  }

  // A poisoned Agent never reports up, so its step cannot decide: tell the world, which cancels
  // the step now instead of at its timeout (the outcome, Cancelled, is the same).
  void report_refusals() {
    for (Robot<D>& r : robots_) {
      if (r.epoch == 0 || r.refused == r.epoch || !r.agent->poisoned()) continue;
      r.refused = r.epoch;
      world_->send(r.id, world_id_, world_msg(ddsrun::kRefused, r.epoch));
    }
  }

  // Has every robot within R of `t.robot` in its step been heard (its HELLO delivered)? Known
  // once every robot's pose of the step has arrived. A robot already in a later step means this
  // step is over (the Agent ignores the timer then).
  bool discovery_complete(const Timer& t) {
    Robot<D>& r = robot_of(t.robot);
    if (r.epoch != t.epoch) return true;
    const Vec3 self = *team_->state(r.id);
    for (int s = 0; s < def_.team; ++s) {
      if (s == r.id) continue;
      const auto se = team_->state_epoch(s);
      if (!se || *se < t.epoch) return false;
      if (*se > t.epoch) return true;
      if (r.heard[static_cast<std::size_t>(s)] != t.epoch &&
          within<3>(*team_->state(s), self, def_.agent.planner.R))
        return false;
    }
    return true;
  }

  void fire_timers(double now) {
    while (!timers_.empty() && timers_.top().t <= now) {
      Timer t = timers_.top();
      timers_.pop();
      if (def_.wait_for_hellos && !discovery_complete(t)) held_.push_back(std::move(t));
      else in_agent(t.fn);
    }
  }

  // Held discovery windows whose HELLOs are now all in, in the order they were set.
  void fire_held() {
    for (std::size_t i = 0; i < held_.size();) {
      if (!discovery_complete(held_[i])) {
        ++i;
        continue;
      }
      auto fn = std::move(held_[i].fn);
      held_.erase(held_.begin() + static_cast<std::ptrdiff_t>(i));
      in_agent(fn);
      i = 0;  // fn may have changed what the others wait for
    }
  }

  // Returns true on QUIT.
  bool handle_world() {
    while (!world_inbox_.empty()) {
      const Message m = world_inbox_.front();
      world_inbox_.pop_front();
      if (m.sender != world_id_) continue;
      switch (m.ids[5]) {
        case ddsrun::kStart: start(m); break;
        case ddsrun::kQuit: return true;
        case ddsrun::kGoal: set_goal(m); break;
        default: break;  // a late ANSWER
      }
    }
    return false;
  }

  // A goal event: every robot of this process gets the new goal's heuristic before its next step
  // (the world sends GOAL before that step's START, on the same ordered link).
  void set_goal(const Message& m) {
    RIPSNAV_ASSERT(static_cast<bool>(heuristic_for_), "a GOAL needs heuristic_for");
    Vec<D> g;
    for (int d = 0; d < D; ++d) g[d] = m.values[static_cast<std::size_t>(d)];
    if (goal_set_ && g == goal_) return;  // one GOAL per robot of this process arrives
    goal_set_ = true;
    goal_ = g;
    auto h = heuristic_for_(g);
    for (Robot<D>& r : robots_) r.agent->set_heuristic(h.get());
    h_ = std::move(h);
  }

  void start(const Message& m) {
    Robot<D>& r = robot_of(m.receiver);
    if (m.epoch <= r.epoch) return;
    if (std::getenv("RIPSNAV_DEBUG_DEC") != nullptr && r.epoch > 0)
      std::fprintf(stderr, "epoch %llu: %s\n", static_cast<unsigned long long>(r.epoch),
                   r.agent->debug_state().c_str());
    Vec<D> p;
    for (int d = 0; d < D; ++d) p[d] = m.values[static_cast<std::size_t>(d)];
    if (m.epoch > prof_epoch_) {
      if (prof_.steps == 0) prof_.first_start = Clock::now();
      prof_epoch_ = m.epoch;
      ++prof_.steps;
    }
    r.epoch = m.epoch;
    r.sensor->self_ = p;
    r.port->sent.fill(0);
    // The pose first: peers deliver this robot's messages of the step only once they have it.
    team_->publish_state(r.id, to3<D>(p), m.epoch);
    in_agent([&] { r.agent->begin_epoch(m.epoch, m.ids[0]); });
    retry_waiting();
  }

  // The robot has sent all that `part` makes it send in its step (Actuator::sent_all): its counts
  // so far, and with its first report the neighbour lists. The world needs no END round trip.
 public:
  void report(int robot, std::uint64_t epoch, SentPart part) {
    Robot<D>& r = robot_of(robot);
    if (r.epoch != epoch) return;
    if (r.reported != epoch) {
      r.reported = epoch;
      const std::span<const int> lists[3] = {r.agent->communication_neighbours(),
                                             r.agent->sensing_neighbours(),
                                             r.agent->motion_neighbours()};
      // One entry per neighbour: id * 8 + the lists it is on (bit l); few messages on the path's
      // critical stretch, where these reports are written.
      nbr_entries_.clear();
      for (int l = 0; l < 3; ++l)
        for (const int j : lists[l]) nbr_entries_.push_back({j, 1 << l});
      std::sort(nbr_entries_.begin(), nbr_entries_.end());
      std::size_t out = 0;
      for (std::size_t i = 0; i < nbr_entries_.size(); ++i) {
        if (out > 0 && nbr_entries_[out - 1].first == nbr_entries_[i].first) nbr_entries_[out - 1].second |= nbr_entries_[i].second;
        else nbr_entries_[out++] = nbr_entries_[i];
      }
      nbr_entries_.resize(out);
      for (std::size_t at = 0; at < nbr_entries_.size(); at += ddsrun::kNbrsPerMessage) {
        Message nm = world_msg(ddsrun::kNbrs, epoch);
        const std::size_t cnt = std::min<std::size_t>(ddsrun::kNbrsPerMessage, nbr_entries_.size() - at);
        for (std::size_t i = 0; i < cnt; ++i) {
          const auto [j, lists_of] = nbr_entries_[at + i];
          ddsrun::put_nbr(nm, static_cast<int>(i), j, lists_of);
        }
        ddsrun::put_nbr_count(nm, static_cast<int>(cnt));
        to_world(r.id, nm);
      }
    }
    Message rep = world_msg(ddsrun::kReport, epoch);
    rep.ids[0] = r.agent->owned_fences();
    rep.ids[1] = part == SentPart::Decide ? ddsrun::kReportDecide : ddsrun::kReportPath;
    for (std::size_t s = 0; s < 7; ++s) rep.values[s] = static_cast<double>(r.port->sent[s]);
    to_world(r.id, rep);
  }
 private:

  // Where this process's wall time goes (printed at exit): inside the Agents (their own work),
  // sensing round trips to the world, DDS writes; the rest is taking samples and waiting.
  struct Profile {
    double agent_ms = 0, sense_ms = 0, write_ms = 0;
    std::uint64_t queries = 0;
    std::uint64_t recalled = 0;  // batches answered from the robot's memory, no round trip
    std::uint64_t steps = 0;
    Clock::time_point first_start;
  };
  template <class F>
  static void timed(double& acc, F&& f) {
    const auto t0 = Clock::now();
    f();
    acc += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  }
  // An Agent call, less the sensing and writes it made.
  template <class F>
  void in_agent(F&& f) {
    const double nested = prof_.sense_ms + prof_.write_ms;
    const auto t0 = Clock::now();
    f();
    prof_.agent_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count() -
                      (prof_.sense_ms + prof_.write_ms - nested);
  }
 public:
  void print_profile() const {
    if (prof_.steps == 0) return;
    const double total = std::chrono::duration<double, std::milli>(Clock::now() - prof_.first_start).count();
    const double rest = total - prof_.agent_ms - prof_.sense_ms - prof_.write_ms;
    std::fprintf(stderr,
                 "profile: %llu steps, %.1f ms since the first START: agents %.1f ms, sensing %.1f ms "
                 "(%llu round trips, %llu batches from memory), DDS writes %.1f ms, taking and waiting %.1f ms\n",
                 static_cast<unsigned long long>(prof_.steps), total, prof_.agent_ms, prof_.sense_ms,
                 static_cast<unsigned long long>(prof_.queries), static_cast<unsigned long long>(prof_.recalled),
                 prof_.write_ms, rest);
  }
 private:
  Profile prof_;
  std::uint64_t prof_epoch_ = 0;
  AgentHostDef def_;
  GoalHeuristicFn<D> heuristic_for_;
  std::unique_ptr<GoalHeuristic<D>> h_;  // the moved goal's
  bool goal_set_ = false;
  Vec<D> goal_ = Vec<D>::Zero();
  std::unique_ptr<DelayLine> team_delay_, world_delay_;
  std::vector<Timer> held_;  // discovery windows past their time, waiting for HELLOs
  int world_id_ = -1;
  std::unique_ptr<DdsTransport> team_, world_;
  std::vector<int> local_;  // [robot] index into robots_, or -1
  std::vector<Robot<D>> robots_;
  std::vector<std::pair<int, int>> nbr_entries_;  // report(): (neighbour, its lists)
  std::deque<Message> world_inbox_;
  std::vector<std::pair<int, Message>> waiting_;
  std::priority_queue<Timer, std::vector<Timer>, std::greater<Timer>> timers_;
  std::uint64_t timer_seq_ = 0;
  std::int32_t query_seq_ = 0;
  Clock::time_point last_world_;
};

template <int D>
void RemoteSensor<D>::sense(std::span<const SenseQuery<D>> qs, std::vector<std::uint8_t>& out) const {
  host_.query(id_, qs, out);
}
template <int D>
bool RemoteSensor<D>::body_fits(const Vec<D>& p) const {
  return ask(SenseQuery<D>{SenseKind::BodyFits, p, p, false});
}
template <int D>
bool RemoteSensor<D>::swept_clear(const Vec<D>& a, const Vec<D>& b) const {
  return ask(SenseQuery<D>{SenseKind::SweptClear, a, b, false});
}
template <int D>
bool RemoteSensor<D>::sight_clear(const Vec<D>& a, const Vec<D>& b) const {
  return ask(SenseQuery<D>{SenseKind::SightClear, a, b, false});
}
template <int D>
bool RemoteSensor<D>::ask(const SenseQuery<D>& q) const {
  std::vector<std::uint8_t> out;
  host_.query(id_, std::span<const SenseQuery<D>>(&q, 1), out);
  return out[0] != 0;
}

template <int D>
void Port<D>::send(int to, const Message& m) {
  count(m);
  host_.send_team(id_, to, m);
}
template <int D>
void Port<D>::broadcast(const Message& m) {
  count(m);
  host_.broadcast_team(id_, m);
}
template <int D>
double Port<D>::now() const {
  return host_.now();
}
template <int D>
void Port<D>::call_at(double t, std::function<void()> fn) {
  host_.call_at(id_, t, std::move(fn));
}
template <int D>
void Port<D>::commit_move(int robot, std::uint64_t epoch, const Move<D>& mv) {
  RIPSNAV_ASSERT(robot == id_, "an agent reports only its own move");
  Message m = Host<D>::world_msg(ddsrun::kCommit, epoch);
  for (int d = 0; d < D; ++d) {
    m.values[static_cast<std::size_t>(d)] = mv.from[d];
    m.values[static_cast<std::size_t>(3 + d)] = mv.to[d];
  }
  host_.to_world(id_, m);
}
template <int D>
void Port<D>::sent_all(int robot, std::uint64_t epoch, SentPart part) {
  RIPSNAV_ASSERT(robot == id_, "an agent reports only its own traffic");
  host_.report(id_, epoch, part);
}
template <int D>
void Port<D>::start_push(int head, std::uint64_t epoch) {
  RIPSNAV_ASSERT(head == id_, "only the head starts the push");
  host_.to_world(id_, Host<D>::world_msg(ddsrun::kPush, epoch));
}
template <int D>
void Port<D>::decided(std::uint64_t epoch, int tail, const CandidateKey& key, const Vec<D>& f,
                      std::span<const int> viewers, int examined, bool bridge) {
  for (std::size_t at = 0; at < viewers.size(); at += Message::kSlots) {
    Message v = Host<D>::world_msg(ddsrun::kViewers, epoch);
    const std::size_t cnt = std::min(Message::kSlots, viewers.size() - at);
    v.ids[0] = static_cast<std::int32_t>(at / Message::kSlots);
    v.ids[1] = static_cast<std::int32_t>(cnt);
    for (std::size_t i = 0; i < cnt; ++i) v.values[i] = viewers[at + i];
    host_.to_world(id_, v);
  }
  Message m = Host<D>::world_msg(ddsrun::kDecided, epoch);
  m.ids[0] = tail;
  m.ids[1] = key.kind;
  for (int i = 0; i < 3; ++i) m.ids[static_cast<std::size_t>(2 + i)] = key.simplex[static_cast<std::size_t>(i)];
  m.values[0] = key.key;
  for (int d = 0; d < D; ++d) m.values[static_cast<std::size_t>(1 + d)] = f[d];
  m.values[4] = examined;
  m.values[5] = key.sample;
  m.values[6] = key.side;
  m.values[7] = static_cast<double>(viewers.size());
  m.ids[6] = bridge ? 1 : 0;  // no link layer on DDS: ids[6] is free here
  host_.to_world(id_, m);
}

}  // namespace

template <int D>
HostExit run_agent_host(const AgentHostDef& def, const GoalHeuristic<D>& h,
                        const GoalHeuristicFn<D>& heuristic_for) {
  Host<D> host(def, h, heuristic_for);
  HostExit e = HostExit::Quit;
  try {
    e = host.run();
  } catch (const QuitRequested&) {
  }
  host.print_profile();
  return e;
}

template HostExit run_agent_host<2>(const AgentHostDef&, const GoalHeuristic<2>&,
                                    const GoalHeuristicFn<2>&);
template HostExit run_agent_host<3>(const AgentHostDef&, const GoalHeuristic<3>&,
                                    const GoalHeuristicFn<3>&);

}  // namespace ripsnav
