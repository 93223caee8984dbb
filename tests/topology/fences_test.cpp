#include "topology/fences.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <vector>

#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"
#include "point_sets.hpp"

namespace ripsnav {
namespace {

constexpr double kDelta = 0.05;

struct Expect2 {
  std::array<int, 2> simplex;
  bool pos, neg;
};

template <int D>
std::vector<Fence<D>> fences_of(const std::vector<Vec<D>>& pts, double R) {
  const auto cx = RipsComplex<D>::build(pts, R);
  return find_fences<D>(cx, pts, R, kDelta);
}

template <int D>
std::array<Vec<D>, D> verts(const std::vector<Vec<D>>& pts, const std::array<int, D>& s) {
  std::array<Vec<D>, D> v;
  for (int m = 0; m < D; ++m) v[m] = pts[s[m]];
  return v;
}

// Every returned virtual node is on its side, within R of the fence; inner sides carry none.
template <int D>
void expect_nodes_valid(const std::vector<Vec<D>>& pts, double R, const Fence<D>& f) {
  const auto v = verts<D>(pts, f.simplex);
  const std::span<const Vec<D>> span(v);
  for (Side side : {Side::Positive, Side::Negative}) {
    const bool outer = side == Side::Positive ? f.outer_positive : f.outer_negative;
    const VirtualNode<D>& node = side == Side::Positive ? f.node_positive : f.node_negative;
    if (!outer) {
      EXPECT_FALSE(node.ok());
      continue;
    }
    if (!node.ok()) continue;
    EXPECT_EQ(side_of_fence<D>(span, node.p), side);
    for (const auto& p : v) EXPECT_TRUE(within<D>(node.p, p, R));
  }
}

void expect_fences(const std::vector<Vec2>& pts, double R, const std::vector<Expect2>& want) {
  const auto got = fences_of<2>(pts, R);
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(got[i].simplex, want[i].simplex);
    EXPECT_EQ(got[i].outer_positive, want[i].pos);
    EXPECT_EQ(got[i].outer_negative, want[i].neg);
    expect_nodes_valid<2>(pts, R, got[i]);
  }
}

// Fig. 3.2 combinatorics, rebuilt with explicit coordinates (R = 1).
TEST(Fences, SingleTriangleEdgesHaveOneOuterSide) {
  // Apex 2 is left of 0->1 (positive), right of 0->2, left of 1->2.
  const std::vector<Vec2> pts{{0, 0}, {1, 0}, {0.5, 0.5}};
  expect_fences(pts, 1.0, {{{0, 1}, false, true}, {{0, 2}, true, false}, {{1, 2}, false, true}});
  const auto f = fences_of<2>(pts, 1.0);
  ASSERT_TRUE(f[0].node_negative.ok());
  EXPECT_LT(f[0].node_negative.p.y(), 0.0);  // points away from the apex
}

TEST(Fences, ApexesOnOppositeSidesIsNotAFence) {
  // Edge {0,1} has apexes 2 (above) and 3 (below); 2 and 3 are 1.2 > R apart.
  const std::vector<Vec2> pts{{0, 0}, {1, 0}, {0.5, 0.6}, {0.5, -0.6}};
  expect_fences(
      pts, 1.0,
      {{{0, 2}, true, false}, {{0, 3}, false, true}, {{1, 2}, false, true}, {{1, 3}, true, false}});
}

TEST(Fences, CollinearApexCountsOnNeitherSide) {
  // Apex 2 lies on the line of {0,1} (within R of both): both sides outer; same for the others.
  const std::vector<Vec2> pts{{0, 0}, {1, 0}, {0.5, 0}};
  expect_fences(pts, 1.0, {{{0, 1}, true, true}, {{0, 2}, true, true}, {{1, 2}, true, true}});
  const auto f = fences_of<2>(pts, 1.0);
  EXPECT_TRUE(f[0].node_positive.ok());
  EXPECT_TRUE(f[0].node_negative.ok());
}

TEST(Fences, CollinearApexDoesNotCancelAStrictOne) {
  // Apex 2 on the line, apex 3 above: still a fence, only the negative side outer.
  const std::vector<Vec2> pts{{0, 0}, {1, 0}, {0.5, 0}, {0.5, 0.5}};
  const auto f = fences_of<2>(pts, 1.0);
  ASSERT_FALSE(f.empty());
  EXPECT_EQ(f[0].simplex, (std::array<int, 2>{0, 1}));
  EXPECT_FALSE(f[0].outer_positive);
  EXPECT_TRUE(f[0].outer_negative);
}

TEST(Fences, IsolatedEdgeHasBothSidesOuter) {
  const std::vector<Vec2> pts{{0, 0}, {1, 0}, {5, 5}};
  expect_fences(pts, 1.0, {{{0, 1}, true, true}});
}

TEST(Fences, CoincidentEdgeIsNeverAFence) {
  const std::vector<Vec2> pts{{0, 0}, {0, 0}};
  EXPECT_TRUE(fences_of<2>(pts, 1.0).empty());
}

TEST(Fences, TooWideEdgeHasNoVirtualNode) {
  // Edge length R: half-length R/2 <= R - delta, so nodes exist; with delta close to R they don't.
  const std::vector<Vec2> pts{{0, 0}, {1, 0}};
  const auto cx = RipsComplex<2>::build(pts, 1.0);
  const auto f = find_fences<2>(cx, pts, 1.0, 0.6);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_TRUE(f[0].outer_positive && f[0].outer_negative);
  EXPECT_EQ(f[0].node_positive.status, VirtualNodeStatus::TooWide);
  EXPECT_EQ(f[0].node_negative.status, VirtualNodeStatus::TooWide);
}

const std::vector<Vec3> kTetra{{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};

TEST(Fences, RegularTetrahedronFacesPointAway) {
  const double R = 3.0;
  const auto f = fences_of<3>(kTetra, R);
  const std::vector<std::array<int, 3>> faces{{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  const std::vector<int> opposite_vertex{3, 2, 1, 0};
  ASSERT_EQ(f.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(f[i].simplex, faces[i]);
    EXPECT_NE(f[i].outer_positive, f[i].outer_negative);  // exactly one outer side
    const auto v = verts<3>(kTetra, faces[i]);
    const Side inner = side_of_fence<3>(v, kTetra[opposite_vertex[i]]);
    ASSERT_NE(inner, Side::OnHyperplane);
    const Side outer = f[i].outer_positive ? Side::Positive : Side::Negative;
    EXPECT_EQ(outer, opposite(inner));
    const VirtualNode<3>& node = outer == Side::Positive ? f[i].node_positive : f[i].node_negative;
    ASSERT_TRUE(node.ok());
    // Outside the tetrahedron: farther from the centroid (origin) than the face.
    EXPECT_GT(node.p.norm(), (v[0] + v[1] + v[2]).norm() / 3.0);
    expect_nodes_valid<3>(kTetra, R, f[i]);
  }
}

TEST(Fences, SharedFaceOfTwoTetrahedraIsNotAFence) {
  // Base {0,1,2}, apexes 3 (above) and 4 (below), 1.6 > R apart.
  const std::vector<Vec3> pts{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, 0.8}, {0.3, 0.3, -0.8}};
  const auto f = fences_of<3>(pts, 1.5);
  std::vector<std::array<int, 3>> got;
  for (const auto& x : f) {
    got.push_back(x.simplex);
    EXPECT_NE(x.outer_positive, x.outer_negative);
    expect_nodes_valid<3>(pts, 1.5, x);
  }
  EXPECT_EQ(got, (std::vector<std::array<int, 3>>{
                     {0, 1, 3}, {0, 1, 4}, {0, 2, 3}, {0, 2, 4}, {1, 2, 3}, {1, 2, 4}}));
}

TEST(Fences, CollinearTriangleIsNeverAFence3D) {
  const std::vector<Vec3> pts{{0, 0, 0}, {0.5, 0, 0}, {1, 0, 0}};
  EXPECT_TRUE(fences_of<3>(pts, 1.0).empty());
}

// Brute-force classification: apexes by a scan of all vertices.
template <int D>
void expect_matches_brute(const std::vector<Vec<D>>& pts, double R) {
  const auto cx = RipsComplex<D>::build(pts, R);
  const auto got = find_fences<D>(cx, pts, R, kDelta);
  const auto b = testing::brute_complex<D>(pts, R);
  std::vector<Fence<D>> want;
  auto consider = [&](const std::array<int, D>& s) {
    const auto v = verts<D>(pts, s);
    if (!affinely_independent<D>(std::span<const Vec<D>>(v))) return;
    bool pos = false, neg = false;
    for (int a = 0; a < static_cast<int>(pts.size()); ++a) {
      bool apex = true;
      for (int m = 0; m < D; ++m) apex = apex && a != s[m] && within<D>(pts[a], pts[s[m]], R);
      if (!apex) continue;
      const Side side = side_of_fence<D>(std::span<const Vec<D>>(v), pts[a]);
      pos |= side == Side::Positive;
      neg |= side == Side::Negative;
    }
    if (pos && neg) return;
    Fence<D> f;
    f.simplex = s;
    f.outer_positive = !pos;
    f.outer_negative = !neg;
    if (!pos) f.node_positive = virtual_node<D>(v, Side::Positive, R, kDelta);
    if (!neg) f.node_negative = virtual_node<D>(v, Side::Negative, R, kDelta);
    want.push_back(f);
  };
  if constexpr (D == 2) {
    for (const auto& e : b.edges) consider(e);
  } else {
    for (const auto& t : b.triangles) consider(t);
  }
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].simplex, want[i].simplex);
    ASSERT_EQ(got[i].outer_positive, want[i].outer_positive);
    ASSERT_EQ(got[i].outer_negative, want[i].outer_negative);
    ASSERT_EQ(got[i].node_positive.status, want[i].node_positive.status);
    ASSERT_EQ(got[i].node_negative.status, want[i].node_negative.status);
    if (got[i].node_positive.ok()) {
      ASSERT_EQ(got[i].node_positive.p, want[i].node_positive.p);
    }
    if (got[i].node_negative.ok()) {
      ASSERT_EQ(got[i].node_negative.p, want[i].node_negative.p);
    }
    expect_nodes_valid<D>(pts, R, got[i]);
  }
}

