// The planners that run inside this process, for the mission API: the centralized Planner
// (mode: centralized) or every robot as an agent over a simulated network (mode: decentralized).
// The DDS mode's planner lives in coordination/dds (the world process builds its own source).
#pragma once
#include <string>

#include "coordination/mission/session.hpp"
#include "maps/scenario.hpp"

namespace ripsnav {

// The simulated network of the decentralized mode (run options, not scenario keys).
struct NetworkOptions {
  std::string latency = "uniform:0.1:1.0";  // const:MS | uniform:LO:HI | exp:MEAN, simulated ms
  double loss = 0.0, dup = 0.0;             // per message copy
  std::string consensus = "tree";           // tree | flood
};

// The scenario's mode's planner. InputError (naming --latency / --consensus) for a bad option.
PlannerSource local_planners(const Scenario& s, const NetworkOptions& net = {});

// A session for the scenario's mode, planned in this process. (The DDS mode's agents are
// processes: `ripsnav run --mode dds` starts them.)
Session open_session(const Scenario& s, const SessionOptions& options, const NetworkOptions& net = {});

}  // namespace ripsnav
