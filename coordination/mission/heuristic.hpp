// Distance-to-goal heuristics that order frontier candidates and tails.
//  * euclidean: the thesis's unknown-environment rule, ||p - goal||.
//  * geodesic: obstacle-aware shortest distance to the goal for a body of radius r, from a
//    distance field computed once per map and goal (Dijkstra on a grid, 8-connected in 2D and
//    26-connected in 3D, over nodes where the body fits). Between nodes the value is the minimum of
//    node value + straight distance over the free nodes of the surrounding 4^D block.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "coordination/mission/defs.hpp"
#include "coordination/mission/environment.hpp"

namespace ripsnav {

template <int D>
class GoalHeuristic {
 public:
  virtual ~GoalHeuristic() = default;
  virtual double value(const Vec<D>& p) const = 0;
  // Unit descent direction at p (towards decreasing value); goal - p normalised as a fallback.
  virtual Vec<D> descent(const Vec<D>& p) const = 0;
  virtual const Vec<D>& goal() const = 0;
  virtual std::size_t memory_bytes() const { return 0; }
  // The smallest value v whose sublevel set {value <= v} holds n bodies' centres pairwise at
  // least `spacing` apart: the field's body-fitting nodes are taken in ascending value (ties: grid
  // order) and each is kept when no kept one lies within `spacing`; v is the n-th kept node's
  // value (the last kept one's when the reachable space holds fewer). Counting centres, not
  // area, gives a corridor one per `spacing` of its length. nullopt without a field (euclidean:
  // the sublevel sets are balls, auto_goal_radius).
  virtual std::optional<double> value_holding(std::int64_t /*n*/, double /*spacing*/) const {
    return std::nullopt;
  }
};

struct GeodesicDef {
  double spacing = 0.0;              // grid spacing; 0 = auto (r/2, grown to fit max_nodes)
  std::size_t max_nodes = 4'000'000;  // memory cap (4 bytes per node for the field)
};

template <int D>
std::unique_ptr<GoalHeuristic<D>> make_euclidean(const Vec<D>& goal);

// Unreachable points get value unreachable_base + euclidean distance, so they sort last.
template <int D>
std::unique_ptr<GoalHeuristic<D>> make_geodesic(const Environment<D>& env, const Vec<D>& goal,
                                            const GeodesicDef& def = {}, double robot_radius = 1.0);

}  // namespace ripsnav