TEST(Fences, MatchBruteForce2D) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    SCOPED_TRACE(seed);
    expect_matches_brute<2>(testing::mixed_points<2>(seed, 150, 7.0, 1.0), 1.0);
    expect_matches_brute<2>(testing::mixed_points<2>(seed + 50, 150, 3.5, 0.5), 0.5);
  }
}

TEST(Fences, MatchBruteForce3D) {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE(seed);
    expect_matches_brute<3>(testing::mixed_points<3>(seed, 90, 3.5, 1.0), 1.0);
    expect_matches_brute<3>(testing::mixed_points<3>(seed + 50, 90, 1.75, 0.5), 0.5);
  }
}

template <int D>
bool same_bits(const std::vector<Fence<D>>& a, const std::vector<Fence<D>>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].simplex != b[i].simplex || a[i].outer_positive != b[i].outer_positive ||
        a[i].outer_negative != b[i].outer_negative ||
        a[i].node_positive.status != b[i].node_positive.status ||
        a[i].node_negative.status != b[i].node_negative.status ||
        std::memcmp(a[i].node_positive.p.data(), b[i].node_positive.p.data(), sizeof(double) * D) ||
        std::memcmp(a[i].node_negative.p.data(), b[i].node_negative.p.data(), sizeof(double) * D))
      return false;
  }
  return true;
}

