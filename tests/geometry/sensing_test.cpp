// Line of sight, sensing graph and motion-clear edges. Hand-built cases sit exactly on the
// decision boundaries (touching is blocked, a hair away is clear) far below float resolution,
// so an answer taken from Embree's float hits without the exact re-check would fail them.
// Seeded random worlds on a half-integer grid (rays along edges and through corners everywhere)
// are compared with a brute-force exact reference.
#include "geometry/sensing.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"
#include "tests/geometry/box_triangles.hpp"

namespace ripsnav {
namespace {

double up(double x) { return std::nextafter(x, std::numeric_limits<double>::infinity()); }
double down(double x) { return std::nextafter(x, -std::numeric_limits<double>::infinity()); }

Polygon box_polygon(double x0, double y0, double x1, double y1) {
  return Polygon{{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, {}};
}

World2 empty_world() { return World2::create(Aabb2{{-20, -20}, {20, 20}}, {}, "empty"); }

std::vector<Triangle3> cube(const Vec3& lo, const Vec3& hi) { return test::box_triangles(lo, hi); }

// Brute-force exact reference: every obstacle element and every other robot, no grids.
bool reference_los(const World2& w, const std::vector<Vec2>& c, int i, int j, double r) {
  if (w.locate(c[i]) != PointLocation::Outside) return false;
  for (const Segment2& s : w.segments())
    if (segments_intersect(c[i], c[j], s.a, s.b)) return false;
  for (int k = 0; k < int(c.size()); ++k)
    if (k != i && k != j &&
        compare_point_segment_distance<2>(c[k], c[i], c[j], r) != Sign::Positive)
      return false;
  return true;
}
bool reference_los(const World3& w, const std::vector<Vec3>& c, int i, int j, double r) {
  if (w.locate(c[i]) != PointLocation::Outside) return false;
  for (const Triangle3& t : w.triangles())
    if (segment_meets_triangle(c[i], c[j], t)) return false;
  for (int k = 0; k < int(c.size()); ++k)
    if (k != i && k != j &&
        compare_point_segment_distance<3>(c[k], c[i], c[j], r) != Sign::Positive)
      return false;
  return true;
}

template <int D>
std::vector<Edge> pairs_within(const std::vector<Vec<D>>& c, double R) {
  std::vector<Edge> e;
  for (int i = 0; i < int(c.size()); ++i)
    for (int j = i + 1; j < int(c.size()); ++j)
      if (within<D>(c[i], c[j], R)) e.push_back({i, j});
  return e;
}

// ---- robots occluding robots ----

TEST(LineOfSight, MiddleRobotBlocksOuterPair) {
  const World2 w = empty_world();
  SensingScene2 scene(w, 0.5);
  std::vector<Vec2> c{{0, 0}, {2, 0}, {4, 0}};
  scene.update_robots(c);
  EXPECT_FALSE(scene.line_of_sight(0, 2));
  EXPECT_FALSE(scene.line_of_sight(2, 0));
  EXPECT_TRUE(scene.line_of_sight(0, 1));  // own spheres filtered, the ray starts inside them
  EXPECT_TRUE(scene.line_of_sight(1, 0));
  EXPECT_TRUE(scene.line_of_sight(1, 2));
  // Off the segment by exactly r: the closed body touches it, still blocked.
  c[1] = {2, 0.5};
  scene.update_robots(c);
  EXPECT_FALSE(scene.line_of_sight(0, 2));
  EXPECT_FALSE(scene.line_of_sight(2, 0));
  // Slightly more than r, far below float resolution: clear, both directions.
  for (double y : {up(0.5), 0.5 + 1e-12, 0.5 + 1e-9, 0.5 + 1e-6, 0.75}) {
    c[1] = {2, y};
    scene.update_robots(c);
    EXPECT_TRUE(scene.line_of_sight(0, 2)) << y;
    EXPECT_TRUE(scene.line_of_sight(2, 0)) << y;
  }
  for (double y : {down(0.5), 0.5 - 1e-12, 0.5 - 1e-6, 0.25, 0.0}) {
    c[1] = {2, -y};
    scene.update_robots(c);
    EXPECT_FALSE(scene.line_of_sight(0, 2)) << y;
    EXPECT_FALSE(scene.line_of_sight(2, 0)) << y;
  }
}

TEST(LineOfSight, RobotsFarOutsideTheWorldScale) {
  // Float spacing near 1e6 is 1/16: the segment's float image moves down by 0.015 and the
  // blocking robot's up by 0.0175, so in float the exactly touching body looks 0.03 away.
  const World2 w = World2::create(Aabb2{{0, 0}, {10, 10}}, {}, "small");
  const double y0 = 1e6 + 0.14, yk = 1e6 + 0.67;
  const double r = yk - y0;  // exact (Sterbenz)
  SensingScene2 scene(w, r);
  std::vector<Vec2> c{{1e6, y0}, {1e6 + 4, y0}, {1e6 + 2, yk}};
  ASSERT_EQ(compare_point_segment_distance<2>(c[2], c[0], c[1], r), Sign::Zero);
  scene.update_robots(c);
  EXPECT_FALSE(scene.line_of_sight(0, 1));  // touching at exactly r
  EXPECT_FALSE(scene.line_of_sight(1, 0));
  c[2][1] = up(yk);
  scene.update_robots(c);
  EXPECT_TRUE(scene.line_of_sight(0, 1));
}

TEST(LineOfSight, PointRobotsAndChangingCounts) {
  const World2 w = empty_world();
  SensingScene2 scene(w, 0.0);
  std::vector<Vec2> c{{0, 0}, {0.3, 0.3}, {0.7, 0.7}};
  scene.update_robots(c);
  EXPECT_FALSE(scene.line_of_sight(0, 2));  // robot 1 lies exactly on the segment
  c[1] = {0.3, up(0.3)};
  scene.update_robots(c);
  EXPECT_TRUE(scene.line_of_sight(0, 2));
  c.push_back({5, 5});
  c.push_back({-5, 5});
  scene.update_robots(c);
  EXPECT_EQ(scene.robot_count(), 5);
  EXPECT_TRUE(scene.line_of_sight(3, 4));
  EXPECT_FALSE(scene.line_of_sight(0, 3));  // robot 2 lies on the diagonal
  EXPECT_TRUE(scene.line_of_sight(0, 4));
  scene.update_robots({});
  EXPECT_EQ(scene.robot_count(), 0);
  scene.update_robots(std::vector<Vec2>{{0, 0}, {1, 0}});
  EXPECT_TRUE(scene.line_of_sight(0, 1));
}

// ---- obstacles ----

// Corner (5,5) of an obstacle on the far side of the diagonal y = x, shifted by delta.
TEST(LineOfSight, GrazingObstacleCorner) {
  const std::vector<Vec2> c{{0, 0}, {10, 10}};
  for (double delta : {0.0, 1e-13, 1e-9, 5e-6, 1e-2, -1e-13}) {
    for (int side = 0; side < 2; ++side) {
      // side 0: below the diagonal, corner (5 + delta, 5); side 1: above, corner (5 - delta, 5).
      const Polygon p =
          side == 0 ? box_polygon(5 + delta, 3, 7, 5) : box_polygon(3, 5, 5 - delta, 7);
      const World2 w = World2::create(Aabb2{{-1, -1}, {11, 11}}, {p}, "corner");
      SensingScene2 scene(w, 0.1);
      scene.update_robots(c);
      const bool want = delta > 0;
      EXPECT_EQ(scene.line_of_sight(0, 1), want) << delta << " side " << side;
      EXPECT_EQ(scene.line_of_sight(1, 0), want) << delta << " side " << side;
      ASSERT_EQ(reference_los(w, c, 0, 1, 0.1), want);
    }
  }
}

TEST(LineOfSight, AlongAnObstacleEdge) {
  const World2 w = World2::create(Aabb2{{-1, -1}, {11, 11}}, {box_polygon(4, 1, 6, 3)}, "edge");
  SensingScene2 scene(w, 0.2);
  for (double y : {3.0, up(3.0), 3 + 1e-12, 1.0, down(1.0)}) {
    const std::vector<Vec2> c{{0, y}, {10, y}};
    scene.update_robots(c);
    const bool want = y > 3 || y < 1;
    EXPECT_EQ(scene.line_of_sight(0, 1), want) << y;
    EXPECT_EQ(scene.line_of_sight(1, 0), want) << y;
  }
}

TEST(LineOfSight, EndpointsTouchingObstacles) {
  // Robot centres on an obstacle boundary or inside it (invalid placements) are still decided
  // exactly; these exercise the flagged, grid-checked path.
  const World2 w = World2::create(Aabb2{{-1, -1}, {11, 11}}, {box_polygon(4, 4, 6, 6)}, "touch");
  SensingScene2 scene(w, 0.0);
  const std::vector<Vec2> c{{4, 5}, {0, 5}, {5, 5}, {down(4.0), 5}, {0, 0}};
  scene.update_robots(c);
  EXPECT_FALSE(scene.line_of_sight(0, 1));  // starts on the boundary
  EXPECT_FALSE(scene.line_of_sight(2, 1));  // starts inside
  EXPECT_TRUE(scene.line_of_sight(3, 1));   // a hair outside, looking away
  EXPECT_TRUE(scene.line_of_sight(3, 4));
  EXPECT_FALSE(scene.line_of_sight(3, 2));
}

TEST(LineOfSight, VisibleWithExclusions) {
  const World2 w = World2::create(Aabb2{{-1, -1}, {11, 11}}, {box_polygon(4, 4, 6, 6)}, "vis");
  SensingScene2 scene(w, 0.5);
  const std::vector<Vec2> c{{0, 0}, {2, 0}};
  scene.update_robots(c);
  const int only0[] = {0};
  const int both[] = {0, 1};
  EXPECT_FALSE(scene.visible(c[0], Vec2(4, 0), only0));  // robot 1's body is in the way
  EXPECT_TRUE(scene.visible(c[0], Vec2(4, 0), both));
  EXPECT_TRUE(scene.visible(c[0], Vec2(0, 10), only0));
  EXPECT_FALSE(scene.visible(Vec2(0, 5), Vec2(10, 5), {}));  // through the obstacle
  EXPECT_FALSE(scene.visible(Vec2(0, 6), Vec2(10, 6), {}));  // along its top edge
  EXPECT_TRUE(scene.visible(Vec2(0, up(6.0)), Vec2(10, up(6.0)), {}));
}

// Obstacle vertices exactly on the segment whose float images fall off the float ray: only
// the padding at vertices (re-checked exactly) finds them.
TEST(LineOfSight, VertexOnTheSegmentNotRepresentableInFloat) {
  Rng rng(31);
  int rounded_off = 0;
  for (int trial = 0; trial < 60; ++trial) {
    // t in [0.25, 0.75) with 50 significant bits: 3t is exact in double, not in float.
    const double t = double((rng.next() >> 14) | (1ull << 49)) * 0x1p-51;
    const Vec2 v(3 * t, t);
    const std::vector<Vec2> c{{0, 0}, {3, 1}};
    ASSERT_EQ(orientation(c[0], c[1], v), Sign::Zero);
    rounded_off += double(float(v[0])) != v[0] || double(float(v[1])) != v[1];
    for (double side : {-1.0, 1.0}) {
      const Polygon tri{{v, v + Vec2(1, side), v + Vec2(0, side)}, {}};
      const World2 w = World2::create(Aabb2{{-1, -3}, {5, 5}}, {tri}, "vertex");
      SensingScene2 scene(w, 0.01);
      scene.update_robots(c);
      EXPECT_FALSE(scene.line_of_sight(0, 1)) << trial << " " << side;
      EXPECT_FALSE(scene.line_of_sight(1, 0)) << trial << " " << side;
    }
  }
  EXPECT_GT(rounded_off, 50);
}

// ---- sensing graph, motion-clear edges ----

TEST(SensingGraph, LosButNoMotionClearanceNearAGapCorner) {
  // Two boxes leave a horizontal gap 4 < y < 5 for x in [0,4].
  const World2 w = World2::create(Aabb2{{-5, -5}, {15, 15}},
                                  {box_polygon(0, 0, 4, 4), box_polygon(0, 5, 4, 9)}, "gap");
  const std::vector<Vec2> c{{-2, 4.5}, {6, 4.5}, {2, 4.5}, {8, 5.5}};
  {
    SensingScene2 scene(w, 0.5);  // clearance through the gap is exactly r
    scene.update_robots(std::vector<Vec2>{c[0], c[1]});
    const std::vector<Edge> e{{0, 1}};
    EXPECT_EQ(scene.sensing_edges(e), e);
    EXPECT_EQ(scene.motion_clear_edges(e), e);
  }
  {
    SensingScene2 scene(w, up(0.5));
    scene.update_robots(std::vector<Vec2>{c[0], c[1]});
    const std::vector<Edge> e{{0, 1}};
    EXPECT_EQ(scene.sensing_edges(e), e);
    EXPECT_TRUE(scene.motion_clear_edges(e).empty());
  }
  // (2,4.5) -> (8,5.5) passes 1/sqrt(37) ~ 0.164 below the corner (4,5).
  for (double r : {0.1, 0.2}) {
    SensingScene2 scene(w, r);
    scene.update_robots(std::vector<Vec2>{c[2], c[3]});
    const std::vector<Edge> e{{1, 0}};
    EXPECT_EQ(scene.sensing_edges(e), e) << r;
    EXPECT_EQ(scene.motion_clear_edges(e).size(), r < 0.15 ? 1u : 0u) << r;
  }
}

TEST(SensingGraph, KeepsInputOrderAndOrientation) {
  const World2 w = empty_world();
  SensingScene2 scene(w, 0.5);
  scene.update_robots(std::vector<Vec2>{{0, 0}, {2, 0}, {4, 0}, {2, 3}});
  const std::vector<Edge> comm{{2, 0}, {3, 0}, {1, 0}, {0, 2}, {2, 1}};
  const std::vector<Edge> want{{3, 0}, {1, 0}, {2, 1}};
  EXPECT_EQ(scene.sensing_edges(comm), want);
  std::vector<std::uint8_t> los{7};
  scene.sensing_flags(comm, los);
  EXPECT_EQ(los, (std::vector<std::uint8_t>{0, 1, 1, 0, 1}));
  std::vector<std::uint8_t> clear;
  scene.motion_clear_flags(comm, clear);
  EXPECT_EQ(clear, (std::vector<std::uint8_t>{1, 1, 1, 1, 1}));  // no obstacles
}

struct RandomCase2 {
  World2 world;
  std::vector<Vec2> robots;
};

// Rectangles with integer corners, robots on a half-integer grid (anywhere, even in obstacles).
RandomCase2 random_case2(std::uint64_t seed, int n_obstacles, int n_robots) {
  Rng rng(seed);
  std::vector<Polygon> obs;
  for (int k = 0; k < n_obstacles; ++k) {
    const double x = double(rng.below(20)), y = double(rng.below(20));
    obs.push_back(box_polygon(x, y, x + 1 + double(rng.below(2)), y + 1 + double(rng.below(2))));
  }
  RandomCase2 rc{World2::create(Aabb2{{0, 0}, {22, 22}}, obs, "random"), {}};
  for (int k = 0; k < n_robots; ++k)
    rc.robots.emplace_back(double(rng.below(45)) * 0.5, double(rng.below(45)) * 0.5);
  return rc;
}

TEST(SensingGraph, RandomDegenerateWorldsMatchBruteForce) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const RandomCase2 rc = random_case2(seed, 25, 120);
    const std::vector<Edge> comm = pairs_within<2>(rc.robots, 4.0);
    for (double r : {0.0, 0.25, 0.5}) {
      SensingScene2 scene(rc.world, r);
      scene.update_robots(rc.robots);
      const std::vector<Edge> got = scene.sensing_edges(comm);
      std::vector<Edge> want;
      for (const Edge& e : comm)
        if (reference_los(rc.world, rc.robots, e[0], e[1], r)) want.push_back(e);
      EXPECT_EQ(got, want) << "seed " << seed << " r " << r;
      ASSERT_GT(want.size(), 0u);
      ASSERT_LT(want.size(), comm.size());
      for (const Edge& e : comm)
        ASSERT_EQ(scene.line_of_sight(e[0], e[1]), scene.line_of_sight(e[1], e[0]));
    }
  }
}

// Scenes of one world with the same radius share their static obstacle scene (built once): a
// scene built after another, used after that one is gone, answers like the brute-force
// reference, like a scene of the same radius on a copy of the world (its own static scene) and
// like scenes of other radii (other margins, so other static scenes). 2D and 3D.
TEST(SensingGraph, ScenesSharingTheStaticSceneAnswerAlike) {
  const RandomCase2 rc = random_case2(7, 25, 120);
  const std::vector<Edge> comm = pairs_within<2>(rc.robots, 4.0);
  std::vector<Edge> want;
  for (const Edge& e : comm)
    if (reference_los(rc.world, rc.robots, e[0], e[1], 0.5)) want.push_back(e);
  auto first = std::make_unique<SensingScene2>(rc.world, 0.5);
  SensingScene2 second(rc.world, 0.5, SensingDef{.rebuild_every_update = true});
  SensingScene2 wide(rc.world, 30.0);  // scale 30: another margin
  first->update_robots(rc.robots);
  EXPECT_EQ(first->sensing_edges(comm), want);
  first.reset();
  second.update_robots(rc.robots);
  EXPECT_EQ(second.sensing_edges(comm), want);
  const World2 copy = rc.world;
  SensingScene2 own(copy, 0.5);
  own.update_robots(rc.robots);
  EXPECT_EQ(own.sensing_edges(comm), want);
  wide.update_robots(std::vector<Vec2>{Vec2(0.5, 0.5), Vec2(21.5, 21.5)});
  EXPECT_EQ(wide.robot_count(), 2);

  const World3 w3 = World3::create(Aabb3{{-5, -5, -5}, {5, 5, 5}}, cube({0, 0, 0}, {1, 1, 1}), "cube");
  const std::vector<Vec3> robots3 = {Vec3(-1, 0.5, 0.5), Vec3(2, 0.5, 0.5), Vec3(-1, 3, 0.5),
                                     Vec3(2, 3, 0.5)};
  const std::vector<Edge> pairs3 = {{0, 1}, {0, 2}, {1, 3}, {2, 3}, {0, 3}};
  std::vector<Edge> got3[2];
  for (int k = 0; k < 2; ++k) {
    auto a = std::make_unique<SensingScene3>(w3, 0.25);
    SensingScene3 b(w3, 0.25);
    a.reset();
    b.update_robots(robots3);
    got3[k] = b.sensing_edges(pairs3);
  }
  EXPECT_EQ(got3[0], got3[1]);
  EXPECT_EQ(got3[0], (std::vector<Edge>{{0, 2}, {1, 3}, {2, 3}, {0, 3}}));  // the cube blocks 0-1
}

// update_robots re-flags only the movers and the robots near them; a scene carried through many
// small moves (robots stepping next to, onto and away from others on the half-integer grid) must
// answer like the brute-force reference at every step.
// With SensingDef::range the body grid has a fixed cell (max(4r, range/4)) instead of the
// bounding-box one: only speed may differ, so both must give the brute-force answers.
TEST(SensingGraph, IncrementalUpdatesMatchBruteForce) {
  long near_body = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    RandomCase2 rc = random_case2(seed % 3 + 41, 25, 120);
    Rng rng(seed);
    SensingScene2 scene(rc.world, 0.5, SensingDef{.range = seed > 3 ? 4.0 : 0.0});
    scene.update_robots(rc.robots);
    for (int step = 0; step < 25; ++step) {
      const int movers = 1 + static_cast<int>(rng.below(3));
      for (int k = 0; k < movers; ++k) {
        const std::size_t i = rng.below(rc.robots.size());
        const std::size_t j = rng.below(rc.robots.size());
        // Half a grid step beside another robot, or a random grid point.
        rc.robots[i] = step % 2 ? rc.robots[j] + Vec2(0.5, 0.0)
                                : Vec2(double(rng.below(45)) * 0.5, double(rng.below(45)) * 0.5);
      }
      scene.update_robots(rc.robots);
      const std::vector<Edge> comm = pairs_within<2>(rc.robots, 4.0);
      std::vector<Edge> want;
      for (const Edge& e : comm)
        if (reference_los(rc.world, rc.robots, e[0], e[1], 0.5)) want.push_back(e);
      ASSERT_EQ(scene.sensing_edges(comm), want) << "seed " << seed << " step " << step;
      // After a few moves the bodies are decided by the exact grid test, after a fresh build
      // by the robot scene in Embree: the same answers.
      SensingScene2 fresh(rc.world, 0.5);
      fresh.update_robots(rc.robots);
      ASSERT_EQ(fresh.sensing_edges(comm), want) << "seed " << seed << " step " << step;
      const auto a = scene.endpoint_flags(), b = fresh.endpoint_flags();
      ASSERT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end())) << "step " << step;
      near_body += std::count_if(b.begin(), b.end(), [](std::uint8_t f) { return f & 2; });
    }
  }
  EXPECT_GT(near_body, 0);  // the moves did create and remove close pairs
}

