#include "topology/degenerate.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "geometry/predicates.hpp"
#include "geometry/virtual_node.hpp"
#include "point_sets.hpp"

namespace ripsnav {
namespace {

constexpr double kR = 1.0;
constexpr double kDelta = 0.05;

template <int D>
std::vector<DegenerateFrontierCandidate<D>> candidates(const std::vector<Vec<D>>& pts, int k,
                                                       const Vec<D>& goal) {
  const auto cx = RipsComplex<D>::build(pts, kR);
  return degenerate_candidates<D>(cx, pts, k, kR, kDelta, euclidean_key<D>(goal),
                                  euclidean_descent<D>(pts, goal));
}

template <int D>
void expect_sorted(const std::vector<DegenerateFrontierCandidate<D>>& c) {
  for (std::size_t i = 1; i < c.size(); ++i) ASSERT_LT(c[i - 1].key, c[i].key) << i;
}

TEST(Degenerate, SingleRobot2DElevenSamplesAheadSortedByKey) {
  const Vec2 goal(10, 3);
  const std::vector<Vec2> pts{{1, 2}};
  const auto c = candidates<2>(pts, 0, goal);
  ASSERT_EQ(c.size(), 11u);  // 0, +-15, ..., +-75 degrees: all strictly ahead
  expect_sorted<2>(c);
  std::vector<int> samples;
  for (const auto& x : c) {
    EXPECT_EQ(x.key.kind, 1);
    EXPECT_EQ(x.key.simplex, (std::array<int, 3>{0, -1, -1}));
    EXPECT_EQ(x.key.side, 0);
    EXPECT_EQ(x.key.key, (x.p - goal).norm());
    EXPECT_EQ(ahead_of_point<2>(pts[0], goal - pts[0], x.p), Sign::Positive);
    EXPECT_TRUE(within<2>(x.p, pts[0], kR));
    samples.push_back(x.key.sample);
  }
  std::sort(samples.begin(), samples.end());
  EXPECT_EQ(samples, (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
  EXPECT_EQ(c.front().key.sample, 0);  // straight towards the goal is nearest
}

TEST(Degenerate, RobotAtGoalProposesNothing) {
  const std::vector<Vec2> pts{{4, 4}, {4.5, 4}};
  const auto c = candidates<2>(pts, 0, Vec2(4, 4));
  ASSERT_FALSE(c.empty());
  for (const auto& x : c) EXPECT_EQ(x.key.simplex[0], 1);
}

TEST(Degenerate, EveryRobotProposesAndMergedOrderIsTotal) {
  // A lattice with many equal keys (symmetric about the goal's axis).
  std::vector<Vec2> pts;
  for (int x = 0; x < 4; ++x)
    for (int y = -2; y <= 2; ++y) pts.emplace_back(0.5 * x, 0.5 * y);
  const Vec2 goal(10, 0);
  const auto c = candidates<2>(pts, 0, goal);
  std::size_t expected = 0;
  for (const auto& p : pts)
    expected += degenerate_vertex_candidates<2>(p, goal - p, goal, kR, kDelta).size();
  EXPECT_EQ(c.size(), expected);
  EXPECT_EQ(c.size(), 11 * pts.size());
  expect_sorted<2>(c);
}

TEST(Degenerate, CustomKeyAndDirection) {
  const std::vector<Vec2> pts{{0, 0}, {3, 0}};
  const auto cx = RipsComplex<2>::build(pts, kR);
  // Direction +y for everyone, key = -y: the best candidate is straight up.
  const auto c = degenerate_candidates<2>(
      cx, pts, 0, kR, kDelta, [](const Vec2& p) { return -p.y(); },
      [](std::span<const int>) { return Vec2(0, 1); });
  ASSERT_EQ(c.size(), 22u);
  expect_sorted<2>(c);
  EXPECT_EQ(c[0].key.sample, 0);
  EXPECT_EQ(c[1].key.sample, 0);
  EXPECT_EQ(c[0].key.simplex[0], 0);  // equal keys: lower simplex first
  EXPECT_EQ(c[1].key.simplex[0], 1);
  for (const auto& x : c) EXPECT_GT(x.p.y(), 0.0);
}

TEST(Degenerate, EdgesAndVertices3D) {
  const std::vector<Vec3> pts{{0, 0, 0}, {0.6, 0, 0}, {0, 0.6, 0}, {5, 5, 5}};
  const Vec3 goal(0.3, 0.3, 10);
  const auto cx = RipsComplex<3>::build(pts, kR);
  ASSERT_EQ(cx.edges().size(), 3u);

  const auto c1 = candidates<3>(pts, 1, goal);
  ASSERT_FALSE(c1.empty());
  expect_sorted<3>(c1);
  std::size_t expected = 0;
  for (const auto& e : cx.edges()) {
    const Vec3 g = goal - 0.5 * (pts[e[0]] + pts[e[1]]);
    expected += degenerate_edge_candidates(pts[e[0]], pts[e[1]], g, goal, kR, kDelta).size();
  }
  EXPECT_EQ(c1.size(), expected);
  for (const auto& x : c1) {
    EXPECT_EQ(x.key.kind, 1);  // 1 + (3 - 2 - 1)
    const std::array<int, 2> e{x.key.simplex[0], x.key.simplex[1]};
    EXPECT_NE(std::find(cx.edges().begin(), cx.edges().end(), e), cx.edges().end());
    EXPECT_EQ(x.key.simplex[2], -1);
    EXPECT_TRUE(within<3>(x.p, pts[e[0]], kR));
    EXPECT_TRUE(within<3>(x.p, pts[e[1]], kR));
  }

  const auto c0 = candidates<3>(pts, 0, goal);
  expect_sorted<3>(c0);
  std::size_t expected0 = 0;
  for (const auto& p : pts)
    expected0 += degenerate_vertex_candidates<3>(p, goal - p, goal, kR, kDelta).size();
  EXPECT_EQ(c0.size(), expected0);
  for (const auto& x : c0) {
    EXPECT_EQ(x.key.kind, 2);  // 1 + (3 - 2 - 0)
    EXPECT_EQ(x.key.simplex[1], -1);
  }
}

template <int D>
void expect_thread_independent(const std::vector<Vec<D>>& pts, int k, const Vec<D>& goal) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto ref = candidates<D>(pts, k, goal);
  ASSERT_GT(ref.size(), 1000u);
  for (int t : {2, 3}) {
    omp_set_num_threads(t);
    const auto c = candidates<D>(pts, k, goal);
    ASSERT_EQ(c.size(), ref.size());
    for (std::size_t i = 0; i < c.size(); ++i) {
      ASSERT_EQ(c[i].key, ref[i].key);
      ASSERT_EQ(std::memcmp(c[i].p.data(), ref[i].p.data(), sizeof(double) * D), 0);
    }
  }
  omp_set_num_threads(saved);
}

TEST(Degenerate, ThreadCountIndependent) {
  expect_thread_independent<2>(testing::mixed_points<2>(31, 3000, 30.0, 1.0), 0, Vec2(15, 80));
  expect_thread_independent<3>(testing::mixed_points<3>(32, 1500, 8.0, 1.0), 1, Vec3(4, 4, 40));
}

}  // namespace
}  // namespace ripsnav