template <int D>
void expect_thread_independent(const std::vector<Vec<D>>& pts, double R) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto ref = fences_of<D>(pts, R);
  ASSERT_GT(ref.size(), 100u);
  for (int t : {2, 3}) {
    omp_set_num_threads(t);
    EXPECT_TRUE(same_bits<D>(fences_of<D>(pts, R), ref)) << t << " threads";
  }
  omp_set_num_threads(saved);
}

TEST(Fences, ThreadCountIndependent) {
  expect_thread_independent<2>(testing::mixed_points<2>(21, 5000, 40.0, 1.0), 1.0);
  expect_thread_independent<3>(testing::mixed_points<3>(22, 5000, 9.0, 1.0), 1.0);
}

// find_fences enumerates ridges from the adjacency: a complex that lists no triangles gives the
// same fences, bit for bit, in 2D and 3D.
template <int D>
void expect_same_without_triangles(std::uint64_t seed, double box) {
  const auto pts = testing::mixed_points<D>(seed, 2500, box, 1.0);
  const auto full = RipsComplex<D>::build(pts, 1.0);
  RipsComplex<D> bare;
  bare.set_triangles(false);
  bare.rebuild(pts, 1.0);
  ASSERT_TRUE(bare.triangles().empty());
  const auto ref = find_fences<D>(full, pts, 1.0, kDelta);
  ASSERT_GT(ref.size(), 100u);
  EXPECT_TRUE(same_bits<D>(find_fences<D>(bare, pts, 1.0, kDelta), ref));
}

