#include "geometry/clearance.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"

namespace ripsnav {
namespace {

// Closed box test for a point known to be collinear with [a,b]: exact coordinate comparisons.
bool in_collinear_range(const Vec2& p, const Vec2& a, const Vec2& b) {
  for (int i = 0; i < 2; ++i)
    if (p[i] < std::min(a[i], b[i]) || p[i] > std::max(a[i], b[i])) return false;
  return true;
}

Sign touching_sign(double r) { return r > 0 ? Sign::Negative : Sign::Zero; }

void require_bound(double c) {
  RIPSNAV_ASSERT(std::isfinite(c) && c >= 0, "distance bound must be finite and >= 0");
}

// Candidate elements near the capsule, sorted unique: the grid's candidates for each piece box,
// kept only when the element's own box meets that piece box (an element within c of the segment
// is within c of some piece, hence meets its box), so far-away cell mates never reach the exact
// tests.
template <int D, class Near, class Overlaps>
void gather(const Near& near, const Overlaps& overlaps, const Vec<D>& a, const Vec<D>& b, double c,
            std::vector<std::uint32_t>& all) {
  thread_local std::vector<std::uint32_t> part;
  all.clear();
  detail::for_each_piece_box<D>(a, b, c, [&](const Aabb<D>& box) {
    part.clear();
    near(box, part);
    for (std::uint32_t id : part)
      if (overlaps(id, box)) all.push_back(id);
  });
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
}

bool box_meets(const Vec2& p, const Vec2& q, const Aabb2& box) {
  for (int i = 0; i < 2; ++i)
    if (std::max(p[i], q[i]) < box.min[i] || std::min(p[i], q[i]) > box.max[i]) return false;
  return true;
}

const std::vector<std::uint32_t>& segments_near(const World2& w, const Vec2& a, const Vec2& b,
                                                double c) {
  thread_local std::vector<std::uint32_t> ids;
  const auto& segs = w.segments();
  gather<2>(
      [&](const Aabb2& box, auto& out) { w.segments_near(box, out); },
      [&](std::uint32_t id, const Aabb2& box) { return box_meets(segs[id].a, segs[id].b, box); }, a,
      b, c, ids);
  return ids;
}
const std::vector<std::uint32_t>& triangles_near(const World3& w, const Vec3& a, const Vec3& b,
                                                 double c) {
  thread_local std::vector<std::uint32_t> ids;
  const auto& boxes = w.triangle_boxes();
  gather<3>([&](const Aabb3& box, auto& out) { w.triangles_near_unsorted(box, out); },
            [&](std::uint32_t id, const Aabb3& box) { return boxes[id].overlaps(box); }, a, b, c,
            ids);
  return ids;
}

}  // namespace

// ---- Exact primitives -------------------------------------------------------------------------

bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const Sign o1 = orientation(a, b, c), o2 = orientation(a, b, d);
  const Sign o3 = orientation(c, d, a), o4 = orientation(c, d, b);
  if (o1 == Sign::Zero && in_collinear_range(c, a, b)) return true;
  if (o2 == Sign::Zero && in_collinear_range(d, a, b)) return true;
  if (o3 == Sign::Zero && in_collinear_range(a, c, d)) return true;
  if (o4 == Sign::Zero && in_collinear_range(b, c, d)) return true;
  return to_int(o1) * to_int(o2) < 0 && to_int(o3) * to_int(o4) < 0;
}

