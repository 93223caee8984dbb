// Line of sight between robots (the sensing graph) and motion-clear edges, with Embree.
//
// Definition: robots i and j see each other when the closed segment between their centres meets
// no obstacle (obstacles are closed sets) and no closed body (ball of radius r) of any robot other
// than i and j. The decision is exact (the documented eps of the interface is 0): "clear" exactly
// when the segment keeps a positive distance from every obstacle and a distance > r from every
// other robot centre, "blocked" exactly when it touches.
//
// How (details in sensing.cpp): Embree, in single precision, only proposes candidates. Static
// obstacles and robot bodies live in two separate Embree scenes, so update_robots() rebuilds only
// the small robot scene. Every Embree hit is re-checked exactly in a filter function (and
// rejected if the exact test says it does not touch, so traversal goes on); robots i and j are
// filtered out by primitive id. Primitives are padded by a margin m (relative to the world's
// coordinate scale) so that float round-off cannot lose a touching primitive; the remaining
// cases where it could (a segment endpoint within ~m of an obstacle or of another body) are
// detected exactly and decided by the exact grid-based tests of geometry/clearance.hpp (obstacles)
// and geometry/point_grid.hpp (bodies).
//
// Thread safety: const member functions may be called concurrently; update_robots may not.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "geometry/clearance.hpp"
#include "geometry/point_grid.hpp"
#include "geometry/types.hpp"
#include "geometry/world.hpp"

namespace ripsnav {

struct SensingDef {
  // Embree padding m = margin_rel * max(1, r, largest absolute world coordinate), in
  // [1e-6, 1e-2]. Only speed depends on it (more exact re-checks when larger); it must dwarf
  // float round-off (~6e-8 relative).
  double margin_rel = 1e-5;
  // The longest segment the scene is asked about (the sensing radius R), or 0 if unknown. Only
  // speed depends on it: the body grid's cell is then max(4r, range/4), so a packed crowd puts a
  // few bodies in a cell wherever the team is spread (without it, about two bodies per cell over
  // the team's bounding box: a dense cluster at one end of a long stream fills a few cells with
  // hundreds of bodies, and every sight line near it visits them all).
  double range = 0;
  // After an update that moved few robots, bodies are decided by the exact grid test instead of
  // rebuilding the robots' Embree scene: cheaper for a caller that then asks about the few
  // segments near the movers (the planner). A caller that asks about every edge after every
  // update (the certificate) sets this, and the scene is always rebuilt. Same answers.
  bool rebuild_every_update = false;
};

// Edges as pairs of robot ids; sensing_edges / motion_clear_edges keep the input order and the
// orientation of every kept pair.
using Edge = std::array<int, 2>;

template <int D>
class SensingScene {
 public:
  // `world` must outlive the scene. robot_radius >= 0.
  SensingScene(const WorldOf<D>& world, double robot_radius, const SensingDef& def = {});
  ~SensingScene();
  SensingScene(SensingScene&&) noexcept;
  SensingScene& operator=(SensingScene&&) noexcept;
  SensingScene(const SensingScene&) = delete;
  SensingScene& operator=(const SensingScene&) = delete;

  // Replaces all robot positions (ids = positions in the span). Rebuilds the robot scene and the
  // body grid; the static obstacle scene is untouched.
  void update_robots(std::span<const Vec<D>> positions);

  int robot_count() const;
  double robot_radius() const;
  double margin() const;
  const WorldOf<D>& world() const;
  const PointGrid<D>& bodies() const;
  // Per robot, the exact fallbacks its segments need (bit 0: centre within ~4m of an obstacle,
  // bit 1: within r + 6m of another body). Diagnostics; kept up to date incrementally.
  std::span<const std::uint8_t> endpoint_flags() const;

  // Robots i and j (i != j) see each other. Symmetric by construction: decided on (min, max).
  bool line_of_sight(int i, int j) const;
  // The closed segment [a,b] meets no obstacle and no body of a robot outside `exclude`
  // (e.g. a frontier point seen by robot v: exclude = {v}).
  bool visible(const Vec<D>& a, const Vec<D>& b, std::span<const int> exclude) const;

  // The communication edges that also have line of sight. OpenMP-parallel, each edge decided
  // independently, so the result does not depend on the thread count.
  std::vector<Edge> sensing_edges(std::span<const Edge> comm_edges) const;
  // The same decisions as flags: los[k] = 1 when edges[k] has line of sight (los is resized).
  void sensing_flags(std::span<const Edge> edges, std::vector<std::uint8_t>& los) const;
  // Edges along which a body of radius r can move: swept_clear(world, c_i, c_j, r) (obstacles
  // and bounds only; other robots are the planner's business). OpenMP-parallel, deterministic.
  std::vector<Edge> motion_clear_edges(std::span<const Edge> edges) const;
  void motion_clear_flags(std::span<const Edge> edges, std::vector<std::uint8_t>& clear) const;

  // Benchmark baseline only: the same rays through rtcOccluded1 on the same two scenes, with
  // trivial filters (drop the endpoint robots by id, accept everything else without exact
  // checks). Returns the number of occluded rays. OpenMP-parallel.
  std::size_t baseline_occluded_count(std::span<const Edge> edges) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

using SensingScene2 = SensingScene<2>;
using SensingScene3 = SensingScene<3>;

}  // namespace ripsnav
