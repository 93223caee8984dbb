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

// Candidate elements near the capsule, sorted unique: the grid's candidates for each piece box,
// kept only when the element's own box meets that piece box (an element within c of the segment
// is within c of some piece, hence meets its box), so far-away cell mates never reach the exact
// tests.
template <int D, class Near, class Overlaps>
void gather(const Near& near, const Overlaps& overlaps, const Vec<D>& a, const Vec<D>& b, double c,
            std::vector<std::uint32_t>& all) {
  thread_local std::vector<std::uint32_t> part;
  all.clear();
  for_each_piece_box<D>(a, b, c, [&](const Aabb<D>& box) {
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
  gather<3>([&](const Aabb3& box, auto& out) { w.triangles_near(box, out); },
            [&](std::uint32_t id, const Aabb3& box) { return boxes[id].overlaps(box); }, a, b, c,
            ids);
  return ids;
}

bool excluded(std::span<const int> exclude, std::uint32_t id) {
  return std::find(exclude.begin(), exclude.end(), static_cast<int>(id)) != exclude.end();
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

template <int D>
BodyIndex<D>::BodyIndex(std::span<const Vec<D>> centres)
    : centres_(centres.begin(), centres.end()) {
  if (centres_.empty()) return;
  std::vector<Aabb<D>> items(centres_.size());
  Aabb<D> box{centres_[0], centres_[0]};
  for (std::size_t k = 0; k < centres_.size(); ++k) {
    items[k] = {centres_[k], centres_[k]};
    box.min = box.min.cwiseMin(centres_[k]);
    box.max = box.max.cwiseMax(centres_[k]);
  }
  // Padding keeps the grid box non-degenerate (e.g. all robots on one line).
  const double pad = 1e-3 * ((box.max - box.min).maxCoeff() + 1.0);
  box.min.array() -= pad;
  box.max.array() += pad;
  grid_ = UniformGrid<D>(box, items, 2.0);
}

template <int D>
void BodyIndex<D>::candidates(const Vec<D>& a, const Vec<D>& b, double c,
                              std::vector<std::uint32_t>& out) const {
  out.clear();
  if (centres_.empty()) return;
  gather<D>([&](const Aabb<D>& box, auto& ids) { grid_.query(box, ids); },
            [&](std::uint32_t id, const Aabb<D>& box) { return box.contains(centres_[id]); }, a, b,
            c, out);
}

template <int D>
bool BodyIndex<D>::segment_clear(const Vec<D>& a, const Vec<D>& b, std::span<const int> exclude,
                                 double c) const {
  require_bound(c);
  thread_local std::vector<std::uint32_t> ids;
  candidates(a, b, c, ids);
  for (std::uint32_t k : ids) {
    if (excluded(exclude, k)) continue;
    if (compare_point_segment_distance<D>(centres_[k], a, b, c) == Sign::Negative) return false;
  }
  return true;
}

template <int D>
bool BodyIndex<D>::segment_touches(const Vec<D>& a, const Vec<D>& b, std::span<const int> exclude,
                                   double c) const {
  require_bound(c);
  thread_local std::vector<std::uint32_t> ids;
  candidates(a, b, c, ids);
  for (std::uint32_t k : ids) {
    if (excluded(exclude, k)) continue;
    if (compare_point_segment_distance<D>(centres_[k], a, b, c) != Sign::Positive) return true;
  }
  return false;
}

template class BodyIndex<2>;
template class BodyIndex<3>;

namespace {
template <class W, int D>
Occupancy occupancy_impl(const W& w, const BodyIndex<D>& bodies, const Vec<D>& p, double r,
                         std::span<const int> exclude) {
  if (!inside_shrunk_bounds(w.bounds(), p, r)) return Occupancy::OutsideBounds;
  if (!point_clear_of_obstacles(w, p, r)) return Occupancy::Obstacle;
  if (!bodies.segment_clear(p, p, exclude, 2 * r)) return Occupancy::Robot;
  return Occupancy::Free;
}
}  // namespace

Occupancy occupancy(const World2& w, const BodyIndex<2>& bodies, const Vec2& p, double r,
                    std::span<const int> exclude) {
  return occupancy_impl(w, bodies, p, r, exclude);
}
Occupancy occupancy(const World3& w, const BodyIndex<3>& bodies, const Vec3& p, double r,
                    std::span<const int> exclude) {
  return occupancy_impl(w, bodies, p, r, exclude);
}

}  // namespace ripsnav
