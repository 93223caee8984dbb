#include "geometry/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace ripsnav {
namespace {

Polygon poly(std::vector<Vec2> outer, std::vector<std::vector<Vec2>> holes = {}) {
  return {std::move(outer), std::move(holes)};
}

const Aabb2 kBox{Vec2(-10, -10), Vec2(10, 10)};

WorldIssue issue_of(const Aabb2& b, std::vector<Polygon> obs) {
  try {
    World2::create(b, std::move(obs), "t");
  } catch (const WorldError& e) {
    return e.issue;
  }
  ADD_FAILURE() << "no WorldError";
  return WorldIssue::TooLarge;
}

TEST(World2, NormalisesRings) {
  // CW outer with a closing duplicate and a repeated vertex; CCW hole.
  const World2 w =
      World2::create(kBox,
                     {poly({Vec2(0, 0), Vec2(0, 4), Vec2(0, 4), Vec2(4, 4), Vec2(4, 0), Vec2(0, 0)},
                           {{Vec2(1, 1), Vec2(3, 1), Vec2(3, 3), Vec2(1, 3)}})},
                     "src", 0.5);
  const Polygon& p = w.obstacles().at(0);
  EXPECT_EQ(p.outer, (std::vector<Vec2>{Vec2(4, 0), Vec2(4, 4), Vec2(0, 4), Vec2(0, 0)}));
  EXPECT_EQ(p.holes.at(0), (std::vector<Vec2>{Vec2(1, 3), Vec2(3, 3), Vec2(3, 1), Vec2(1, 1)}));
  EXPECT_EQ(w.source(), "src");
  EXPECT_EQ(w.occupied_fraction(), 0.5);
  ASSERT_EQ(w.segments().size(), 8u);
  EXPECT_EQ(w.segments()[0].a, Vec2(4, 0));
  EXPECT_EQ(w.segments()[0].b, Vec2(4, 4));
  EXPECT_EQ(w.segments()[3].b, Vec2(4, 0));  // closing edge
  EXPECT_EQ(w.segments()[4].ring, 1u);
  EXPECT_EQ(w.segments()[4].a, Vec2(1, 3));
  EXPECT_EQ(w.segments()[7].index, 3u);
  EXPECT_EQ(w.obstacle_boxes()[0].min, Vec2(0, 0));
  EXPECT_EQ(w.obstacle_boxes()[0].max, Vec2(4, 4));
  const auto bs = w.bounds_segments();
  EXPECT_EQ(bs[0][0], Vec2(-10, -10));
  EXPECT_EQ(bs[0][1], Vec2(10, -10));
  EXPECT_EQ(bs[2][0], Vec2(10, 10));
  EXPECT_EQ(bs[3][1], Vec2(-10, -10));
}

TEST(World2, RefusesBadInput) {
  const Polygon tri = poly({Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)});
  EXPECT_EQ(issue_of({Vec2(0, 0), Vec2(0, 1)}, {}), WorldIssue::BadBounds);
  EXPECT_EQ(issue_of({Vec2(0, 0), Vec2(std::nan(""), 1)}, {}), WorldIssue::BadBounds);
  EXPECT_EQ(issue_of({Vec2(0, 0), Vec2(2e12, 1)}, {}), WorldIssue::BadBounds);
  EXPECT_EQ(issue_of(kBox, {tri, poly({Vec2(0, 0), Vec2(1, 0), Vec2(1, 0), Vec2(0, 0)})}),
            WorldIssue::TooFewVertices);
  EXPECT_EQ(issue_of(kBox, {poly({Vec2(0, 0), Vec2(1, 1), Vec2(2, 2)})}),
            WorldIssue::DegenerateRing);
  EXPECT_EQ(issue_of(kBox, {poly({Vec2(0, 0), Vec2(INFINITY, 0), Vec2(0, 1)})}),
            WorldIssue::NonFiniteVertex);
  EXPECT_EQ(issue_of(kBox, {poly(tri.outer, {{Vec2(0.1, 0.1), Vec2(0.2, 0.1)}})}),
            WorldIssue::TooFewVertices);
  try {
    World2::create(kBox, {tri, poly(tri.outer, {{Vec2(0.1, 0.1), Vec2(0.2, 0.2), Vec2(0.3, 0.3)}})},
                   "t");
    ADD_FAILURE();
  } catch (const WorldError& e) {
    EXPECT_EQ(e.issue, WorldIssue::DegenerateRing);
    EXPECT_EQ(e.element, 1u);
    EXPECT_EQ(e.ring, 1u);
  }
}

