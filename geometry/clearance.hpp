// Clearance of robot bodies (closed discs / balls of radius r) against the world's obstacles and
// bounds and against other robots: occupancy of a point, swept clearance of a segment, and
// bodies near a segment.
//
// Every decision is exact, in 2D and in 3D (segment/triangle distances included), built from
// the predicates of geometry/predicates.hpp plus the polynomial predicates of
// clearance_exact.cpp. Distances are compared with the closed convention "clearance exactly r is
// clear": a body may touch an obstacle or another body but not overlap it. Obstacles are closed
// sets, so a point on an obstacle boundary is never free, even for r = 0.
//
// Candidates come from grids (the world's segment / triangle grid, PointGrid for robot centres);
// grids only ever add candidates, they never decide anything.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

#include "geometry/point_grid.hpp"
#include "geometry/types.hpp"
#include "geometry/world.hpp"

namespace ripsnav {

// The smaller sign (Negative < Zero < Positive): sign(min(x, y) - c) = min_sign of the two.
constexpr Sign min_sign(Sign a, Sign b) { return to_int(a) <= to_int(b) ? a : b; }

// ---- Exact primitives ---------------------------------------------------------------------------

// sign((x - lo) - r), exact (no rounding of the difference).
Sign compare_offset(double x, double lo, double r);

// The closed segments [a,b] and [c,d] share a point (degenerate segments allowed).
bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);
// The closed segment [a,b] meets the closed triangle t (t must not be degenerate).
bool segment_meets_triangle(const Vec3& a, const Vec3& b, const Triangle3& t);

// sign(dist([a,b], [c,d]) - r), r >= 0.
template <int D>
Sign compare_segment_segment_distance(const Vec<D>& a, const Vec<D>& b, const Vec<D>& c,
                                      const Vec<D>& d, double r);
// sign(dist(p, t) - r) for a closed non-degenerate triangle, r >= 0.
Sign compare_point_triangle_distance(const Vec3& p, const Triangle3& t, double r);
// sign(dist([a,b], t) - r), r >= 0.
Sign compare_segment_triangle_distance(const Vec3& a, const Vec3& b, const Triangle3& t, double r);

namespace detail {
// Interior-interior candidate of the 3D segment-segment distance (Positive when not applicable).
Sign compare_segment_segment_interior3(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
                                       double r);

// Boxes covering the capsule of radius c around [a,b], cut into up to 8 pieces so a long thin
// capsule does not pull in everything its bounding box meets. Consecutive pieces share the same
// computed split point; the slack absorbs the rounding of split points and of the box bounds, so
// the union of the boxes contains the capsule.
template <int D, class F>
void for_each_piece_box(const Vec<D>& a, const Vec<D>& b, double c, F&& f) {
  const double len = (b - a).norm();
  double scale = 1.0;
  for (int i = 0; i < D; ++i) scale = std::max({scale, std::fabs(a[i]), std::fabs(b[i])});
  const double pad = c + 1e-12 * (scale + c);
  int pieces = 1;
  if (len > 4 * c) pieces = c > 0 ? static_cast<int>(std::min(8.0, std::ceil(len / (4 * c)))) : 8;
  Vec<D> prev = a;
  for (int k = 1; k <= pieces; ++k) {
    const Vec<D> next = k == pieces ? b : Vec<D>(a + (b - a) * (double(k) / pieces));
    Aabb<D> box;
    for (int i = 0; i < D; ++i) {
      box.min[i] = std::min(prev[i], next[i]) - pad;
      box.max[i] = std::max(prev[i], next[i]) + pad;
    }
    f(box);
    prev = next;
  }
}
}  // namespace detail

// ---- World queries
// --------------------------------------------------------------------------------

// p lies in the bounds shrunk by r on every side: min_i + r <= p_i <= max_i - r, exact.
template <int D>
bool inside_shrunk_bounds(const Aabb<D>& bounds, const Vec<D>& p, double r);

// The closed segment [a,b] meets some (closed) obstacle: crosses or touches a boundary edge /
// triangle, or lies inside an obstacle.
bool segment_touches_obstacle(const World2& w, const Vec2& a, const Vec2& b);
bool segment_touches_obstacle(const World3& w, const Vec3& a, const Vec3& b);

// A body of radius r at p keeps distance >= r from every obstacle and p is not in an obstacle.
// Bounds are not checked (see occupancy()).
bool point_clear_of_obstacles(const World2& w, const Vec2& p, double r);
bool point_clear_of_obstacles(const World3& w, const Vec3& p, double r);

// Swept clearance: a body of radius r moving along [a,b] keeps distance >= r from every obstacle
// and stays inside the bounds shrunk by r. With r = 0 a segment touching an obstacle is not
// clear (obstacles are closed). Exact in 2D and 3D.
bool swept_clear(const World2& w, const Vec2& a, const Vec2& b, double r);
bool swept_clear(const World3& w, const Vec3& a, const Vec3& b, double r);

// ---- Robots
// -----------------------------------------------------------------------------------------

// No robot centre outside `exclude` within distance < c of [a,b] (the planner's 2r rule uses
// c = 2r). Same as bodies.segment_clear.
template <int D>
bool segment_clear_of_bodies(const PointGrid<D>& bodies, const Vec<D>& a, const Vec<D>& b,
                             std::span<const int> exclude, double c) {
  return bodies.segment_clear(a, b, exclude, c);
}

enum class Occupancy : std::uint8_t {
  Free,
  OutsideBounds,  // p not inside the bounds shrunk by r
  Obstacle,       // some obstacle closer than r, or p in an obstacle
  Robot,          // some robot centre outside `exclude` closer than 2r
};

// Can a body of radius r be placed at p? Checks in the order of the enum. `bodies` indexes the
// robot centres (any cell size; ids = positions).
Occupancy occupancy(const World2& w, const PointGrid<2>& bodies, const Vec2& p, double r,
                    std::span<const int> exclude);
Occupancy occupancy(const World3& w, const PointGrid<3>& bodies, const Vec3& p, double r,
                    std::span<const int> exclude);

}  // namespace ripsnav