TEST(SensingGraph, MotionClearMatchesSweptClear) {
  const RandomCase2 rc = random_case2(9, 25, 150);
  const std::vector<Edge> comm = pairs_within<2>(rc.robots, 4.0);
  SensingScene2 scene(rc.world, 0.5);
  scene.update_robots(rc.robots);
  const std::vector<Edge> sensing = scene.sensing_edges(comm);
  const std::vector<Edge> clear = scene.motion_clear_edges(sensing);
  std::vector<Edge> want;
  for (const Edge& e : sensing)
    if (swept_clear(rc.world, rc.robots[e[0]], rc.robots[e[1]], 0.5)) want.push_back(e);
  EXPECT_EQ(clear, want);
  EXPECT_GT(clear.size(), 0u);
  EXPECT_LT(clear.size(), sensing.size());
}

TEST(SensingGraph, IndependentOfThreadCount) {
  Rng rng(21);
  std::vector<Polygon> obs;
  for (int k = 0; k < 60; ++k) {
    const double x = rng.uniform(0, 48), y = rng.uniform(0, 48);
    obs.push_back(box_polygon(x, y, x + rng.uniform(0.5, 2), y + rng.uniform(0.5, 2)));
  }
  const World2 w = World2::create(Aabb2{{0, 0}, {50, 50}}, obs, "threads");
  std::vector<Vec2> c;
  while (c.size() < 1500) {
    const Vec2 p(rng.uniform(0, 50), rng.uniform(0, 50));
    if (w.in_free_space(p)) c.push_back(p);
  }
  const std::vector<Edge> comm = pairs_within<2>(c, 2.5);
  SensingScene2 scene(w, 0.1);
  const int saved = omp_get_max_threads();
  std::vector<std::vector<Edge>> sensing, clear;
  for (int t : {1, 2, 3}) {
    omp_set_num_threads(t);
    scene.update_robots(c);
    sensing.push_back(scene.sensing_edges(comm));
    clear.push_back(scene.motion_clear_edges(sensing.back()));
  }
  omp_set_num_threads(saved);
  EXPECT_EQ(sensing[0], sensing[1]);
  EXPECT_EQ(sensing[0], sensing[2]);
  EXPECT_EQ(clear[0], clear[1]);
  EXPECT_EQ(clear[0], clear[2]);
  EXPECT_GT(sensing[0].size(), comm.size() / 4);
  EXPECT_LT(sensing[0].size(), comm.size());
  EXPECT_EQ(scene.baseline_occluded_count(comm) > 0, true);
}

