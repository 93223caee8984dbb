// Clearance primitives and world queries: hand-built exact cases at the boundaries (clearance
// exactly r is clear, a hair less is not) and seeded random comparisons with independent oracles
// (Exact_rational in 2D, a sampled double distance far from the threshold in 3D).
#include "geometry/clearance.hpp"

#include <CGAL/Exact_rational.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"
#include "tests/geometry/box_triangles.hpp"

namespace ripsnav {
namespace {

using Q = CGAL::Exact_rational;

double up(double x) { return std::nextafter(x, std::numeric_limits<double>::infinity()); }
double down(double x) { return std::nextafter(x, -std::numeric_limits<double>::infinity()); }

Polygon box_polygon(double x0, double y0, double x1, double y1) {
  return Polygon{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, {}};
}

World2 square_world() {
  return World2::create(Aabb2{{0, 0}, {10, 10}}, {box_polygon(4, 4, 6, 6)}, "test");
}

// Closed unit-ish box [x0,x1]^3 as 12 outward triangles.
std::vector<Triangle3> cube(const Vec3& lo, const Vec3& hi) { return test::box_triangles(lo, hi); }

World3 cube_world() {
  return World3::create(Aabb3{{-5, -5, -5}, {5, 5, 5}}, cube({0, 0, 0}, {1, 1, 1}), "test");
}

// ---- segments_intersect / segment_meets_triangle ----

TEST(SegmentsIntersect, HandBuiltCases) {
  EXPECT_TRUE(segments_intersect({0, 0}, {2, 2}, {0, 2}, {2, 0}));         // proper crossing
  EXPECT_TRUE(segments_intersect({0, 0}, {1, 1}, {1, 1}, {2, 0}));         // shared endpoint
  EXPECT_TRUE(segments_intersect({0, 0}, {2, 0}, {1, 0}, {1, 5}));         // T junction
  EXPECT_TRUE(segments_intersect({0, 0}, {2, 0}, {1, 0}, {3, 0}));         // collinear overlap
  EXPECT_FALSE(segments_intersect({0, 0}, {1, 0}, {2, 0}, {3, 0}));        // collinear, disjoint
  EXPECT_FALSE(segments_intersect({0, 0}, {2, 0}, {0, 1}, {2, 1}));        // parallel
  EXPECT_FALSE(segments_intersect({0, 0}, {2, 0}, {1, up(0.0)}, {1, 5}));  // a hair above
  EXPECT_TRUE(segments_intersect({1, 0}, {1, 0}, {0, 0}, {2, 0}));         // point on segment
  EXPECT_FALSE(segments_intersect({1, up(0.0)}, {1, up(0.0)}, {0, 0}, {2, 0}));
}

TEST(SegmentsIntersect, NearlyCollinearDecidedExactly) {
  // (0.1, 0.1)-(0.3, 0.3) vs a point of the line y = x that is not exactly on it in doubles.
  const Vec2 a(0.1, 0.1), b(0.7, 0.7);
  const Vec2 p(0.3, 0.3);
  EXPECT_TRUE(segments_intersect(a, b, p, p));
  EXPECT_FALSE(segments_intersect(a, b, Vec2(0.3, up(0.3)), Vec2(0.3, up(0.3))));
}

TEST(SegmentMeetsTriangle, HandBuiltCases) {
  const Triangle3 t{Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0)};
  EXPECT_TRUE(segment_meets_triangle({0.5, 0.5, -1}, {0.5, 0.5, 1}, t));  // interior
  EXPECT_TRUE(segment_meets_triangle({1, 0, -1}, {1, 0, 1}, t));          // through an edge
  EXPECT_TRUE(segment_meets_triangle({0, 0, -1}, {0, 0, 1}, t));          // through a vertex
  EXPECT_TRUE(segment_meets_triangle({0.5, 0.5, 0}, {0.5, 0.5, 3}, t));   // endpoint on face
  EXPECT_FALSE(segment_meets_triangle({0.5, 0.5, up(0.0)}, {0.5, 0.5, 3}, t));
  EXPECT_FALSE(segment_meets_triangle({1.5, 1.5, -1}, {1.5, 1.5, 1}, t));  // beyond hypotenuse
  EXPECT_TRUE(segment_meets_triangle({1, 1, -1}, {1, 1, 1}, t));           // on hypotenuse
  EXPECT_FALSE(segment_meets_triangle({1, up(1.0), -1}, {1, up(1.0), 1}, t));
  EXPECT_FALSE(segment_meets_triangle({0.5, 0.5, 1}, {0.6, 0.5, 2}, t));  // same side
  // Coplanar: crossing an edge, inside, outside, touching a vertex.
  EXPECT_TRUE(segment_meets_triangle({-1, 1, 0}, {3, 1, 0}, t));
  EXPECT_TRUE(segment_meets_triangle({0.2, 0.2, 0}, {0.3, 0.4, 0}, t));
  EXPECT_FALSE(segment_meets_triangle({-1, -1, 0}, {-1, 3, 0}, t));
  EXPECT_TRUE(segment_meets_triangle({-1, 2, 0}, {1, 2, 0}, t));
  EXPECT_FALSE(segment_meets_triangle({-1, up(2.0), 0}, {1, up(2.0), 0}, t));
}

// ---- distances ----

TEST(SegmentDistance, TwoDimensionalBoundaries) {
  // Parallel at distance exactly 1.
  EXPECT_EQ(compare_segment_segment_distance<2>({0, 0}, {4, 0}, {1, 1}, {3, 1}, 1.0), Sign::Zero);
  EXPECT_EQ(compare_segment_segment_distance<2>({0, 0}, {4, 0}, {1, 1}, {3, 1}, up(1.0)),
            Sign::Negative);
  EXPECT_EQ(compare_segment_segment_distance<2>({0, 0}, {4, 0}, {1, 1}, {3, 1}, down(1.0)),
            Sign::Positive);
  // Crossing: distance 0.
  EXPECT_EQ(compare_segment_segment_distance<2>({0, 0}, {2, 2}, {0, 2}, {2, 0}, 0.5),
            Sign::Negative);
  EXPECT_EQ(compare_segment_segment_distance<2>({0, 0}, {2, 2}, {0, 2}, {2, 0}, 0.0), Sign::Zero);
  // Endpoint to interior (3,4,5 triangle).
  EXPECT_EQ(compare_segment_segment_distance<2>({0, 0}, {0, 10}, {3, 4}, {9, 4}, 3.0), Sign::Zero);
}

TEST(SegmentDistance, ThreeDimensionalSkewInterior) {
  // x-axis segment and a y-direction segment 2 above: closest points interior to both.
  const Vec3 a(-1, 0, 0), b(1, 0, 0), c(0, -1, 2), d(0, 1, 2);
  EXPECT_EQ(compare_segment_segment_distance<3>(a, b, c, d, 2.0), Sign::Zero);
  EXPECT_EQ(compare_segment_segment_distance<3>(a, b, c, d, up(2.0)), Sign::Negative);
  EXPECT_EQ(compare_segment_segment_distance<3>(a, b, c, d, down(2.0)), Sign::Positive);
  // Shifted so the closest line points fall outside [c,d]: endpoint distance sqrt(4 + 1).
  EXPECT_EQ(compare_segment_segment_distance<3>(a, b, {0, 1, 2}, {0, 3, 2}, 2.0), Sign::Positive);
  EXPECT_EQ(compare_segment_segment_distance<3>(a, b, {0, 1, 2}, {0, 3, 2}, std::sqrt(5.0) * 0.999),
            Sign::Positive);
  EXPECT_EQ(compare_segment_segment_distance<3>(a, b, {0, 1, 2}, {0, 3, 2}, std::sqrt(5.0) * 1.001),
            Sign::Negative);
  // Intersecting.
  EXPECT_EQ(compare_segment_segment_distance<3>(a, b, {0, -1, 0}, {0, 1, 0}, 0.0), Sign::Zero);
}

TEST(PointTriangleDistance, FaceEdgeVertexRegions) {
  const Triangle3 t{Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(0, 4, 0)};
  EXPECT_EQ(compare_point_triangle_distance({1, 1, 3}, t, 3.0), Sign::Zero);  // face
  EXPECT_EQ(compare_point_triangle_distance({1, 1, 3}, t, up(3.0)), Sign::Negative);
  EXPECT_EQ(compare_point_triangle_distance({1, 1, -3}, t, down(3.0)), Sign::Positive);
  EXPECT_EQ(compare_point_triangle_distance({2, -3, 4}, t, 5.0), Sign::Zero);  // edge
  EXPECT_EQ(compare_point_triangle_distance({2, -3, 4}, t, up(5.0)), Sign::Negative);
  EXPECT_EQ(compare_point_triangle_distance({-3, -4, 0}, t, 5.0), Sign::Zero);  // vertex
  EXPECT_EQ(compare_point_triangle_distance({-3, -4, 0}, t, down(5.0)), Sign::Positive);
  EXPECT_EQ(compare_point_triangle_distance({1, 1, 0}, t, 0.0), Sign::Zero);  // on it
}

TEST(SegmentTriangleDistance, ParallelAboveAndPiercing) {
  const Triangle3 t{Vec3(0, 0, 0), Vec3(4, 0, 0), Vec3(0, 4, 0)};
  EXPECT_EQ(compare_segment_triangle_distance({-5, 1, 1}, {5, 1, 1}, t, 1.0), Sign::Zero);
  EXPECT_EQ(compare_segment_triangle_distance({-5, 1, 1}, {5, 1, 1}, t, up(1.0)), Sign::Negative);
  EXPECT_EQ(compare_segment_triangle_distance({1, 1, -1}, {1, 1, 1}, t, 0.0), Sign::Zero);
  EXPECT_EQ(compare_segment_triangle_distance({1, 1, -1}, {1, 1, 1}, t, 0.1), Sign::Negative);
  // Skew over an edge: line x = 5, z = 0 direction y passes the vertex (4,0,0) region at 1.
  EXPECT_EQ(compare_segment_triangle_distance({5, -2, 0}, {5, 2, 0}, t, 1.0), Sign::Zero);
}

// Exact rational oracle for 2D: squared segment distance, with intersection via determinants.
Q q_cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (Q(a[0]) - Q(o[0])) * (Q(b[1]) - Q(o[1])) - (Q(a[1]) - Q(o[1])) * (Q(b[0]) - Q(o[0]));
}
Q q_point_segment_sq(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Q ex = Q(b[0]) - Q(a[0]), ey = Q(b[1]) - Q(a[1]);
  const Q wx = Q(p[0]) - Q(a[0]), wy = Q(p[1]) - Q(a[1]);
  const Q ee = ex * ex + ey * ey, we = wx * ex + wy * ey;
  if (ee == 0 || we <= 0) return wx * wx + wy * wy;
  if (we >= ee) {
    const Q vx = Q(p[0]) - Q(b[0]), vy = Q(p[1]) - Q(b[1]);
    return vx * vx + vy * vy;
  }
  return (wx * wx + wy * wy) - we * we / ee;
}
bool q_proper_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  return CGAL::sign(q_cross(a, b, c)) * CGAL::sign(q_cross(a, b, d)) < 0 &&
         CGAL::sign(q_cross(c, d, a)) * CGAL::sign(q_cross(c, d, b)) < 0;
}