TEST(Fences, ComplexWithoutTrianglesGivesTheSameFences) {
  expect_same_without_triangles<2>(41, 40.0);
  expect_same_without_triangles<3>(42, 9.0);
}

// An incremental call runs serially when few ridges are recomputed and in parallel when many
// are: both give the 1-thread bits, and a ridge that is not recomputed keeps its previous fence.
TEST(Fences, IncrementalThreadCountIndependent) {
  const auto pts = testing::mixed_points<3>(23, 3000, 8.0, 1.0);
  const auto cx = RipsComplex<3>::build(pts, 1.0);
  const auto previous = find_fences<3>(cx, pts, 1.0, kDelta);
  const auto ridges = cx.ridges();
  ASSERT_GT(ridges.size(), 2000u);
  const std::vector<std::uint8_t> none(pts.size(), 0);
  const int saved = omp_get_max_threads();
  for (const std::size_t every : {1000u, 2u}) {  // 3 ridges (serial), half of them
    std::vector<std::array<int, 3>> recompute;
    for (std::size_t i = 0; i < ridges.size(); i += every) recompute.push_back(ridges[i]);
    omp_set_num_threads(1);
    const auto ref = find_fences<3>(cx, pts, 1.0, kDelta, none, recompute, previous);
    EXPECT_TRUE(same_bits<3>(ref, previous));  // same points: the same fences
    omp_set_num_threads(2);
    EXPECT_TRUE(same_bits<3>(find_fences<3>(cx, pts, 1.0, kDelta, none, recompute, previous), ref))
        << every;
  }
  omp_set_num_threads(saved);
}

// Rounds of moves: some points move, the planner's rule lists the ridges to recompute, and the
// incremental fences on the new points, from the last round's, equal a fresh computation bit for
// bit. The list is also shorter than the ridges with a vertex next to a mover.
template <int D>
void expect_incremental_equals_fresh(std::uint64_t seed, double box) {
  std::vector<Vec<D>> pts = testing::mixed_points<D>(seed, 2500, box, 1.0);
  RipsComplex<D> before = RipsComplex<D>::build(pts, 1.0);
  std::vector<Fence<D>> previous = find_fences<D>(before, pts, 1.0, kDelta);
  Rng rng(seed);
  std::size_t compared = 0, listed = 0, near = 0;
  std::vector<std::array<int, D>> recompute;
  for (int round = 0; round < 5; ++round) {
    std::vector<Vec<D>> next = pts;
    std::vector<std::uint8_t> moved(pts.size(), 0);
    for (std::size_t i = rng.below(30); i < pts.size(); i += 40 + static_cast<std::size_t>(round)) {
      moved[i] = 1;
      for (int d = 0; d < D; ++d) next[i][d] += rng.uniform(-0.4, 0.4);
    }
    const RipsComplex<D> cx = RipsComplex<D>::build(next, 1.0);
    ridges_to_recompute<D>(cx, moved, before.edges(), recompute);
    std::vector<std::uint8_t> dirty = moved;
    for (const auto* edges : {&before.edges(), &cx.edges()})
      for (const auto& e : *edges) {
        if (moved[static_cast<std::size_t>(e[0])]) dirty[static_cast<std::size_t>(e[1])] = 1;
        if (moved[static_cast<std::size_t>(e[1])]) dirty[static_cast<std::size_t>(e[0])] = 1;
      }
    for (const auto& r : cx.ridges())
      near += std::any_of(r.begin(), r.end(), [&](int v) { return dirty[static_cast<std::size_t>(v)] != 0; });
    listed += recompute.size();
    std::vector<Fence<D>> got = find_fences<D>(cx, next, 1.0, kDelta, moved, recompute, previous);
    ASSERT_TRUE(same_bits<D>(got, find_fences<D>(cx, next, 1.0, kDelta))) << round;
    compared += got.size();
    pts = next;
    before = cx;
    previous = std::move(got);
  }
  EXPECT_GT(compared, 1000u);
  EXPECT_GT(listed, 0u);
  EXPECT_LT(listed, near);
  std::printf("D=%d recomputed %zu of %zu ridges near a mover\n", D, listed, near);
}

