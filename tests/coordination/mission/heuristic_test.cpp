// GoalHeuristic::value_holding: how far from the goal the geodesic field must reach to hold n
// bodies' centres at a spacing, counted greedily on its grid nodes.
#include "coordination/mission/heuristic.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "coordination/mission/world_env.hpp"

namespace ripsnav::test {
namespace {

TEST(Heuristic, EuclideanHoldsNothing) {
  EXPECT_FALSE(make_euclidean<2>(Vec2(0, 0))->value_holding(10, 8.5).has_value());
}

TEST(Heuristic, OpenSpaceHoldsTheTeamWithinPackingBounds) {
  // No obstacle near the goal. Lower bound: the sublevel set lies in the disk of radius v (a path
  // is never shorter than the straight line), so the n disjoint disks of radius 4.25 around the
  // centres lie in the disk of radius v + 4.25: v >= 4.25 (sqrt(n) - 1). Upper bound: every node of the set lies within 8.5 of a kept
  // centre (the greedy set is maximal), and the set holds the disk of radius v / 1.0824 (the
  // 8-connected grid path is at most that much longer than the straight line).
  const World2 world = World2::create(Aabb2{{-200, -200}, {200, 200}}, {}, "open");
  const WorldEnvironment<2> env(world, 1.0, 10.0);
  const auto h = make_geodesic<2>(env, Vec2(0, 0), GeodesicDef{0.5}, 1.0);
  const double a = 8.5;
  double last = -1;
  for (const std::int64_t n : {1, 7, 35, 100, 400}) {
    const double v = *h->value_holding(n, a);
    const double nn = static_cast<double>(n);
    EXPECT_GE(v, a / 2 * (std::sqrt(nn) - 1)) << n;
    EXPECT_LE(v, 1.0824 * a * std::sqrt(nn)) << n;
    EXPECT_GT(v, last) << n;
    last = v;
  }
  EXPECT_EQ(*h->value_holding(1, a), 0.0);  // the goal lies on a node
}

TEST(Heuristic, CorridorHoldsOneCentrePerSpacing) {
  // A corridor 4 wide (y in [0, 4]), the goal near its left end at (2, 2): a body of radius 1
  // fits only for y in [1, 3], so the kept centres line up along it about 8.5 apart and the
  // 10th lies about 9 x 8.5 = 76.5 down the corridor (the 2-wide band lets a centre sit a
  // little off the axis, so a little more).
  const World2 world = World2::create(
      Aabb2{{0, -10}, {400, 14}},
      {Polygon{{{0, -10}, {400, -10}, {400, 0}, {0, 0}}, {}},
       Polygon{{{0, 4}, {400, 4}, {400, 14}, {0, 14}}, {}}},
      "corridor");
  const WorldEnvironment<2> env(world, 1.0, 10.0);
  const auto h = make_geodesic<2>(env, Vec2(2, 2), GeodesicDef{0.25}, 1.0);
  const double v = *h->value_holding(10, 8.5);
  EXPECT_GE(v, 76.5);
  EXPECT_LE(v, 80.0);
  // More than the corridor holds (about 397 / 8.5 = 46): the last centre kept, near its far end.
  const double all = *h->value_holding(1000, 8.5);
  EXPECT_GT(all, 385.0);
  EXPECT_LT(all, 400.0);
  EXPECT_EQ(*h->value_holding(100000, 8.5), all);
}

}  // namespace
}  // namespace ripsnav::test
