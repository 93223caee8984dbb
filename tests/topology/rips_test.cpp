#include "topology/rips.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <vector>

#include "geometry/rng.hpp"
#include "point_sets.hpp"

namespace ripsnav {
namespace {

using E = std::array<int, 2>;
using T = std::array<int, 3>;
using Q = std::array<int, 4>;

template <int D>
std::vector<int> nbrs(const RipsComplex<D>& cx, int i) {
  const auto s = cx.neighbors(i);
  return {s.begin(), s.end()};
}

TEST(Rips, UnitSquareSidesOnly) {
  const std::vector<Vec2> pts{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const auto cx = RipsComplex<2>::build(pts, 1.0);  // sides exactly R, diagonals sqrt(2) > R
  EXPECT_EQ(cx.num_vertices(), 4);
  EXPECT_EQ(cx.radius(), 1.0);
  EXPECT_EQ(cx.edges(), (std::vector<E>{{0, 1}, {0, 3}, {1, 2}, {2, 3}}));
  EXPECT_TRUE(cx.triangles().empty());
  EXPECT_TRUE(cx.tetrahedra().empty());
  EXPECT_EQ(nbrs(cx, 0), (std::vector<int>{1, 3}));
  EXPECT_EQ(nbrs(cx, 2), (std::vector<int>{1, 3}));
}

TEST(Rips, UnitSquareWithDiagonals) {
  const std::vector<Vec2> pts{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  const auto cx = RipsComplex<2>::build(pts, 1.5);
  EXPECT_EQ(cx.edges(), (std::vector<E>{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}));
  EXPECT_EQ(cx.triangles(), (std::vector<T>{{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}}));
  EXPECT_TRUE(cx.tetrahedra().empty());  // 2D: no 3-simplices
  std::vector<int> apex;
  const std::array<int, 2> e{0, 2};
  cx.coface_apexes(e, apex);
  EXPECT_EQ(apex, (std::vector<int>{1, 3}));
  const auto r = cx.ridges();
  EXPECT_EQ(std::vector<E>(r.begin(), r.end()), cx.edges());
}

TEST(Rips, DistanceExactlyRIsInside) {
  const std::vector<Vec2> pts{{0, 0}, {3, 4}};
  EXPECT_EQ(RipsComplex<2>::build(pts, 5.0).edges(), (std::vector<E>{{0, 1}}));
  EXPECT_TRUE(RipsComplex<2>::build(pts, std::nextafter(5.0, 0.0)).edges().empty());
}

TEST(Rips, CoincidentPointsAreAdjacent) {
  const std::vector<Vec2> pts{{2, 2}, {2, 2}, {2, 2}};
  const auto cx = RipsComplex<2>::build(pts, 0.0);
  EXPECT_EQ(cx.edges(), (std::vector<E>{{0, 1}, {0, 2}, {1, 2}}));
  EXPECT_EQ(cx.triangles(), (std::vector<T>{{0, 1, 2}}));
}

TEST(Rips, EmptyAndSingle) {
  const std::vector<Vec3> none;
  const auto c0 = RipsComplex<3>::build(none, 1.0);
  EXPECT_EQ(c0.num_vertices(), 0);
  EXPECT_TRUE(c0.edges().empty());
  const std::vector<Vec3> one{{1, 2, 3}};
  const auto c1 = RipsComplex<3>::build(one, 1.0);
  EXPECT_EQ(c1.num_vertices(), 1);
  EXPECT_TRUE(c1.neighbors(0).empty());
}

TEST(Rips, RegularTetrahedron3D) {
  const std::vector<Vec3> pts{{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}, {9, 9, 9}};
  const auto cx = RipsComplex<3>::build(pts, 3.0);  // edge length 2*sqrt(2)
  EXPECT_EQ(cx.edges(), (std::vector<E>{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}));
  EXPECT_EQ(cx.triangles(), (std::vector<T>{{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}}));
  EXPECT_EQ(cx.tetrahedra(), (std::vector<Q>{{0, 1, 2, 3}}));
  const auto r = cx.ridges();
  EXPECT_EQ(std::vector<T>(r.begin(), r.end()), cx.triangles());
  std::vector<int> apex{42};
  const std::array<int, 3> tri{0, 2, 3};
  cx.coface_apexes(tri, apex);
  EXPECT_EQ(apex, (std::vector<int>{1}));
  EXPECT_TRUE(cx.neighbors(4).empty());
}

template <int D>
void expect_matches_brute(const std::vector<Vec<D>>& pts, double R) {
  const auto cx = RipsComplex<D>::build(pts, R);
  const auto b = testing::brute_complex<D>(pts, R);
  ASSERT_EQ(cx.num_vertices(), static_cast<int>(pts.size()));
  EXPECT_EQ(cx.edges(), b.edges);
  EXPECT_EQ(cx.triangles(), b.triangles);
  EXPECT_EQ(cx.tetrahedra(), b.tetrahedra);
  for (int i = 0; i < cx.num_vertices(); ++i) ASSERT_EQ(nbrs(cx, i), b.neighbors[i]) << i;
  // coface_apexes == common neighbours, checked on every ridge.
  std::vector<int> apex;
  for (const auto& r : cx.ridges()) {
    cx.coface_apexes(r, apex);
    std::vector<int> want;
    for (int v = 0; v < cx.num_vertices(); ++v) {
      bool all = true;
      for (int m = 0; m < D; ++m) all = all && v != r[m] && within<D>(pts[v], pts[r[m]], R);
      if (all) want.push_back(v);
    }
    ASSERT_EQ(apex, want);
  }
}

TEST(Rips, MatchesBruteForce2D) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE(seed);
    expect_matches_brute<2>(testing::mixed_points<2>(seed, 150, 7.0, 1.0), 1.0);
    expect_matches_brute<2>(testing::mixed_points<2>(seed + 100, 150, 3.5, 0.5), 0.5);
  }
}

TEST(Rips, MatchesBruteForce3D) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    expect_matches_brute<3>(testing::mixed_points<3>(seed, 90, 3.5, 1.0), 1.0);
    expect_matches_brute<3>(testing::mixed_points<3>(seed + 100, 90, 1.75, 0.5), 0.5);
  }
}

