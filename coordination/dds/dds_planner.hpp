// The world side of the DDS mode: a StepPlanner whose agents run in other processes. It owns
// no Agent and no planner; per step it sends each robot its position (START), answers the
// agents' sensing queries from the Environment (the world, with the failed bodies of the team),
// collects the Actuator reports (COMMIT, PUSH, DECIDED) and assembles the push head first
// exactly like DecentralizedPlanner. Protocol: dds_world_protocol.hpp.
//
// No decision within step_timeout_ms, or abort() true while waiting (a child died, SIGINT):
// PlanStatus::Cancelled, nobody moves.
#pragma once
#include <array>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "coordination/mission/environment.hpp"
#include "coordination/mission/step_plan.hpp"

namespace ripsnav {

struct DdsRunDef {
  int domain_id = 0;
  std::string partition = "ripsnav";  // the team's; the world channel adds ".world"
  std::string config_file;            // empty: the built-in loopback config
  int processes = 1;                  // agent processes
  double start_timeout_ms = 30000;    // agents matched and READY
  double step_timeout_ms = 20000;     // one step's decision and reports
  std::array<double, 3> goal{};       // the goal the agents start with (the scenario's)
  // Polled while waiting; true stops the wait (the step is cancelled, or startup throws).
  std::function<bool()> abort;
  // Called once, before startup, with the team's size: starts the agent processes of this
  // planner's team and may set `processes` and `partition` (a team change starts a new team).
  std::function<void(int robots, DdsRunDef& def)> launch;
};

// The agents' processes did not come up (or died) before the first step.
struct DdsStartError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

template <int D>
class DdsPlanner final : public StepPlanner<D> {
 public:
  DdsPlanner(const PlannerDef& pdef, const RobotDef& rdef, Environment<D>& env,
             const DdsRunDef& def);
  ~DdsPlanner() override;  // sends QUIT to the agents
  // The agents build their own heuristic from the scenario; a new goal (h->goal()) is sent to
  // them (GOAL) before the next step.
  void set_heuristic(const GoalHeuristic<D>* h) override;
  StepPlan<D> plan(std::span<const Vec<D>> pos, bool record = false) override;

  std::uint64_t sensor_queries() const;
  std::uint64_t sensor_out_of_range() const;
  // Why the last cancelled step was cancelled ("" otherwise).
  const std::string& cancel_reason() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ripsnav
