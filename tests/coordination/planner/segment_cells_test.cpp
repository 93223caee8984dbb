#include "coordination/planner/segment_cells.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"

namespace ripsnav::planner_detail {
namespace {

// Three robots, edges 0-1 and 1-2 (0-2 is no edge): a point beside 0-1 lists 0-1, one far from
// every segment lists none of those that could touch it.
TEST(PlannerSegmentCells, ListsTheSegmentsNearAPoint) {
  const std::vector<Vec2> pos{Vec2(0, 0), Vec2(8, 0), Vec2(8, 9)};
  const CsrGraph g = CsrGraph::from_edges(3, std::vector<std::array<int, 2>>{{1, 0}, {1, 2}});
  SegmentCells<2> cells;
  cells.build(pos, g, 1.0, 2.0);
  EXPECT_EQ(cells.segments(), 2u);
  EXPECT_EQ(cells.positions(), pos.data());
  const auto near01 = cells.near(Vec2(4, 1));  // exactly r from 0-1
  EXPECT_NE(std::find(near01.begin(), near01.end(), std::array<int, 2>{0, 1}), near01.end());
  const auto far = cells.near(Vec2(0, 9));
  EXPECT_EQ(std::find(far.begin(), far.end(), std::array<int, 2>{0, 1}), far.end());
  EXPECT_EQ(std::find(far.begin(), far.end(), std::array<int, 2>{1, 2}), far.end());
  cells.build(pos, CsrGraph::from_edges(3, {}), 1.0, 2.0);
  EXPECT_TRUE(cells.near(Vec2(4, 1)).empty());
}

// Seeded random teams (clustered and spread out, 2D and 3D): every segment within `grow` of a
// point (exactly, touching included) is listed once, in ascending order; points on segments, at
// ends and at exactly `grow` from an end included.
template <int D>
void check_random(std::uint64_t seed, double spread) {
  Rng rng(seed);
  const int n = 40;
  std::vector<Vec<D>> pos(n);
  for (auto& p : pos)
    for (int i = 0; i < D; ++i) p[i] = rng.uniform(-spread, spread);
  std::vector<std::array<int, 2>> edges;
  for (int v = 0; v < n; ++v)
    for (int w = v + 1; w < n; ++w)
      if ((pos[v] - pos[w]).norm() <= 10 && rng.below(3) != 0) edges.push_back({v, w});
  const CsrGraph g = CsrGraph::from_edges(n, edges);
  SegmentCells<D> cells;
  const double grow = 1.0;
  cells.build(pos, g, grow, 5.0);
  ASSERT_EQ(cells.segments(), edges.size());
  std::vector<Vec<D>> points;
  for (int k = 0; k < 400; ++k) {
    Vec<D> p;
    for (int i = 0; i < D; ++i) p[i] = rng.uniform(-spread - 2, spread + 2);
    points.push_back(p);
  }
  for (const auto& e : edges) {
    const Vec<D>& a = pos[static_cast<std::size_t>(e[0])];
    const Vec<D>& b = pos[static_cast<std::size_t>(e[1])];
    points.push_back(a);
    points.push_back(0.5 * (a + b));
    Vec<D> off = a;
    off[0] -= grow;  // exactly grow from a (a touching body)
    points.push_back(off);
  }
  for (const Vec<D>& p : points) {
    const auto got = cells.near(p);
    ASSERT_TRUE(std::is_sorted(got.begin(), got.end()));
    ASSERT_EQ(std::adjacent_find(got.begin(), got.end()), got.end());
    for (const auto& e : edges) {
      const bool close = compare_point_segment_distance<D>(p, pos[static_cast<std::size_t>(e[0])],
                                                           pos[static_cast<std::size_t>(e[1])],
                                                           grow) != Sign::Positive;
      if (close) {
        ASSERT_TRUE(std::binary_search(got.begin(), got.end(), e));
      }
    }
  }
}

TEST(PlannerSegmentCells, RandomTeamsListEveryNearSegment) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    check_random<2>(seed, 8);
    check_random<2>(seed, 200);
    check_random<3>(seed, 8);
    check_random<3>(seed, 60);
  }
}

}  // namespace
}  // namespace ripsnav::planner_detail