TEST(SegmentDistance, RandomAgainstRationalOracle2D) {
  Rng rng(7);
  int near = 0;
  for (int it = 0; it < 4000; ++it) {
    // Small integer grid coordinates make touching and collinear configurations common.
    auto pt = [&] { return Vec2(double(rng.below(7)) * 0.5, double(rng.below(7)) * 0.5); };
    const Vec2 a = pt(), b = pt(), c = pt(), d = pt();
    const double r = double(rng.below(5)) * 0.25;
    Q dist2 = std::min({q_point_segment_sq(a, c, d), q_point_segment_sq(b, c, d),
                        q_point_segment_sq(c, a, b), q_point_segment_sq(d, a, b)});
    if (q_proper_cross(a, b, c, d)) dist2 = 0;
    const CGAL::Sign want = CGAL::sign(dist2 - Q(r) * Q(r));
    near += want == CGAL::ZERO;
    EXPECT_EQ(to_int(compare_segment_segment_distance<2>(a, b, c, d, r)), int(want))
        << a.transpose() << " " << b.transpose() << " / " << c.transpose() << " " << d.transpose()
        << " r=" << r;
  }
  EXPECT_GT(near, 50);  // the boundary case is really exercised
}

// Sampled double distance between a segment and a triangle (an upper bound that converges).
double sampled_distance(const Vec3& a, const Vec3& b, const Triangle3& t) {
  double best = std::numeric_limits<double>::infinity();
  const int n = 60;
  for (int i = 0; i <= n; ++i) {
    const Vec3 p = a + (b - a) * (double(i) / n);
    for (int u = 0; u <= n; ++u)
      for (int v = 0; u + v <= n; ++v) {
        const Vec3 q = t[0] + (t[1] - t[0]) * (double(u) / n) + (t[2] - t[0]) * (double(v) / n);
        best = std::min(best, (p - q).norm());
      }
  }
  return best;
}