// |x| + |y| <= 2: vertices on the axes, so rays from lattice points run through vertices.
PointLocation diamond_oracle(const Vec2& p) {
  const double s = std::abs(p.x()) + std::abs(p.y());  // exact on the 1/4 lattice
  return s < 2 ? PointLocation::Inside : s == 2 ? PointLocation::Boundary : PointLocation::Outside;
}

// U shape: [0,3]^2 without (1,2) x (1,3].
PointLocation u_oracle(const Vec2& p) {
  const double x = p.x(), y = p.y();
  const bool in = x >= 0 && x <= 3 && y >= 0 && y <= 3 && !(x > 1 && x < 2 && y > 1);
  const bool interior = x > 0 && x < 3 && y > 0 && y < 3 && !(x >= 1 && x <= 2 && y >= 1);
  return interior ? PointLocation::Inside : in ? PointLocation::Boundary : PointLocation::Outside;
}

TEST(World2, LocateOnLatticesWithVertexRays) {
  const World2 diamond =
      World2::create(kBox, {poly({Vec2(2, 0), Vec2(0, 2), Vec2(-2, 0), Vec2(0, -2)})}, "d");
  const World2 u = World2::create(kBox,
                                  {poly({Vec2(0, 0), Vec2(3, 0), Vec2(3, 3), Vec2(2, 3), Vec2(2, 1),
                                         Vec2(1, 1), Vec2(1, 3), Vec2(0, 3)})},
                                  "u");
  for (int i = -14; i <= 14; ++i)
    for (int j = -14; j <= 14; ++j) {
      const Vec2 p(i / 4.0, j / 4.0);
      ASSERT_EQ(diamond.locate(p), diamond_oracle(p)) << p.transpose();
      ASSERT_EQ(u.locate(p), u_oracle(p)) << p.transpose();
      EXPECT_EQ(u.in_obstacle(p), u_oracle(p) != PointLocation::Outside);
    }
}

TEST(World2, HolesAndOverlaps) {
  const World2 w = World2::create(kBox,
                                  {poly({Vec2(0, 0), Vec2(4, 0), Vec2(4, 4), Vec2(0, 4)},
                                        {{Vec2(1, 1), Vec2(1, 3), Vec2(3, 3), Vec2(3, 1)}}),
                                   poly({Vec2(2, 2), Vec2(5, 2), Vec2(5, 5), Vec2(2, 5)})},
                                  "h");
  EXPECT_EQ(w.locate(Vec2(0.5, 0.5)), PointLocation::Inside);
  EXPECT_EQ(w.locate(Vec2(1.5, 1.5)), PointLocation::Outside);  // in the hole
  EXPECT_EQ(w.locate(Vec2(1, 2)), PointLocation::Boundary);     // hole edge
  EXPECT_EQ(w.locate(Vec2(3, 1)), PointLocation::Boundary);     // hole vertex
  EXPECT_EQ(w.locate(Vec2(2.5, 2.5)), PointLocation::Inside);   // hole covered by the other
  EXPECT_EQ(w.locate(Vec2(2, 2.5)), PointLocation::Boundary);   // boundary of the second only
  EXPECT_EQ(w.locate(Vec2(3.5, 2)), PointLocation::Inside);     // boundary of 2nd, inside 1st
  EXPECT_EQ(w.locate(Vec2(6, 6)), PointLocation::Outside);
  EXPECT_TRUE(w.in_free_space(Vec2(1.5, 1.5)));
  EXPECT_FALSE(w.in_free_space(Vec2(0.5, 0.5)));
  EXPECT_FALSE(w.in_free_space(Vec2(11, 0)));
  EXPECT_TRUE(w.in_free_space(Vec2(10, -10)));  // closed bounds
  EXPECT_EQ(locate_in_polygon(w.obstacles()[0], Vec2(2.5, 2.5)), PointLocation::Outside);
}