namespace {

Vec2 drop_axis(const Vec3& p, int axis) {
  return axis == 0 ? Vec2(p[1], p[2]) : axis == 1 ? Vec2(p[0], p[2]) : Vec2(p[0], p[1]);
}

// [a,b] and t are coplanar: project along an axis the plane is not parallel to (the projection
// is then injective on the plane, so incidences are preserved exactly).
bool coplanar_segment_meets_triangle(const Vec3& a, const Vec3& b, const Triangle3& t) {
  for (int axis = 0; axis < 3; ++axis) {
    const Vec2 p0 = drop_axis(t[0], axis), p1 = drop_axis(t[1], axis), p2 = drop_axis(t[2], axis);
    const Sign turn = orientation(p0, p1, p2);
    if (turn == Sign::Zero) continue;
    const Vec2 a2 = drop_axis(a, axis), b2 = drop_axis(b, axis);
    const std::array<Vec2, 3> q{p0, p1, p2};
    bool a_inside = true;
    for (int k = 0; k < 3; ++k) {
      if (segments_intersect(a2, b2, q[k], q[(k + 1) % 3])) return true;
      if (to_int(orientation(q[k], q[(k + 1) % 3], a2)) == -to_int(turn)) a_inside = false;
    }
    return a_inside;  // no edge crossing: the segment is inside iff one endpoint is
  }
  RIPSNAV_ASSERT(false, "degenerate triangle");
  return true;
}

}  // namespace

bool segment_meets_triangle(const Vec3& a, const Vec3& b, const Triangle3& t) {
  const Sign sa = orientation(t[0], t[1], t[2], a);
  const Sign sb = orientation(t[0], t[1], t[2], b);
  if (sa == sb && sa != Sign::Zero) return false;
  if (sa == Sign::Zero && sb == Sign::Zero) return coplanar_segment_meets_triangle(a, b, t);
  // [a,b] meets the plane in one point: it is in the triangle iff the line ab passes through the
  // closed triangle, i.e. the three edge sides (Pluecker signs) are not of mixed sign.
  bool pos = false, neg = false;
  for (int k = 0; k < 3; ++k) {
    const Sign s = orientation(a, b, t[k], t[(k + 1) % 3]);
    pos |= s == Sign::Positive;
    neg |= s == Sign::Negative;
  }
  return !(pos && neg);
}

template <>
Sign compare_segment_segment_distance<2>(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d,
                                         double r) {
  require_bound(r);
  if (segments_intersect(a, b, c, d)) return touching_sign(r);
  // Disjoint segments in the plane: the distance is attained at an endpoint.
  Sign s = compare_point_segment_distance<2>(a, c, d, r);
  s = min_sign(s, compare_point_segment_distance<2>(b, c, d, r));
  s = min_sign(s, compare_point_segment_distance<2>(c, a, b, r));
  return min_sign(s, compare_point_segment_distance<2>(d, a, b, r));
}

template <>
Sign compare_segment_segment_distance<3>(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d,
                                         double r) {
  require_bound(r);
  // Every candidate is a distance between points of the two segments and the minimum is among
  // them, so the smallest sign is the sign of (distance - r).
  Sign s = compare_point_segment_distance<3>(a, c, d, r);
  s = min_sign(s, compare_point_segment_distance<3>(b, c, d, r));
  s = min_sign(s, compare_point_segment_distance<3>(c, a, b, r));
  s = min_sign(s, compare_point_segment_distance<3>(d, a, b, r));
  if (s == Sign::Negative) return s;
  return min_sign(s, detail::compare_segment_segment_interior3(a, b, c, d, r));
}

Sign compare_segment_triangle_distance(const Vec3& a, const Vec3& b, const Triangle3& t, double r) {
  require_bound(r);
  if (segment_meets_triangle(a, b, t)) return touching_sign(r);
  // Disjoint: the closest pair has a segment endpoint or a point of a triangle edge.
  Sign s = compare_point_triangle_distance(a, t, r);
  s = min_sign(s, compare_point_triangle_distance(b, t, r));
  for (int k = 0; k < 3 && s != Sign::Negative; ++k)
    s = min_sign(s, compare_segment_segment_distance<3>(a, b, t[k], t[(k + 1) % 3], r));
  return s;
}

// ---- World queries ----------------------------------------------------------------------------

template <int D>
bool inside_shrunk_bounds(const Aabb<D>& bounds, const Vec<D>& p, double r) {
  require_bound(r);
  for (int i = 0; i < D; ++i) {
    if (compare_offset(p[i], bounds.min[i], r) == Sign::Negative) return false;
    if (compare_offset(bounds.max[i], p[i], r) == Sign::Negative) return false;
  }
  return true;
}
template bool inside_shrunk_bounds<2>(const Aabb2&, const Vec2&, double);
template bool inside_shrunk_bounds<3>(const Aabb3&, const Vec3&, double);