TEST(Rips, LatticeSpacedExactlyR) {
  std::vector<Vec2> pts;
  for (int x = 0; x < 8; ++x)
    for (int y = 0; y < 8; ++y) pts.emplace_back(x * 0.25, y * 0.25);
  const auto cx = RipsComplex<2>::build(pts, 0.25);
  EXPECT_EQ(cx.edges().size(), 2u * 8 * 7);  // axis neighbours only
  EXPECT_TRUE(cx.triangles().empty());
  expect_matches_brute<2>(pts, 0.25);
}

template <int D>
void expect_thread_independent(const std::vector<Vec<D>>& pts, double R) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto ref = RipsComplex<D>::build(pts, R);
  ASSERT_GT(ref.triangles().size(), 1000u);
  for (int t : {2, 3}) {
    omp_set_num_threads(t);
    const auto cx = RipsComplex<D>::build(pts, R);
    EXPECT_EQ(cx.edges(), ref.edges());
    EXPECT_EQ(cx.triangles(), ref.triangles());
    EXPECT_EQ(cx.tetrahedra(), ref.tetrahedra());
    for (int i = 0; i < cx.num_vertices(); ++i) ASSERT_EQ(nbrs(cx, i), nbrs(ref, i));
  }
  omp_set_num_threads(saved);
}

TEST(Rips, ThreadCountIndependent) {
  expect_thread_independent<2>(testing::mixed_points<2>(11, 5000, 40.0, 1.0), 1.0);
  expect_thread_independent<3>(testing::mixed_points<3>(12, 5000, 9.0, 1.0), 1.0);
}


// update() after moving a random subset (including moves onto other points, onto exact-R
// distances, and sets where every vertex moved) equals a fresh build, several steps in a row.
// Without triangles (set_triangles(false)): the same edges and adjacency, no triangles and no
// tetrahedra.
template <int D>
void expect_update_equals_build(std::uint64_t seed, int n, double extent, bool tris = true) {
  std::vector<Vec<D>> pts = testing::mixed_points<D>(seed, n, extent, 1.0);
  RipsComplex<D> cx;
  cx.set_triangles(tris);
  cx.rebuild(pts, 1.0);
  Rng rng(seed * 7 + 1);
  for (int step = 0; step < 12; ++step) {
    SCOPED_TRACE(step);
    std::vector<std::uint8_t> moved(pts.size(), 0);
    const double frac = step == 11 ? 1.0 : (step % 3 == 0 ? 0.02 : 0.2);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (rng.uniform(0, 1) >= frac) continue;
      moved[i] = 1;
      const int kind = static_cast<int>(rng.uniform(0, 3));
      if (kind == 0) {
        pts[i] = pts[static_cast<std::size_t>(rng.uniform(0, pts.size() - 1))];  // coincident
      } else if (kind == 1) {
        Vec<D> e = Vec<D>::Zero();
        e[0] = 1.0;  // exactly R from another point
        pts[i] = pts[static_cast<std::size_t>(rng.uniform(0, pts.size() - 1))] + e;
      } else {
        for (int d = 0; d < D; ++d) pts[i][d] += rng.uniform(-0.7, 0.7);
      }
    }
    cx.update(pts, moved);
    const auto ref = RipsComplex<D>::build(pts, 1.0);
    ASSERT_EQ(cx.edges(), ref.edges());
    if (!tris) {
      ASSERT_TRUE(cx.triangles().empty() && cx.tetrahedra().empty());
      for (int i = 0; i < cx.num_vertices(); ++i) ASSERT_EQ(nbrs(cx, i), nbrs(ref, i));
      continue;
    }
    ASSERT_EQ(cx.triangles(), ref.triangles());
    ASSERT_EQ(cx.tetrahedra(), ref.tetrahedra());
    for (int i = 0; i < cx.num_vertices(); ++i) ASSERT_EQ(nbrs(cx, i), nbrs(ref, i));
  }
}

TEST(Rips, UpdateEqualsBuild2D) {
  for (std::uint64_t seed = 1; seed <= 4; ++seed) expect_update_equals_build<2>(seed, 400, 8.0);
}

TEST(Rips, UpdateEqualsBuild3D) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) expect_update_equals_build<3>(seed, 300, 3.0);
}

TEST(Rips, UpdateWithoutTrianglesEqualsBuild) {
  expect_update_equals_build<2>(6, 400, 8.0, false);
  expect_update_equals_build<3>(7, 300, 3.0, false);
}

TEST(Rips, UpdateWithNothingMovedKeepsTheComplex) {
  const auto pts = testing::mixed_points<2>(5, 200, 5.0, 1.0);
  auto cx = RipsComplex<2>::build(pts, 1.0);
  const auto ref = cx;
  cx.update(pts, std::vector<std::uint8_t>(pts.size(), 0));
  EXPECT_EQ(cx.edges(), ref.edges());
  EXPECT_EQ(cx.triangles(), ref.triangles());
}

}  // namespace
}  // namespace ripsnav