TEST(World2, NearQueriesAreSupersetsSortedAndUnique) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> c(-9, 9), s(0.01, 2);
  std::vector<Polygon> obs;
  for (int k = 0; k < 300; ++k) {
    const Vec2 o(c(rng), c(rng));
    const double a = s(rng), b = s(rng);
    obs.push_back(poly({o, o + Vec2(a, 0), o + Vec2(0, b)}));
  }
  obs.push_back(poly({Vec2(-30, -30), Vec2(30, -30), Vec2(0, 30)}));  // beyond the bounds
  const World2 w = World2::create(kBox, obs, "r");
  std::vector<std::uint32_t> got;
  for (int q = 0; q < 300; ++q) {
    const Vec2 lo(c(rng) * 1.5, c(rng) * 1.5);
    const Aabb2 box{lo, lo + Vec2(s(rng), s(rng))};
    w.segments_near(box, got);
    EXPECT_TRUE(std::is_sorted(got.begin(), got.end()));
    EXPECT_EQ(std::adjacent_find(got.begin(), got.end()), got.end());
    for (std::uint32_t i = 0; i < w.segments().size(); ++i) {
      const Segment2& sg = w.segments()[i];
      if (Aabb2{sg.a.cwiseMin(sg.b), sg.a.cwiseMax(sg.b)}.overlaps(box)) {
        EXPECT_TRUE(std::binary_search(got.begin(), got.end(), i)) << q << " " << i;
      }
    }
    w.obstacles_near(box, got);
    for (std::uint32_t i = 0; i < w.obstacles().size(); ++i)
      if (w.obstacle_boxes()[i].overlaps(box)) {
        EXPECT_TRUE(std::binary_search(got.begin(), got.end(), i)) << q << " " << i;
      }
  }
}

TEST(UniformGrid, FlatBoxesAndNoItems) {
  const Aabb2 flat{Vec2(0, 0), Vec2(10, 0)};
  const std::vector<Aabb2> items = {{Vec2(1, 0), Vec2(2, 0)}, {Vec2(8, 0), Vec2(9, 0)}};
  const UniformGrid<2> g(flat, items);
  std::vector<std::uint32_t> out;
  g.query(Vec2(1.5, 0), out);
  EXPECT_TRUE(std::find(out.begin(), out.end(), 0u) != out.end());
  g.query(Aabb2{Vec2(-100, -100), Vec2(100, 100)}, out);
  EXPECT_EQ(out, (std::vector<std::uint32_t>{0, 1}));
  const UniformGrid<3> empty(Aabb3{Vec3(0, 0, 0), Vec3(1, 1, 1)}, {});
  std::vector<std::uint32_t> none;
  empty.query(Vec3(0.5, 0.5, 0.5), none);
  EXPECT_TRUE(none.empty());
}

TEST(World3, TrianglePredicates) {
  const Triangle3 t{Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0)};
  EXPECT_FALSE(is_degenerate(t));
  EXPECT_TRUE(is_degenerate({Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(3, 3, 3)}));
  EXPECT_TRUE(is_degenerate({Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(3, 3, 3)}));
  EXPECT_TRUE(on_triangle(t, Vec3(0.5, 0.5, 0)));
  EXPECT_TRUE(on_triangle(t, Vec3(1, 1, 0)));  // hypotenuse
  EXPECT_TRUE(on_triangle(t, Vec3(2, 0, 0)));
  EXPECT_FALSE(on_triangle(t, Vec3(1.5, 1, 0)));
  EXPECT_FALSE(on_triangle(t, Vec3(0.5, 0.5, 1e-300)));
  // A vertical triangle (its xy projection is degenerate).
  const Triangle3 v{Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(0, 0, 1)};
  EXPECT_TRUE(on_triangle(v, Vec3(0.25, 0.25, 0.5)));
  EXPECT_FALSE(on_triangle(v, Vec3(0.5, 0.5, 0.75)));
  // Collinear "triangle": its edges.
  const Triangle3 c{Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(3, 3, 3)};
  EXPECT_TRUE(on_triangle(c, Vec3(2, 2, 2)));
  EXPECT_FALSE(on_triangle(c, Vec3(4, 4, 4)));
}

