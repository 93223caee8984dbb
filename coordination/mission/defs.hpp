// Parameter structs of the coordination layer (config is data: defaults here, overrides from the
// scenario file).
#pragma once
#include <cstdint>
#include <string>

#include "maps/scenario.hpp"  // TailRule, Heuristic: the scenario's enums are the planner's

namespace ripsnav {


struct RobotDef {
  double radius = 1.0;     // body radius r
  double max_speed = 1.0;  // map units per second
};

struct PlannerDef {
  double R = 10.0;        // communication = sensing radius
  double delta = 1.5;     // virtual nodes sit at R - delta from their fence; delta >= r required
  double eta = 1e-6;      // progress threshold: a tail must be farther from the goal than f by eta
  TailRule tail = TailRule::Deepest;
  int max_candidates = 48;  // frontier candidates tried per kind and step (speed cap)
  // A step's first push that finds no tail while some kind stopped at max_candidates searches
  // those kinds again with this cap before it is a fixed point (or a bridge); <= max_candidates:
  // no retry. Only would-be fixed points pay for it.
  int retry_candidates = 2048;
  // A step's first push that would still be a fixed point after the retry tries every robot's
  // points on its geodesic descent path within R - delta (kind index D, README "Passage"): in a
  // corridor 3r wide no point at exactly R - delta is in sight, a nearer one on the path is.
  bool passage_candidates = true;
  // In the passage pass, a node within r of sensing segments is allowed when both ends of each
  // would sense it (the edge a-b becomes a-f-b). Agents: each end witnesses its own sight.
  bool passage_relay = true;
  int max_leaves = 256;     // leaves tried per candidate (speed cap)
  // Degenerate candidates from both half-spaces: the samples ahead along g and those ahead along
  // -g (sample index + 100). g is only a local descent direction; in a pocket the way out can
  // start sideways or backwards, and the progress test still forbids moves that do not help.
  bool degenerate_both_ways = true;
  // Also at half that distance: in a winding passage the point R - delta ahead is often inside an
  // obstacle while a shorter step still fits (on thesis-dense, teams stalled in such passages).
  bool degenerate_short_ring = true;
  // At a fixed point of a team whose motion-clear graph has several components (they are linked
  // only by sensing edges a body cannot travel), a candidate whose viewers lie in two or more of
  // them may be used without the progress test: its push joins the components (README, "Bridge").
  bool bridge_components = true;
  // Pushes per step (issue 16): 1 = the thesis's single push; 0 = no cap beyond the candidate
  // cap (scenario `planner.pushes: auto`). Later pushes follow the rules of README, "Several
  // pushes per step".
  int max_pushes = 1;
  // A later push's candidate cap counts the tree searches per motion component of the unmoved
  // robots (a component that spent it holds no tail for the rest of the kind) instead of in all
  // (scenario `planner.later_cap: component`; README, "Several pushes per step").
  bool later_cap_per_component = false;
};

}  // namespace ripsnav
