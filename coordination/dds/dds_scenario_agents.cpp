// run_scenario_agents (dds_agent_host.hpp): a scenario's part of the agent host's definition.
#include <variant>

#include "coordination/dds/dds_agent_host.hpp"
#include "coordination/mission/session.hpp"
#include "coordination/mission/world_env.hpp"

namespace ripsnav {
namespace {

template <int D>
HostExit run_dim(const Scenario& s, const WorldOf<D>& world, const AgentHostDef& def) {
  // The map serves the goal heuristic only (what every robot is given).
  WorldEnvironment<D> env(world, s.robots.radius, s.radius);
  const GoalHeuristicFn<D> heuristic_for = [&env, &s](const Vec<D>& goal) {
    return scenario_heuristic<D>(s, env, goal);
  };
  const std::unique_ptr<GoalHeuristic<D>> h = heuristic_for(scenario_point<D>(s.goal.position));
  return run_agent_host<D>(def, *h, heuristic_for);
}

}  // namespace

HostExit run_scenario_agents(const Scenario& s, AgentHostDef def) {
  def.agent.planner = planner_def(s);
  def.agent.robot = RobotDef{s.robots.radius, s.robots.max_speed};
  // Every hop of a round is a wall-clock DDS delivery: the shallow echo tree (agent.hpp).
  def.agent.echo_tree = true;
  def.delay_seed = s.robots.seed;
  const ScenarioWorld sw = load_world(s);
  if (s.dim == 2) return run_dim<2>(s, std::get<World2>(sw.world), def);
  return run_dim<3>(s, std::get<World3>(sw.world), def);
}

}  // namespace ripsnav
