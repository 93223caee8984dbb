#include "coordination/modes/local_planners.hpp"

#include <memory>

#include "coordination/decentralized/decentralized.hpp"
#include "coordination/mission/run_folder.hpp"  // fmt_double
#include "coordination/planner/planner.hpp"
#include "maps/input_error.hpp"

namespace ripsnav {
namespace {

template <int D>
PlannerFactory<D> centralized() {
  return [](const PlannerDef& pd, const RobotDef& rd, Environment<D>& e) -> std::unique_ptr<StepPlanner<D>> {
    return std::make_unique<Planner<D>>(pd, rd, e);
  };
}

template <int D>
PlannerFactory<D> decentralized(const DecentralizedDef& dd) {
  return [dd](const PlannerDef& pd, const RobotDef& rd, Environment<D>& e) -> std::unique_ptr<StepPlanner<D>> {
    return std::make_unique<DecentralizedPlanner<D>>(pd, rd, e, dd);
  };
}

}  // namespace

PlannerSource local_planners(const Scenario& s, const NetworkOptions& net) {
  PlannerSource out;
  out.mode = to_string(s.mode);
  if (s.mode != PlannerMode::Decentralized) {
    out.make2 = centralized<2>();
    out.make3 = centralized<3>();
    out.plans_ahead = true;
    return out;
  }
  if (net.consensus != "tree" && net.consensus != "flood")
    throw InputError("--consensus", 0, 0, "expected tree or flood, got " + net.consensus);
  DecentralizedDef dd;
  dd.net.latency = parse_latency(net.latency, "--latency");
  dd.net.loss = net.loss;
  dd.net.dup = net.dup;
  dd.net.seed = s.robots.seed;
  dd.consensus = net.consensus == "flood" ? Consensus::Flood : Consensus::Tree;
  out.network = "latency " + to_string(dd.net.latency) + " loss " + fmt_double(dd.net.loss) +
                " dup " + fmt_double(dd.net.dup) +
                (dd.consensus == Consensus::Flood ? " consensus flood" : "");
  out.make2 = decentralized<2>(dd);
  out.make3 = decentralized<3>(dd);
  out.max_pushes = 1;  // until the agents plan several pushes per epoch
  return out;
}

Session open_session(const Scenario& s, const SessionOptions& options, const NetworkOptions& net) {
  return Session(s, options, local_planners(s, net));
}

}  // namespace ripsnav
