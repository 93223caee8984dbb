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
  // Points of the descent path from p towards the goal, in path order, one per `step` of arc
  // length (p itself excluded), while the arc is at most 1.5 * length, keeping those within
  // Euclidean `length` of p. Geodesic: the field's steepest grid walk (Dijkstra parents) from
  // the node that gives value(p), so every point is a grid node where a body fits, each followed
  // by its centred twin (the node up to 2 `step` away nearest the free space's middle). Default: steps
  // of `step` along descent(), stopping where value() no longer falls (euclidean: the segment).
  virtual std::vector<Vec<D>> descent_path(const Vec<D>& p, double length, double step) const;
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

template <int D>
std::vector<Vec<D>> GoalHeuristic<D>::descent_path(const Vec<D>& p, double length, double step) const {
  std::vector<Vec<D>> out;
  Vec<D> q = p;
  double v = value(q);
  for (double arc = step; arc <= 1.5 * length; arc += step) {
    const Vec<D> next = q + step * descent(q);
    const double w = value(next);
    if (!(w < v)) break;
    q = next;
    v = w;
    if ((q - p).norm() <= length) out.push_back(q);
  }
  return out;
}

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