// ---- 3D ----

TEST(LineOfSight3D, CubeFacesEdgesAndBodies) {
  const World3 w =
      World3::create(Aabb3{{-5, -5, -5}, {5, 5, 5}}, cube({0, 0, 0}, {1, 1, 1}), "cube");
  SensingScene3 scene(w, 0.25);
  auto los = [&](const Vec3& a, const Vec3& b) {
    scene.update_robots(std::vector<Vec3>{a, b});
    const bool ab = scene.line_of_sight(0, 1);
    EXPECT_EQ(ab, scene.line_of_sight(1, 0));
    return ab;
  };
  EXPECT_FALSE(los({-2, 0.5, 0.5}, {3, 0.5, 0.5}));         // through the solid
  EXPECT_FALSE(los({-2, 0.5, 1}, {3, 0.5, 1}));             // in the plane of the top face
  EXPECT_TRUE(los({-2, 0.5, up(1.0)}, {3, 0.5, up(1.0)}));  // a hair above it
  EXPECT_FALSE(los({-2, 1, 1}, {3, 1, 1}));                 // along an edge
  EXPECT_FALSE(los({-1, -1, -1}, {2, 2, 2}));               // the diagonal, through corners
  EXPECT_FALSE(los({0, 2, 0.5}, {2, 0, 0.5}));              // x + y = 2 touches edge x = y = 1
  EXPECT_TRUE(los({0, up(2.0), 0.5}, {up(2.0), 0, 0.5}));   // x + y = 2 + ulp misses it
  EXPECT_FALSE(los({1, 1, 1}, {3, 3, 3}));                  // starts on a corner
  // A third robot blocks; its body touching the segment blocks, a hair away does not.
  scene.update_robots(std::vector<Vec3>{{-3, -3, 3}, {3, -3, 3}, {0, -3, 3.25}});
  EXPECT_FALSE(scene.line_of_sight(0, 1));
  scene.update_robots(std::vector<Vec3>{{-3, -3, 3}, {3, -3, 3}, {0, -3, up(3.25)}});
  EXPECT_TRUE(scene.line_of_sight(0, 1));
  EXPECT_TRUE(scene.line_of_sight(2, 1));
}

