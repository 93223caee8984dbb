// The decentralized runtime as a StepPlanner: one Agent per robot over a SimNetwork (seeded,
// simulated time), each with a LocalSensor that answers from the world only within its range.
// plan() runs one epoch: every agent starts it together, the event loop runs until the network
// is idle, and the push the agents committed (head first) becomes the step's plan. The harness
// reads global state only to simulate (positions for the network's range, the world for
// sensing) and to report (component counts, traffic); no agent can reach it.
#pragma once
#include <memory>
#include <span>
#include <vector>

#include "coordination/decentralized/agent.hpp"
#include "coordination/mission/environment.hpp"
#include "coordination/mission/step_plan.hpp"
#include "coordination/decentralized/sim_network.hpp"

namespace ripsnav {

struct DecentralizedDef {
  SimNetworkDef net;  // latency, loss, dup, seed (R is set from the planner)
  // Link layer (on whenever loss or dup > 0): sends per message before giving up. A message
  // given up stalls its stage; the step ends without a push (PlanStatus::Cancelled).
  int max_attempts = 40;
  // Hop-tree floods coalesce a robot's improvements for this many latency bounds before
  // sending them (0: send each at once). Changes message counts and simulated time only.
  double flood_hold = 1.0;
  Consensus consensus = Consensus::Tree;  // frontier agreement (agent.hpp)
  bool echo_tree = false;                 // the rounds' aggregation tree (AgentDef::echo_tree)
  bool token_when_needed = true;          // AgentDef::token_when_needed
};

// A LocalSensor over the world that also checks every query's range (the test's recording
// proxy reads the counts).
template <int D>
class WorldSensor final : public LocalSensor<D> {
 public:
  WorldSensor(const Environment<D>& env, double R) : env_(env), R_(R) {}
  void place(const Vec<D>& self) { self_ = self; }
  Vec<D> self() const override { return self_; }
  bool body_fits(const Vec<D>& p) const override;
  bool swept_clear(const Vec<D>& a, const Vec<D>& b) const override;
  bool sight_clear(const Vec<D>& a, const Vec<D>& b) const override;
  std::uint64_t queries() const { return queries_; }
  std::uint64_t out_of_range() const { return out_of_range_; }

 private:
  void check(const Vec<D>& p) const;
  const Environment<D>& env_;
  double R_;
  Vec<D> self_ = Vec<D>::Zero();
  mutable std::uint64_t queries_ = 0, out_of_range_ = 0;
};

template <int D>
class DecentralizedPlanner final : public StepPlanner<D> {
 public:
  DecentralizedPlanner(const PlannerDef& pdef, const RobotDef& rdef, Environment<D>& env,
                       const DecentralizedDef& def);
  ~DecentralizedPlanner() override;
  void set_heuristic(const GoalHeuristic<D>* h) override;
  // record is ignored: explain replays a step with the centralized planner.
  StepPlan<D> plan(std::span<const Vec<D>> pos, bool record = false) override;

  // Range checks of every agent's sensor since construction.
  std::uint64_t sensor_queries() const;
  std::uint64_t sensor_out_of_range() const;
  const SimNetwork& network() const;
  std::string agent_debug(int robot) const;
  BatchStats batch_stats() const;  // the last step's root (robot 0)
  // The last step's critical path: simulated ms from its first send to the push's start (the
  // head's READY) or the fixed point; converge_sim_ms also counts messages still in flight.
  double push_sim_ms() const;
  // The last step against Actuator::sent_all, which lets a host report a robot's message counts
  // without asking: robots that never said Decide, robots of the push that never said Path, and
  // messages sent after the robot's last word (0, 0, 0 on a lossless network; the link layer's
  // acknowledgments come later by design).
  struct SentCheck {
    int no_decide = 0, no_path = 0;
    std::uint64_t late = 0;
  };
  SentCheck sent_check() const;
  // The last step: candidates their owners left out of QUERY because they cannot win.
  int dropped_candidates() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ripsnav
