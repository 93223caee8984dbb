#include "topology/neighbor_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "geometry/predicates.hpp"
#include "point_sets.hpp"

namespace ripsnav {
namespace {

// For every query: no candidate twice, every point within R reported, and every candidate in the
// 3^D block (|difference| < 2 cells along each axis).
template <int D>
void check_grid(const std::vector<Vec<D>>& pts, double R, const NeighborGrid<D>& grid) {
  const int n = static_cast<int>(pts.size());
  ASSERT_GE(grid.cell(), R);
  std::vector<int> seen(n, -1);
  for (int i = 0; i < n; ++i) {
    std::vector<int> cand;
    grid.for_each_candidate(pts[i], [&](int j) { cand.push_back(j); });
    for (int j : cand) {
      ASSERT_GE(j, 0);
      ASSERT_LT(j, n);
      ASSERT_NE(seen[j], i) << "candidate " << j << " reported twice for " << i;
      seen[j] = i;
      for (int a = 0; a < D; ++a)
        ASSERT_LE(std::abs(pts[j][a] - pts[i][a]), 2 * grid.cell() * (1 + 1e-9));
    }
    ASSERT_EQ(seen[i], i) << "query point missing from its own cell";
    for (int j = 0; j < n; ++j) {
      if (within<D>(pts[i], pts[j], R)) {
        ASSERT_EQ(seen[j], i) << i << " misses " << j;
      }
    }
  }
}

TEST(NeighborGrid, EmptySetReportsNothing) {
  const std::vector<Vec2> none;
  const NeighborGrid<2> grid(none, 1.0);
  int calls = 0;
  grid.for_each_candidate(Vec2(0, 0), [&](int) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(NeighborGrid, DenseRandom2D) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const auto pts = testing::mixed_points<2>(seed, 300, 10.0, 1.0);
    const NeighborGrid<2> grid(pts, 1.0);
    EXPECT_FALSE(grid.hashed());
    check_grid<2>(pts, 1.0, grid);
  }
}

TEST(NeighborGrid, DenseRandom3D) {
  for (std::uint64_t seed : {4u, 5u}) {
    const auto pts = testing::mixed_points<3>(seed, 300, 5.0, 1.0);
    const NeighborGrid<3> grid(pts, 1.0);
    EXPECT_FALSE(grid.hashed());
    check_grid<3>(pts, 1.0, grid);
  }
}

TEST(NeighborGrid, QueryOutsideBoundingBox) {
  const std::vector<Vec2> pts{{0, 0}, {1, 0}, {2, 0}};
  const NeighborGrid<2> grid(pts, 1.0);
  std::vector<int> cand;
  grid.for_each_candidate(Vec2(-0.5, 0), [&](int j) { cand.push_back(j); });
  std::sort(cand.begin(), cand.end());
  EXPECT_EQ(cand, (std::vector<int>{0, 1}));
  cand.clear();
  grid.for_each_candidate(Vec2(50, 50), [&](int j) { cand.push_back(j); });
  EXPECT_TRUE(cand.empty());
}

TEST(NeighborGrid, SparseDiagonalSwitchesToHashing) {
  // 2000 points on a diagonal: a dense grid would need 2000^2 cells.
  std::vector<Vec2> pts;
  for (int i = 0; i < 2000; ++i) pts.emplace_back(0.7 * i, 0.7 * i + 0.01 * (i % 3));
  const NeighborGrid<2> grid(pts, 1.0);
  EXPECT_TRUE(grid.hashed());
  check_grid<2>(pts, 1.0, grid);
}

TEST(NeighborGrid, HugeCoordinateRange) {
  // Clusters 2e15 apart with R = 1: far too many cells for a dense grid.
  std::vector<Vec3> pts;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 6.0);
  for (double c : {-1e15, 1e15, 0.0}) {
    for (int i = 0; i < 60; ++i) pts.emplace_back(c + u(rng), c - u(rng), u(rng));
  }
  const NeighborGrid<3> grid(pts, 1.0);
  EXPECT_TRUE(grid.hashed());
  check_grid<3>(pts, 1.0, grid);
}

TEST(NeighborGrid, OverflowingExtent) {
  // hi - lo overflows to infinity: cell coordinates are clamped, results stay correct.
  std::vector<Vec2> pts{{-1e308, 0}, {-1e308, 0}, {1e308, 1e308}, {1e308, 1e308}, {0, 0}, {0.5, 0}};
  const NeighborGrid<2> grid(pts, 1.0);
  check_grid<2>(pts, 1.0, grid);
}

TEST(NeighborGrid, ZeroRadiusKeepsCoincidentPointsTogether) {
  const std::vector<Vec2> pts{{3, 4}, {3, 4}, {3, 4.5}, {0, 0}, {0, 0}};
  const NeighborGrid<2> grid(pts, 0.0);
  check_grid<2>(pts, 0.0, grid);
}

TEST(NeighborGrid, AllPointsAtOrigin) {
  const std::vector<Vec2> pts(5, Vec2::Zero());
  const NeighborGrid<2> grid(pts, 0.0);
  check_grid<2>(pts, 0.0, grid);
}

TEST(NeighborGrid, PointsExactlyOneCellApart) {
  // Lattice spaced exactly R with large offsets: neighbours at distance R must be found.
  std::vector<Vec2> pts;
  for (int x = 0; x < 20; ++x)
    for (int y = 0; y < 20; ++y) pts.emplace_back(1e6 + x * 0.5, -3e6 + y * 0.5);
  const NeighborGrid<2> grid(pts, 0.5);
  check_grid<2>(pts, 0.5, grid);
}

}  // namespace
}  // namespace ripsnav