TEST(LineOfSight3D, VertexOnTheSegmentNotRepresentableInFloat) {
  Rng rng(37);
  for (int trial = 0; trial < 40; ++trial) {
    const double t = double((rng.next() >> 14) | (1ull << 49)) * 0x1p-51;
    const Vec3 p(3 * t, t, 2 * t);
    const std::vector<Vec3> c{{0, 0, 0}, {3, 1, 2}};
    ASSERT_EQ(compare_point_segment_distance<3>(p, c[0], c[1], 0.0), Sign::Zero);
    const std::vector<Triangle3> tri{{p, Vec3(p + Vec3(0, 0.5, 0)), Vec3(p + Vec3(0, 0, -0.5))}};
    const World3 w = World3::create(Aabb3{{-1, -1, -1}, {5, 5, 5}}, tri, "vertex3");
    SensingScene3 scene(w, 0.01);
    scene.update_robots(c);
    EXPECT_FALSE(scene.line_of_sight(0, 1)) << trial;
    // The same triangle moved off the segment by one ulp in y is missed.
    const Vec3 q(p[0], std::nextafter(p[1], 2.0), p[2]);
    const std::vector<Triangle3> off{{q, Vec3(q + Vec3(0, 0.5, 0)), Vec3(q + Vec3(0, 0, -0.5))}};
    const World3 w2 = World3::create(Aabb3{{-1, -1, -1}, {5, 5, 5}}, off, "vertex3");
    SensingScene3 scene2(w2, 0.01);
    scene2.update_robots(c);
    EXPECT_TRUE(scene2.line_of_sight(0, 1)) << trial;
  }
}