TEST(SegmentTriangleDistance, RandomAgainstSampling3D) {
  Rng rng(11);
  int checked = 0;
  for (int it = 0; it < 150; ++it) {
    auto pt = [&] { return Vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2)); };
    const Triangle3 t{pt(), pt(), pt()};
    const Vec3 a = pt(), b = pt();
    const double r = rng.uniform(0, 1.5);
    const double s = sampled_distance(a, b, t);  // >= true distance, within ~0.2 of it
    const Sign got = compare_segment_triangle_distance(a, b, t, r);
    if (s < r) {
      EXPECT_EQ(got, Sign::Negative);
      ++checked;
    } else if (s - 0.25 > r) {
      EXPECT_EQ(got, Sign::Positive);
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

// ---- bounds, occupancy, swept clearance ----

TEST(ShrunkBounds, ExactAtTheBoundary) {
  const Aabb2 b{{0, 0}, {10, 10}};
  EXPECT_TRUE(inside_shrunk_bounds<2>(b, {0.5, 9.5}, 0.5));
  EXPECT_FALSE(inside_shrunk_bounds<2>(b, {down(0.5), 5}, 0.5));
  EXPECT_FALSE(inside_shrunk_bounds<2>(b, {5, up(9.5)}, 0.5));
  // x - lo rounds to exactly r in doubles, but is smaller: 1 + 2^-52 - 2^-54 < 1 + 2^-52.
  const double x = up(1.0), lo = 0x1p-54;
  ASSERT_EQ(x - lo, x);  // the naive test would accept
  EXPECT_FALSE(inside_shrunk_bounds<2>(Aabb2{{lo, lo}, {10, 10}}, {x, 5}, x));
  EXPECT_TRUE(inside_shrunk_bounds<2>(Aabb2{{0, 0}, {10, 10}}, {x, 5}, x));
}

TEST(Occupancy, BoundariesAreFree) {
  const World2 w = square_world();  // obstacle [4,6]^2, bounds [0,10]^2
  const std::vector<Vec2> robots{{1, 1}, {1, 3}};
  PointGrid<2> bodies;
  bodies.build(robots);
  const double r = 1.0;
  // Clearance exactly r from the obstacle edge x = 4 is free; any closer is not.
  EXPECT_EQ(occupancy(w, bodies, {3, 5}, r, {}), Occupancy::Free);
  EXPECT_EQ(occupancy(w, bodies, {up(3.0), 5}, r, {}), Occupancy::Obstacle);
  // Corner (4,6) at distance exactly 1 along (-3/5, 4/5): (3.4, 6.8) is not representable,
  // (4 - 0.75, 6 + 1) is at distance 1.25.
  EXPECT_EQ(occupancy(w, bodies, {3.25, 7}, r, {}), Occupancy::Free);
  EXPECT_EQ(occupancy(w, bodies, {3.25, 7}, 1.25, {}), Occupancy::Free);
  EXPECT_EQ(occupancy(w, bodies, {3.25, 7}, up(1.25), {}), Occupancy::Obstacle);
  EXPECT_EQ(occupancy(w, bodies, {5, 5}, r, {}), Occupancy::Obstacle);  // inside
  // Bounds: exactly r from the wall.
  EXPECT_EQ(occupancy(w, bodies, {9, 9}, r, {}), Occupancy::Free);
  EXPECT_EQ(occupancy(w, bodies, {up(9.0), 9}, r, {}), Occupancy::OutsideBounds);
  // Robots: distance exactly 2r from robot 0 at (1,1) is free; closer is not; self excluded.
  EXPECT_EQ(occupancy(w, bodies, {3, 1}, r, {}), Occupancy::Free);
  EXPECT_EQ(occupancy(w, bodies, {down(3.0), 1}, r, {}), Occupancy::Robot);
  const int self[] = {0};
  EXPECT_EQ(occupancy(w, bodies, {1, 1.5}, r, self), Occupancy::Robot);  // 1.5 from robot 1
  const int both[] = {0, 1};
  EXPECT_EQ(occupancy(w, bodies, {1, 2}, r, both), Occupancy::Free);
}

TEST(Occupancy, ThreeDimensionalExactFace) {
  const World3 w = cube_world();
  const PointGrid<3> none;  // no robots
  EXPECT_EQ(occupancy(w, none, {0.5, 0.5, 1.5}, 0.5, {}), Occupancy::Free);
  EXPECT_EQ(occupancy(w, none, {0.5, 0.5, down(1.5)}, 0.5, {}), Occupancy::Obstacle);
  EXPECT_EQ(occupancy(w, none, {0.5, 0.5, 0.5}, 0.1, {}), Occupancy::Obstacle);  // inside
  EXPECT_EQ(occupancy(w, none, {4.5, 0, 0}, 0.5, {}), Occupancy::Free);
  EXPECT_EQ(occupancy(w, none, {up(4.5), 0, 0}, 0.5, {}), Occupancy::OutsideBounds);
}

TEST(SweptClear, PassingACornerAtExactlyR) {
  const World2 w = square_world();
  // Horizontal pass under the obstacle's bottom edge y = 4 at distance exactly 1.
  EXPECT_TRUE(swept_clear(w, {1, 3}, {9, 3}, 1.0));
  EXPECT_FALSE(swept_clear(w, {1, up(3.0)}, {9, up(3.0)}, 1.0));
  // Only the corner (6,4) is near this segment; the closest point is the end (7,3): sqrt(2).
  EXPECT_TRUE(swept_clear(w, {8, 2}, {7, 3}, 1.4));
  EXPECT_FALSE(swept_clear(w, {8, 2}, {7, 3}, 1.42));
  // Through the obstacle, and the bounds rule.
  EXPECT_FALSE(swept_clear(w, {1, 5}, {9, 5}, 0.1));
  EXPECT_TRUE(swept_clear(w, {1, 1}, {9, 1}, 1.0));
  EXPECT_FALSE(swept_clear(w, {1, 1}, {9, down(1.0)}, 1.0));
  // r = 0: touching a closed obstacle is not clear.
  EXPECT_FALSE(swept_clear(w, {1, 4}, {9, 4}, 0.0));
  EXPECT_TRUE(swept_clear(w, {1, down(4.0)}, {9, down(4.0)}, 0.0));
}

TEST(SweptClear, SegmentInsideAnObstacleIsNotClear) {
  const World2 w = World2::create(Aabb2{{0, 0}, {10, 10}}, {box_polygon(1, 1, 9, 9)}, "test");
  EXPECT_FALSE(swept_clear(w, {4, 4}, {6, 6}, 0.5));
  EXPECT_FALSE(segment_touches_obstacle(w, {0.5, 0.5}, {0.5, 9.5}));
  EXPECT_TRUE(segment_touches_obstacle(w, {4, 4}, {6, 6}));
  EXPECT_FALSE(segment_touches_obstacle(w, {0.5, 1}, {0.5, 1}));
  EXPECT_TRUE(segment_touches_obstacle(w, {0.5, 0.5}, {1, 1}));
}

TEST(SweptClear, HoleIsFreeSpace) {
  Polygon ring = box_polygon(0, 0, 10, 10);
  ring.holes.push_back({{3, 3}, {3, 7}, {7, 7}, {7, 3}});  // CW
  const World2 w = World2::create(Aabb2{{-1, -1}, {11, 11}}, {ring}, "test");
  EXPECT_TRUE(swept_clear(w, {4, 5}, {6, 5}, 1.0));
  EXPECT_FALSE(swept_clear(w, {4, 5}, {6, 5}, up(1.0)));
  EXPECT_FALSE(swept_clear(w, {5, 5}, {5, 8}, 0.5));
}

TEST(SweptClear, ThreeDimensionalOverTheCube) {
  const World3 w = cube_world();
  EXPECT_TRUE(swept_clear(w, {0.5, -3, 1.5}, {0.5, 3, 1.5}, 0.5));  // face at exactly r
  EXPECT_FALSE(swept_clear(w, {0.5, -3, 1.5}, {0.5, 3, 1.5}, up(0.5)));
  // Past the edge x = 1, z = 1 at distance exactly 0.625 (offsets 0.375 and 0.5).
  EXPECT_TRUE(swept_clear(w, {1.375, -3, 1.5}, {1.375, 3, 1.5}, 0.625));
  EXPECT_FALSE(swept_clear(w, {1.375, -3, 1.5}, {1.375, 3, 1.5}, up(0.625)));
  EXPECT_FALSE(swept_clear(w, {0.5, 0.5, 0.5}, {0.6, 0.6, 0.6}, 0.01));  // inside the solid
  EXPECT_TRUE(segment_touches_obstacle(w, {-1, 0.5, 0.5}, {2, 0.5, 0.5}));
  EXPECT_TRUE(segment_touches_obstacle(w, {-1, 1, 1}, {2, 1, 1}));  // along an edge
  EXPECT_FALSE(segment_touches_obstacle(w, {-1, 1, up(1.0)}, {2, 1, up(1.0)}));
}

// Random swept clearance against the brute force over every obstacle edge (no grid).
TEST(SweptClear, RandomMatchesBruteForce) {
  std::vector<Polygon> obs;
  Rng rng(3);
  for (int k = 0; k < 40; ++k) {
    const double x = double(rng.below(18)), y = double(rng.below(18));
    obs.push_back(box_polygon(x, y, x + 1 + double(rng.below(2)), y + 1));
  }
  const World2 w = World2::create(Aabb2{{0, 0}, {20, 20}}, obs, "test");
  int clear = 0;
  for (int it = 0; it < 3000; ++it) {
    const Vec2 a(double(rng.below(41)) * 0.5, double(rng.below(41)) * 0.5);
    const Vec2 b(double(rng.below(41)) * 0.5, double(rng.below(41)) * 0.5);
    const double r = double(rng.below(4)) * 0.25;
    bool want = inside_shrunk_bounds<2>(w.bounds(), a, r) &&
                inside_shrunk_bounds<2>(w.bounds(), b, r) && !w.in_obstacle(a);
    for (const Segment2& s : w.segments())
      if (segments_intersect(a, b, s.a, s.b) ||
          compare_segment_segment_distance<2>(a, b, s.a, s.b, r) == Sign::Negative)
        want = false;
    clear += want;
    EXPECT_EQ(swept_clear(w, a, b, r), want) << a.transpose() << " -> " << b.transpose();
  }
  EXPECT_GT(clear, 100);
  EXPECT_LT(clear, 2900);
}

}  // namespace
}  // namespace ripsnav
