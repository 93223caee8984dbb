// The agent side of the DDS mode (`ripsnav agent`): one process hosting one or more robots'
// Agents (coordination/agent.hpp). Two DdsTransports, both in this thread:
//  * the team's (partition P): the Agents' protocol messages between robots, and each robot's
//    pose on rt/ripsnav/robot_state (published by its own process when the world starts a step:
//    the robot's localization);
//  * the world channel (partition P.world, dds_world_protocol.hpp): START per step, sensing
//    batches (the LocalSensor: a synchronous request/response per batch, the only way an Agent
//    learns about obstacles) and the Actuator reports.
// Timers (AgentNet::call_at) run from the poll loop in the team transport's clock.
//
// Range: as SimNetwork, a message reaches robot r only if its sender was within R of r when it
// was sent. Poses are fixed within a step, so this host delivers a message of step e only once it
// knows the sender's pose of step e (its robot_state sample carries e) and r has started e;
// until then the message waits here (it may overtake the pose or r's START, which travel on
// other topics). Messages of earlier steps are dropped, as the Agent would.
//
// Discovery (wait_for_hellos): the host emulates the range, so it knows which robots are within
// R of r in step e once every robot's pose of e has arrived. r's discovery window (its only
// timer: one HELLO copy on a reliable topic) then closes no earlier than the window and no
// earlier than the HELLO of every robot in range has been delivered to r: on a lossless network a
// slow process or a delayed message cannot make r refuse the step. Off: the plain wall-time
// window (a late HELLO refuses the step, as the thesis's latency bound).
//
// Injected delays (inject_delay): every team message and every world message but a sensing
// answer is handed to its robot only after a random extra delay (wall ms, seeded), so arrivals
// reorder across senders; one link (sender -> receiver robot) stays in order, as one DDS writer.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "coordination/decentralized/agent.hpp"
#include "coordination/mission/heuristic.hpp"
#include "maps/scenario.hpp"
#include "coordination/decentralized/sim_network.hpp"  // Latency: the injected delay's distribution

namespace ripsnav {

struct AgentHostDef {
  int domain_id = 0;
  std::string partition = "ripsnav";
  std::string config_file;
  int processes = 1;       // agent processes of the team (participant count, READY)
  int process_index = 0;   // this one's, 0 .. processes-1
  int team = 0;            // robots of the team
  std::vector<int> robots; // hosted here, distinct, ascending
  AgentDef agent;          // latency_bound_ms: the discovery window over DDS (wall ms)
  double start_timeout_ms = 30000;   // peers matched
  double world_timeout_ms = 120000;  // no world message for this long: the world is gone
  double query_timeout_ms = 10000;   // one sensing answer
  std::function<bool()> stop;        // polled: SIGINT, parent gone
  bool wait_for_hellos = true;       // discovery closes once every in-range HELLO arrived
  std::optional<Latency> inject_delay;  // extra delivery delay per message (wall ms)
  std::uint64_t delay_seed = 1;
};

enum class HostExit { Quit, Stopped };

// The heuristic of a new goal (the world's GOAL message: a goal event).
template <int D>
using GoalHeuristicFn = std::function<std::unique_ptr<GoalHeuristic<D>>(const Vec<D>& goal)>;

// Runs until the world's QUIT (Quit) or stop() (Stopped). Throws std::runtime_error when the
// world stops answering within the timeouts, DdsError / InputError from the transports.
template <int D>
HostExit run_agent_host(const AgentHostDef& def, const GoalHeuristic<D>& h,
                        const GoalHeuristicFn<D>& heuristic_for);

// The hosted robots of a scenario's team: def's planner, robot and delay_seed come from the
// scenario, the goal heuristic from its map (obstacles are sensed through the world process).
HostExit run_scenario_agents(const Scenario& s, AgentHostDef def);

}  // namespace ripsnav