TEST(LineOfSight3D, RandomGridRobotsMatchBruteForce) {
  std::vector<Triangle3> tris = cube({0, 0, 0}, {2, 2, 2});
  const auto more = cube({3, 1, 0}, {4, 3, 1});
  tris.insert(tris.end(), more.begin(), more.end());
  // An open surface: a single square (two triangles) at z = 3.
  tris.push_back({Vec3(0, 0, 3), Vec3(4, 0, 3), Vec3(4, 4, 3)});
  tris.push_back({Vec3(0, 0, 3), Vec3(4, 4, 3), Vec3(0, 4, 3)});
  const World3 w = World3::create(Aabb3{{-2, -2, -2}, {6, 6, 6}}, tris, "random3");
  Rng rng(17);
  std::vector<Vec3> c;
  for (int k = 0; k < 90; ++k)
    c.emplace_back(double(rng.below(13)) * 0.5 - 1, double(rng.below(13)) * 0.5 - 1,
                   double(rng.below(11)) * 0.5 - 1);
  const std::vector<Edge> comm = pairs_within<3>(c, 3.0);
  for (double r : {0.0, 0.25}) {
    SensingScene3 scene(w, r);
    scene.update_robots(c);
    std::vector<Edge> want;
    for (const Edge& e : comm)
      if (reference_los(w, c, e[0], e[1], r)) want.push_back(e);
    EXPECT_EQ(scene.sensing_edges(comm), want) << r;
    ASSERT_GT(want.size(), 0u);
    ASSERT_LT(want.size(), comm.size());
  }
}

}  // namespace
}  // namespace ripsnav