bool segment_touches_obstacle(const World2& w, const Vec2& a, const Vec2& b) {
  if (w.locate(a) != PointLocation::Outside) return true;
  const auto& segs = w.segments();
  for (std::uint32_t id : segments_near(w, a, b, 0.0))
    if (segments_intersect(a, b, segs[id].a, segs[id].b)) return true;
  return false;
}

bool segment_touches_obstacle(const World3& w, const Vec3& a, const Vec3& b) {
  if (w.locate(a) != PointLocation::Outside) return true;
  const auto& tris = w.triangles();
  for (std::uint32_t id : triangles_near(w, a, b, 0.0))
    if (segment_meets_triangle(a, b, tris[id])) return true;
  return false;
}

bool point_clear_of_obstacles(const World2& w, const Vec2& p, double r) {
  require_bound(r);
  if (w.in_obstacle(p)) return false;
  const auto& segs = w.segments();
  for (std::uint32_t id : segments_near(w, p, p, r))
    if (compare_point_segment_distance<2>(p, segs[id].a, segs[id].b, r) == Sign::Negative)
      return false;
  return true;
}

bool point_clear_of_obstacles(const World3& w, const Vec3& p, double r) {
  require_bound(r);
  if (w.in_obstacle(p)) return false;
  const auto& tris = w.triangles();
  for (std::uint32_t id : triangles_near(w, p, p, r))
    if (compare_point_triangle_distance(p, tris[id], r) == Sign::Negative) return false;
  return true;
}

namespace {
// Distance exactly r is clear, except for r = 0 where it means touching a closed obstacle.
bool blocks(Sign s, double r) { return s == Sign::Negative || (s == Sign::Zero && r == 0); }
}  // namespace

// Without a boundary crossing the segment stays on the side of its first endpoint, so "not in an
// obstacle" needs only a's location.
bool swept_clear(const World2& w, const Vec2& a, const Vec2& b, double r) {
  require_bound(r);
  if (!inside_shrunk_bounds(w.bounds(), a, r) || !inside_shrunk_bounds(w.bounds(), b, r))
    return false;
  if (w.locate(a) != PointLocation::Outside) return false;
  const auto& segs = w.segments();
  for (std::uint32_t id : segments_near(w, a, b, r))
    if (blocks(compare_segment_segment_distance<2>(a, b, segs[id].a, segs[id].b, r), r))
      return false;
  return true;
}

bool swept_clear(const World3& w, const Vec3& a, const Vec3& b, double r) {
  require_bound(r);
  if (!inside_shrunk_bounds(w.bounds(), a, r) || !inside_shrunk_bounds(w.bounds(), b, r))
    return false;
  if (w.locate(a) != PointLocation::Outside) return false;
  const auto& tris = w.triangles();
  for (std::uint32_t id : triangles_near(w, a, b, r))
    if (blocks(compare_segment_triangle_distance(a, b, tris[id], r), r)) return false;
  return true;
}

// ---- Robots -----------------------------------------------------------------------------------

namespace {
template <class W, int D>
Occupancy occupancy_impl(const W& w, const PointGrid<D>& bodies, const Vec<D>& p, double r,
                         std::span<const int> exclude) {
  if (!inside_shrunk_bounds(w.bounds(), p, r)) return Occupancy::OutsideBounds;
  if (!point_clear_of_obstacles(w, p, r)) return Occupancy::Obstacle;
  if (!bodies.segment_clear(p, p, exclude, 2 * r)) return Occupancy::Robot;
  return Occupancy::Free;
}
}  // namespace

Occupancy occupancy(const World2& w, const PointGrid<2>& bodies, const Vec2& p, double r,
                    std::span<const int> exclude) {
  return occupancy_impl(w, bodies, p, r, exclude);
}
Occupancy occupancy(const World3& w, const PointGrid<3>& bodies, const Vec3& p, double r,
                    std::span<const int> exclude) {
  return occupancy_impl(w, bodies, p, r, exclude);
}

}  // namespace ripsnav
