// Exact geometric predicates on double inputs. Every decision in ripsnav (side, inside R, clear)
// goes through these; the implementation (predicates_exact.cpp) uses CGAL's filtered Epick
// predicates and, where CGAL has none, interval arithmetic with an Exact_rational fallback.
#pragma once
#include <algorithm>
#include <cmath>
#include <span>

#include "geometry/types.hpp"

namespace ripsnav {

// sign of det[b-a, c-a]: Positive when a,b,c turn counter-clockwise.
Sign orientation(const Vec2& a, const Vec2& b, const Vec2& c);
// sign of det[b-a, c-a, d-a]: Positive when d lies on the side of plane abc that (b-a)x(c-a)
// points to.
Sign orientation(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// Side of p relative to the hyperplane through the fence's D vertices (2 in 2D, 3 in 3D), taken
// in the order given: side_of_fence({a,b}, p) == to_side(orientation(a,b,p)).
template <int D>
Side side_of_fence(std::span<const Vec<D>> fence, const Vec<D>& p);

// ||p - q|| <= R decided exactly on the doubles (R^2 is never rounded). R must be >= 0.
template <int D>
bool within(const Vec<D>& p, const Vec<D>& q, double R);

// sign(||p - q|| - R), exact. within(p,q,R) == (compare_distance(p,q,R) != Positive).
template <int D>
Sign compare_distance(const Vec<D>& p, const Vec<D>& q, double R);

// Affine independence of k <= D+1 points (1 point: always; 2: distinct; 3: not collinear; 4 in 3D:
// not coplanar).
template <int D>
bool affinely_independent(std::span<const Vec<D>> pts);

// sign((p - o) . g), exact: Positive means p lies in the open half-space ahead of o along g.
template <int D>
Sign ahead_of_point(const Vec<D>& o, const Vec<D>& g, const Vec<D>& p);

// 3D only: sign((p - a) . w) where w is the component of g orthogonal to the edge e = b - a,
// evaluated exactly as sign((p-a).g (e.e) - (g.e)((p-a).e)). Zero when g is parallel to e.
Sign ahead_of_edge(const Vec3& a, const Vec3& b, const Vec3& g, const Vec3& p);

// Exact sign of (squared distance from point p to segment [a,b]) - c^2, i.e. whether p is
// closer than c to the segment (Negative), exactly at c (Zero), or farther (Positive).
template <int D>
Sign compare_point_segment_distance(const Vec<D>& p, const Vec<D>& a, const Vec<D>& b, double c);

// A filter, not a decision: true only when p lies outside the box of [a,b] grown by |c| with a
// margin (1e-9 relative) far above the rounding of these few operations, which implies
// compare_point_segment_distance(p, a, b, c) == Positive. false says nothing. For loops that
// test many bodies against one segment, most of which are far.
template <int D>
inline bool surely_far_from_segment(const Vec<D>& p, const Vec<D>& a, const Vec<D>& b, double c) {
  const double cc = std::fabs(c);
  for (int i = 0; i < D; ++i) {
    const double lo = std::min(a[i], b[i]), hi = std::max(a[i], b[i]);
    const double m = cc + 1e-9 * (cc + std::fabs(lo) + std::fabs(hi) + std::fabs(p[i]));
    if (p[i] < lo - m || p[i] > hi + m) return true;
  }
  return false;
}

}  // namespace ripsnav