TEST(World3, CreateValidatesAndGroups) {
  const Aabb3 box{Vec3(-5, -5, -5), Vec3(5, 5, 5)};
  auto issue = [&](std::vector<Triangle3> tris) {
    try {
      World3::create(box, std::move(tris), "t");
    } catch (const WorldError& e) {
      return e.issue;
    }
    return WorldIssue::TooLarge;
  };
  EXPECT_EQ(issue({{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)}}), WorldIssue::DegenerateTriangle);
  EXPECT_EQ(issue({{Vec3(0, 0, 0), Vec3(NAN, 0, 0), Vec3(2, 1, 0)}}), WorldIssue::NonFiniteVertex);
  try {
    World3::create({Vec3(0, 0, 0), Vec3(1, 1, 0)}, {}, "t");
    ADD_FAILURE();
  } catch (const WorldError& e) {
    EXPECT_EQ(e.issue, WorldIssue::BadBounds);
  }
  // Two separate triangles, the second given first in a shuffled soup: order by first triangle.
  const Triangle3 a{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  const Triangle3 b{Vec3(3, 0, 0), Vec3(4, 0, 0), Vec3(3, 1, 0)};
  const Triangle3 a2{Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  const World3 w = World3::create(box, {a, b, a2}, "t");
  EXPECT_EQ(w.triangles(), (std::vector<Triangle3>{a, a2, b}));
  ASSERT_EQ(w.components().size(), 2u);
  EXPECT_EQ(w.components()[0].count, 2u);
  EXPECT_EQ(w.components()[0].boundary_edges, 4u);
  EXPECT_EQ(w.components()[1].first, 2u);
  EXPECT_EQ(w.components()[1].boundary_edges, 3u);
  EXPECT_FALSE(w.components()[0].closed);
  EXPECT_EQ(w.locate(Vec3(0.5, 0.5, 0)), PointLocation::Boundary);
  EXPECT_EQ(w.locate(Vec3(0.5, 0.5, 0.1)), PointLocation::Outside);
  // Three triangles on one edge: non-manifold.
  const World3 fan = World3::create(box,
                                    {{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)},
                                     {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, -1, 0)},
                                     {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1)}},
                                    "fan");
  EXPECT_EQ(fan.components()[0].nonmanifold_edges, 1u);
  EXPECT_FALSE(fan.components()[0].closed);
}

// Closed tetrahedron with vertices on the axes: inside iff x, y, z > 0 and x + y + z < 1.
TEST(World3, TetrahedronLocateOnLattice) {
  const Vec3 o(0, 0, 0), x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  const World3 w = World3::create({Vec3(-1, -1, -1), Vec3(2, 2, 2)},
                                  {{o, y, x}, {o, x, z}, {o, z, y}, {x, y, z}}, "tet");
  ASSERT_TRUE(w.all_closed());
  for (int i = -2; i <= 10; ++i)
    for (int j = -2; j <= 10; ++j)
      for (int k = -2; k <= 10; ++k) {
        const Vec3 p(i / 8.0, j / 8.0, k / 8.0);
        const int s = i + j + k;
        const bool in_closed = i >= 0 && j >= 0 && k >= 0 && s <= 8;
        const bool interior = i > 0 && j > 0 && k > 0 && s < 8;
        const PointLocation want = interior    ? PointLocation::Inside
                                   : in_closed ? PointLocation::Boundary
                                               : PointLocation::Outside;
        ASSERT_EQ(w.locate(p), want) << p.transpose();
      }
  std::vector<std::uint32_t> near;
  w.triangles_near({Vec3(0.9, -0.1, -0.1), Vec3(1.1, 0.1, 0.1)}, near);
  for (std::uint32_t t : {0u, 1u, 3u})  // the triangles through x
    EXPECT_TRUE(std::binary_search(near.begin(), near.end(), t));
}

}  // namespace
}  // namespace ripsnav
