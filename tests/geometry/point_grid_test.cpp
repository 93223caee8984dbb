// PointGrid: hand-built cases at the exact thresholds (distance exactly c, skip ids, the ignore
// mask, box iteration and its order) and seeded random comparisons against brute force over all
// bodies with the same exact predicates, in 2D and 3D, for fixed and automatic cell sizes.
#include "geometry/point_grid.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "geometry/clearance.hpp"
#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"

namespace ripsnav {
namespace {

double up(double x) { return std::nextafter(x, std::numeric_limits<double>::infinity()); }
double down(double x) { return std::nextafter(x, -std::numeric_limits<double>::infinity()); }

// The grid's documented order: cells with the last axis most significant, then ascending id.
template <int D>
std::array<long long, D> cell_of(const Vec<D>& p, double cell) {
  std::array<long long, D> c{};
  for (int d = 0; d < D; ++d) c[D - 1 - d] = static_cast<long long>(std::floor(p[d] / cell));
  return c;
}

template <int D>
std::vector<int> in_grid_order(const std::vector<Vec<D>>& pos, double cell, std::vector<int> ids) {
  std::sort(ids.begin(), ids.end(), [&](int i, int j) {
    return std::pair(cell_of<D>(pos[i], cell), i) < std::pair(cell_of<D>(pos[j], cell), j);
  });
  return ids;
}

template <int D>
std::vector<int> visited(const PointGrid<D>& g, const Vec<D>& lo, const Vec<D>& hi) {
  std::vector<int> out;
  g.for_each_in_box(lo, hi, [&](int k) { out.push_back(k); });
  return out;
}

TEST(PointGrid, BoxIterationVisitsCellsInOrder) {
  // Cell 1: bodies 0 and 3 share cell (0,0), body 1 is in (1,0), body 2 in (0,1), body 4 far.
  const std::vector<Vec2> p{{0.5, 0.5}, {1.5, 0.2}, {0.1, 1.9}, {0.9, 0.0}, {5.5, 5.5}};
  PointGrid<2> g;
  g.build(p, 1.0);
  // First axis fastest, ascending id within a cell.
  EXPECT_EQ(visited<2>(g, {0, 0}, {1.99, 1.99}), (std::vector<int>{0, 3, 1, 2}));
  // Whole cells are visited: a box touching cell (1,0) only at its corner brings body 1.
  EXPECT_EQ(visited<2>(g, {1.0, 0.9}, {1.0, 0.9}), (std::vector<int>{1}));
  // A cell boundary belongs to the upper cell: x = 1 is cell 1, x = down(1) cell 0.
  EXPECT_EQ(visited<2>(g, {down(1.0), 0}, {down(1.0), 0}), (std::vector<int>{0, 3}));
  EXPECT_EQ(visited<2>(g, {5, 5}, {6, 6}), (std::vector<int>{4}));
  EXPECT_TRUE(visited<2>(g, {3, 3}, {4.9, 4.9}).empty());
}

// Rebuilding after a few points moved (the merge path) gives the grid a fresh build gives: the
// same bodies in the same order for every box, also when points move within their cell, to a
// new cell or out of the previous bounding box, and when too many move for the merge.
TEST(PointGrid, RebuildAfterFewMovesEqualsFreshBuild) {
  Rng rng(3);
  std::vector<Vec2> p(300);
  for (Vec2& q : p) q = Vec2(rng.uniform(0, 60), rng.uniform(0, 60));
  PointGrid<2> g;
  g.build(p, 4.0);
  for (int round = 0; round < 40; ++round) {
    const int movers = round == 39 ? 200 : 1 + static_cast<int>(rng.below(12));
    for (int k = 0; k < movers; ++k) {
      Vec2& q = p[rng.below(p.size())];
      q = round % 3 == 0 ? Vec2(q.x() + 0.01, q.y()) : Vec2(rng.uniform(-5, 65), rng.uniform(-5, 65));
    }
    g.build(p, 4.0);
    PointGrid<2> fresh;
    fresh.build(p, 4.0);
    for (int b = 0; b < 20; ++b) {
      const Vec2 lo(rng.uniform(-6, 60), rng.uniform(-6, 60));
      const Vec2 hi = lo + Vec2(rng.uniform(0, 20), rng.uniform(0, 20));
      ASSERT_EQ(visited<2>(g, lo, hi), visited<2>(fresh, lo, hi)) << "round " << round;
    }
    ASSERT_EQ(visited<2>(g, {-100, -100}, {100, 100}), in_grid_order<2>(p, 4.0, [] {
                std::vector<int> ids(300);
                for (int i = 0; i < 300; ++i) ids[i] = i;
                return ids;
              }()));
  }
}

TEST(PointGrid, CloserThanIsStrictAndSkips) {
  // 3-4-5: body 1 at distance exactly 5 from p, body 2 at exactly 2.
  const std::vector<Vec2> c{{0, 0}, {3, 4}, {-2, 0}, {10, 10}};
  PointGrid<2> g;
  g.build(c, 2.0);
  const Vec2 p(0, 0);
  EXPECT_EQ(g.closer_than(p, 0.0), -1);  // nothing is closer than 0, not even body 0 itself
  EXPECT_EQ(g.closer_than(p, up(0.0)), 0);
  EXPECT_EQ(g.closer_than(p, 2.0, 0), -1);  // body 2 at exactly 2 is not closer
  EXPECT_EQ(g.closer_than(p, up(2.0), 0), 2);
  EXPECT_EQ(g.closer_than(p, 5.0, 0, 2), -1);
  EXPECT_EQ(g.closer_than(p, up(5.0), 0, 2), 1);
  EXPECT_EQ(g.closer_than(p, up(5.0), 2, 0), 1);  // skip order does not matter
  EXPECT_FALSE(g.any_closer_than(p, 5.0, 0, 2));
  EXPECT_TRUE(g.any_closer_than(p, up(5.0), 0, 2));
  // Several closer bodies: the first in grid order (body 2's cell (-1,0) precedes body 0's).
  EXPECT_EQ(g.closer_than(p, 100.0), 2);
  EXPECT_EQ(g.closer_than(p, 100.0, 2), 0);
}

TEST(PointGrid, SegmentNearBodyStrictSkipAndIgnore) {
  // Segment (0,0)-(10,0): body 1 at distance exactly 1, body 3 at exactly 3.
  const std::vector<Vec2> c{{0, 0}, {5, 1}, {10, 0}, {5, -3}};
  PointGrid<2> g;
  g.build(c, 1.5);
  EXPECT_FALSE(g.segment_near_body(c[0], c[2], 1.0, true, 0, 2));  // exactly 1 is not < 1
  EXPECT_TRUE(g.segment_near_body(c[0], c[2], 1.0, false, 0, 2));  // but it touches
  EXPECT_TRUE(g.segment_near_body(c[0], c[2], up(1.0), true, 0, 2));
  EXPECT_FALSE(g.segment_near_body(c[0], c[2], down(1.0), false, 0, 2));
  const std::vector<std::uint8_t> ignore1{0, 1, 0, 0}, ignore13{0, 1, 0, 1};
  EXPECT_FALSE(g.segment_near_body(c[0], c[2], 3.0, true, 0, 2, ignore1));
  EXPECT_TRUE(g.segment_near_body(c[0], c[2], 3.0, false, 0, 2, ignore1));  // body 3 touches
  EXPECT_FALSE(g.segment_near_body(c[0], c[2], 100.0, false, 0, 2, ignore13));
  // The endpoints are bodies too unless skipped; -1 skips nothing.
  EXPECT_TRUE(g.segment_near_body(c[0], c[2], 0.5, true, -1, -1));
  EXPECT_TRUE(g.segment_near_body(c[0], c[2], 0.5, true, 0, -1));
  EXPECT_FALSE(g.segment_near_body(c[0], c[2], 0.5, true, 2, 0));
  EXPECT_TRUE(g.segment_near_body(c[0], c[2], 0.0, false, 0, -1));  // distance 0 touches
  EXPECT_FALSE(g.segment_near_body(c[0], c[2], 0.0, true, 0, -1));
}

// The former BodyIndex cases, on an automatic and on a fixed cell size.
TEST(PointGrid, ExactContactAndExclusion) {
  const std::vector<Vec2> c{{0, 0}, {5, 1}, {10, 0}, {5, -3}};
  for (const double cell : {0.0, 0.3, 2.0, 50.0}) {
    PointGrid<2> idx;
    if (cell > 0) idx.build(c, cell);
    else idx.build(c);
    const int ends[] = {0, 2};
    // Segment (0,0)-(10,0): robot 1 at distance exactly 1, robot 3 at 3.
    EXPECT_TRUE(idx.segment_clear(c[0], c[2], ends, 1.0)) << cell;
    EXPECT_FALSE(idx.segment_clear(c[0], c[2], ends, up(1.0))) << cell;
    EXPECT_TRUE(idx.segment_touches(c[0], c[2], ends, 1.0)) << cell;
    EXPECT_FALSE(idx.segment_touches(c[0], c[2], ends, down(1.0))) << cell;
    const int more[] = {0, 1, 2};
    EXPECT_TRUE(segment_clear_of_bodies(idx, c[0], c[2], more, 3.0)) << cell;
    EXPECT_FALSE(segment_clear_of_bodies(idx, c[0], c[2], more, up(3.0))) << cell;
    EXPECT_FALSE(idx.segment_clear(c[0], c[2], {}, 0.5)) << cell;  // the endpoints themselves
    std::vector<std::uint32_t> near;
    idx.candidates(c[0], c[2], 1.0, near);
    for (const std::uint32_t k : {0u, 1u, 2u})
      EXPECT_TRUE(std::binary_search(near.begin(), near.end(), k)) << cell << " " << k;
  }
}

TEST(PointGrid, EmptyAndFarQueries) {
  const PointGrid<3> none;
  const Vec3 a(0, 0, 0), b(1e6, -1e6, 3e5);
  EXPECT_TRUE(none.segment_clear(a, b, {}, 5.0));
  EXPECT_FALSE(none.segment_touches(a, b, {}, 5.0));
  EXPECT_EQ(none.closer_than(a, 5.0), -1);
  std::vector<std::uint32_t> near{7};
  none.candidates(a, b, 5.0, near);
  EXPECT_TRUE(near.empty());
  // Two bodies at one point get a tiny automatic cell; a query segment a million times longer
  // must still be decided (and quickly: the cover is clipped to the bodies' box).
  const std::vector<Vec3> twin{{2, 2, 2}, {2, 2, 2}};
  PointGrid<3> g;
  g.build(twin);
  EXPECT_TRUE(g.segment_touches(Vec3(-1e4, 2, 2), Vec3(1e4, 2, 2), {}, 0.0));
  const int first[] = {0};
  EXPECT_TRUE(g.segment_touches(Vec3(-1e4, 2, 2), Vec3(1e4, 2, 2), first, 0.0));
  const int both[] = {1, 0};
  EXPECT_FALSE(g.segment_touches(Vec3(-1e4, 2, 2), Vec3(1e4, 2, 2), both, 0.0));
  EXPECT_TRUE(g.segment_clear(Vec3(-1e4, 2, 3), Vec3(1e4, 2, 3), {}, 1.0));
  EXPECT_FALSE(g.segment_clear(Vec3(-1e4, 2, 3), Vec3(1e4, 2, 3), {}, up(1.0)));
}

// Random bodies (integer coordinates for exact ties and cell-boundary points, plus arbitrary
// doubles) against brute force over all bodies.
template <int D>
std::vector<Vec<D>> random_bodies(Rng& rng, int n) {
  std::vector<Vec<D>> c(static_cast<std::size_t>(n));
  for (Vec<D>& p : c)
    for (int d = 0; d < D; ++d)
      p[d] = rng.below(2) ? double(rng.below(16)) : rng.uniform(-1.0, 16.0);
  return c;
}

template <int D>
void random_against_brute_force(std::uint64_t seed) {
  Rng rng(seed);
  for (const double cell : {0.0, 0.7, 1.0, 3.0, 20.0}) {
    const std::vector<Vec<D>> c = random_bodies<D>(rng, D == 2 ? 300 : 400);
    const int n = static_cast<int>(c.size());
    PointGrid<D> g;
    if (cell > 0) g.build(c, cell);
    else g.build(c);
    std::vector<int> all(c.size());
    for (int k = 0; k < n; ++k) all[k] = k;
    std::vector<std::uint8_t> ignore(c.size());
    for (auto& f : ignore) f = rng.below(4) == 0;
    for (int it = 0; it < 300; ++it) {
      const int i = int(rng.below(c.size())), j = int(rng.below(c.size()));
      const Vec<D> a = c[i], b = rng.below(3) ? c[j] : random_bodies<D>(rng, 1)[0];
      const double cc = rng.below(4) ? double(rng.below(8)) * 0.5 : rng.uniform(0.0, 4.0);
      const bool strict = rng.below(2);
      const bool use_ignore = rng.below(2);
      const int ex[] = {i, j};
      bool clear = true, touches = false, near = false;
      std::vector<int> closer;
      std::vector<std::uint32_t> cand;
      g.candidates(a, b, cc, cand);
      EXPECT_TRUE(std::is_sorted(cand.begin(), cand.end()));
      EXPECT_TRUE(std::adjacent_find(cand.begin(), cand.end()) == cand.end());
      for (int k = 0; k < n; ++k) {
        const Sign s = compare_point_segment_distance<D>(c[k], a, b, cc);
        if (s != Sign::Positive) {
          EXPECT_TRUE(std::binary_search(cand.begin(), cand.end(), std::uint32_t(k))) << k;
        }
        if (k != i && k != j) {
          clear &= s != Sign::Negative;
          touches |= s != Sign::Positive;
          if (!(use_ignore && ignore[k])) near |= s == Sign::Negative || (!strict && s == Sign::Zero);
          if (compare_distance<D>(a, c[k], cc) == Sign::Negative) closer.push_back(k);
        }
      }
      EXPECT_EQ(g.segment_clear(a, b, ex, cc), clear) << it;
      EXPECT_EQ(g.segment_touches(a, b, ex, cc), touches) << it;
      EXPECT_EQ(g.segment_near_body(a, b, cc, strict, i, j,
                                    use_ignore ? std::span<const std::uint8_t>(ignore)
                                               : std::span<const std::uint8_t>()),
                near)
          << it;
      if (cell > 0) {
        const std::vector<int> first = in_grid_order<D>(c, cell, closer);
        EXPECT_EQ(g.closer_than(a, cc, i, j), first.empty() ? -1 : first[0]) << it;
        // The box walk: every body whose cell meets the box, in grid order.
        const Vec<D> lo = a.cwiseMin(b), hi = a.cwiseMax(b);
        std::vector<int> in_box;
        for (int k = 0; k < n; ++k) {
          bool inside = true;
          for (int d = 0; d < D; ++d) {
            const double x = std::floor(c[k][d] / cell);
            inside &= x >= std::floor(lo[d] / cell) && x <= std::floor(hi[d] / cell);
          }
          if (inside) in_box.push_back(k);
        }
        EXPECT_EQ(visited<D>(g, lo, hi), in_grid_order<D>(c, cell, in_box)) << it;
      } else {
        EXPECT_EQ(g.any_closer_than(a, cc, i, j), !closer.empty()) << it;
      }
    }
  }
}

TEST(PointGrid, RandomMatchesBruteForce2D) { random_against_brute_force<2>(11); }
TEST(PointGrid, RandomMatchesBruteForce3D) { random_against_brute_force<3>(5); }

// The former BodyIndex property: 400 bodies on a coarse integer lattice (many exact ties).
TEST(PointGrid, LatticeSegmentClearMatchesBruteForce) {
  Rng rng(5);
  std::vector<Vec3> c;
  for (int k = 0; k < 400; ++k)
    c.emplace_back(double(rng.below(20)), double(rng.below(20)), double(rng.below(5)));
  PointGrid<3> idx;
  idx.build(c);
  for (int it = 0; it < 500; ++it) {
    const int i = int(rng.below(c.size())), j = int(rng.below(c.size()));
    const double cc = double(rng.below(6)) * 0.5;
    const int ex[] = {i, j};
    bool want = true;
    for (int k = 0; k < int(c.size()); ++k)
      if (k != i && k != j &&
          compare_point_segment_distance<3>(c[k], c[i], c[j], cc) == Sign::Negative)
        want = false;
    EXPECT_EQ(idx.segment_clear(c[i], c[j], ex, cc), want);
  }
}

}  // namespace
}  // namespace ripsnav