// A ridge of unmoved vertices whose apexes change: a point moves to the other side of the edge
// 0-1 in 2D, which stops being a fence although neither of its vertices moved. Its old apex 2
// stays, so only the rule "a mover adjacent to every vertex" lists the edge.
TEST(Fences, MoverJoiningTheApexesRecomputesTheRidge) {
  std::vector<Vec<2>> pts = {Vec<2>(0, 0), Vec<2>(0.6, 0), Vec<2>(0.3, 0.5), Vec<2>(5, 5)};
  const RipsComplex<2> before = RipsComplex<2>::build(pts, 1.0);
  const auto previous = find_fences<2>(before, pts, 1.0, kDelta);
  const auto is_fence = [](const std::vector<Fence<2>>& fs, std::array<int, 2> r) {
    return std::any_of(fs.begin(), fs.end(), [&](const Fence<2>& f) { return f.simplex == r; });
  };
  ASSERT_TRUE(is_fence(previous, {0, 1}));
  pts[3] = Vec<2>(0.3, -0.5);
  const RipsComplex<2> cx = RipsComplex<2>::build(pts, 1.0);
  const std::vector<std::uint8_t> moved = {0, 0, 0, 1};
  std::vector<std::array<int, 2>> recompute;
  ridges_to_recompute<2>(cx, moved, before.edges(), recompute);
  // Listed although neither 0 nor 1 moved: 3 is now adjacent to both.
  EXPECT_TRUE(std::binary_search(recompute.begin(), recompute.end(), std::array<int, 2>{0, 1}));
  const auto got = find_fences<2>(cx, pts, 1.0, kDelta, moved, recompute, previous);
  EXPECT_FALSE(is_fence(got, {0, 1}));
  EXPECT_TRUE(same_bits<2>(got, find_fences<2>(cx, pts, 1.0, kDelta)));
  // Moving the point far away again: 0-1 lost the apex 3 and is a fence again.
  pts[3] = Vec<2>(5, 5);
  const RipsComplex<2> after = RipsComplex<2>::build(pts, 1.0);
  ridges_to_recompute<2>(after, moved, cx.edges(), recompute);
  EXPECT_TRUE(std::binary_search(recompute.begin(), recompute.end(), std::array<int, 2>{0, 1}));
  const auto back = find_fences<2>(after, pts, 1.0, kDelta, moved, recompute, got);
  EXPECT_TRUE(is_fence(back, {0, 1}));
  EXPECT_TRUE(same_bits<2>(back, previous));
}

// The list by its definition, pair by pair: every edge of the complex after the move with a
// moved vertex, or with both vertices neighbours of one mover before the move or after it.
TEST(Fences, RidgesToRecomputeMatchTheirDefinition2D) {
  std::vector<Vec<2>> pts = testing::mixed_points<2>(41, 600, 14.0, 1.0);
  Rng rng(41);
  for (int round = 0; round < 4; ++round) {
    const RipsComplex<2> before = RipsComplex<2>::build(pts, 1.0);
    std::vector<Vec<2>> next = pts;
    std::vector<std::uint8_t> moved(pts.size(), 0);
    for (std::size_t i = rng.below(7); i < pts.size(); i += 9 + static_cast<std::size_t>(round)) {
      moved[i] = 1;
      for (int d = 0; d < 2; ++d) next[i][d] += rng.uniform(-0.6, 0.6);
    }
    const RipsComplex<2> cx = RipsComplex<2>::build(next, 1.0);
    std::vector<std::array<int, 2>> got;
    ridges_to_recompute<2>(cx, moved, before.edges(), got);
    const auto adjacent = [](const RipsComplex<2>& c, int a, int b) {
      const auto nb = c.neighbors(a);
      return std::binary_search(nb.begin(), nb.end(), b);
    };
    std::vector<std::array<int, 2>> want;
    for (const auto& e : cx.edges()) {
      bool listed = moved[static_cast<std::size_t>(e[0])] || moved[static_cast<std::size_t>(e[1])];
      for (int m = 0; m < cx.num_vertices() && !listed; ++m)
        listed = moved[static_cast<std::size_t>(m)] &&
                 ((adjacent(before, m, e[0]) && adjacent(before, m, e[1])) ||
                  (adjacent(cx, m, e[0]) && adjacent(cx, m, e[1])));
      if (listed) want.push_back(e);
    }
    ASSERT_FALSE(want.empty());
    ASSERT_LT(want.size(), cx.edges().size());
    EXPECT_EQ(got, want) << round;
    pts = next;
  }
}

TEST(Fences, IncrementalEqualsFreshAfterMoves) {
  expect_incremental_equals_fresh<2>(31, 40.0);
  expect_incremental_equals_fresh<3>(32, 9.0);
}

}  // namespace
}  // namespace ripsnav
