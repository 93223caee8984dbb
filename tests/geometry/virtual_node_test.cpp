// Virtual nodes and degenerate candidates: hand-built geometry, exact side/within checks against
// an Exact_rational oracle, bit-reproducibility, and lattices grown from virtual nodes.
#include "geometry/virtual_node.hpp"

#include <CGAL/Exact_rational.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <random>
#include <set>
#include <vector>

#include "geometry/predicates.hpp"

namespace ripsnav {
namespace {

using Q = CGAL::Exact_rational;

int sign_of(const Q& x) { return x > 0 ? 1 : (x < 0 ? -1 : 0); }

template <int D>
Q qdist2(const Vec<D>& p, const Vec<D>& q) {
  Q s = 0;
  for (int i = 0; i < D; ++i) {
    const Q d = Q(p[i]) - Q(q[i]);
    s += d * d;
  }
  return s;
}
int oracle_orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  return sign_of((Q(b[0]) - Q(a[0])) * (Q(c[1]) - Q(a[1])) -
                 (Q(b[1]) - Q(a[1])) * (Q(c[0]) - Q(a[0])));
}
int oracle_orientation(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  Q m[3][3];
  for (int i = 0; i < 3; ++i) {
    m[0][i] = Q(b[i]) - Q(a[i]);
    m[1][i] = Q(c[i]) - Q(a[i]);
    m[2][i] = Q(d[i]) - Q(a[i]);
  }
  return sign_of(m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                 m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                 m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]));
}
template <int D>
int oracle_side(std::span<const Vec<D>> f, const Vec<D>& p) {
  if constexpr (D == 2) {
    return oracle_orientation(f[0], f[1], p);
  } else {
    return oracle_orientation(f[0], f[1], f[2], p);
  }
}
template <int D>
bool oracle_within(const Vec<D>& p, const Vec<D>& q, double R) {
  return qdist2<D>(p, q) <= Q(R) * Q(R);
}
template <int D>
int oracle_ahead(const Vec<D>& o, const Vec<D>& g, const Vec<D>& p) {
  Q s = 0;
  for (int i = 0; i < D; ++i) s += (Q(p[i]) - Q(o[i])) * Q(g[i]);
  return sign_of(s);
}

template <int D>
bool bit_equal(const Vec<D>& a, const Vec<D>& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * D) == 0;
}

// Checks the documented guarantees of an Ok virtual node.
template <int D>
void expect_valid_node(std::span<const Vec<D>> fence, Side side, double R, double delta,
                       const VirtualNode<D>& vn) {
  ASSERT_TRUE(vn.ok());
  EXPECT_EQ(oracle_side<D>(fence, vn.p), to_int(side));
  for (const Vec<D>& v : fence) {
    EXPECT_TRUE(oracle_within<D>(vn.p, v, R));
    EXPECT_NEAR((vn.p - v).norm(), R - delta, 1e-9 * R);
  }
}

// ---- 2D virtual nodes ----

TEST(VirtualNode2D, HandBuiltUnitEdge) {
  const std::vector<Vec2> f = {Vec2(0, 0), Vec2(1, 0)};
  const double R = 1, delta = 0.1;
  const auto up = virtual_node<2>(f, Side::Positive, R, delta);
  expect_valid_node<2>(f, Side::Positive, R, delta, up);
  EXPECT_EQ(up.p[0], 0.5);
  EXPECT_NEAR(up.p[1], std::sqrt(0.81 - 0.25), 1e-15);
  const auto down = virtual_node<2>(f, Side::Negative, R, delta);
  expect_valid_node<2>(f, Side::Negative, R, delta, down);
  EXPECT_EQ(down.p[0], up.p[0]);
  EXPECT_EQ(down.p[1], -up.p[1]);
  // Reversing the fence order swaps which point is "Positive".
  const std::vector<Vec2> rev = {f[1], f[0]};
  const auto rev_up = virtual_node<2>(rev, Side::Positive, R, delta);
  expect_valid_node<2>(rev, Side::Positive, R, delta, rev_up);
  EXPECT_LT(rev_up.p[1], 0);
}

TEST(VirtualNode2D, TooWideDegenerateAndBoundary) {
  const double R = 1, delta = 0.1, L = R - delta;
  EXPECT_EQ(
      virtual_node<2>(std::vector<Vec2>{Vec2(0, 0), Vec2(2, 0)}, Side::Positive, R, delta).status,
      VirtualNodeStatus::TooWide);
  EXPECT_EQ(
      virtual_node<2>(std::vector<Vec2>{Vec2(3, 1), Vec2(3, 1)}, Side::Positive, R, delta).status,
      VirtualNodeStatus::Degenerate);
  EXPECT_EQ(
      virtual_node<2>(std::vector<Vec2>{Vec2(0, 0), Vec2(0.5, 0)}, Side::Positive, R, 2.0).status,
      VirtualNodeStatus::TooWide);  // R - delta < 0
  // |ab| == 2L exactly: not too wide, but the only point is on the fence, so it is refused.
  const auto at =
      virtual_node<2>(std::vector<Vec2>{Vec2(0, 0), Vec2(2 * L, 0)}, Side::Positive, R, delta);
  EXPECT_EQ(at.status, VirtualNodeStatus::VerifyFailed);
  EXPECT_EQ(virtual_node<2>(std::vector<Vec2>{Vec2(0, 0), Vec2(std::nextafter(2 * L, 3.0), 0)},
                            Side::Positive, R, delta)
                .status,
            VirtualNodeStatus::TooWide);
}

TEST(VirtualNode2D, RandomFencesValidAndReproducible) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> pos(-100, 100), len(0.01, 1.95), ang(0, 6.283185307179586);
  int ok = 0;
  for (int n = 0; n < 2000; ++n) {
    const double R = 1 + (n % 7), delta = 0.05 * R;
    const Vec2 a(pos(rng), pos(rng));
    const double l = len(rng) * R, t = ang(rng);
    const std::vector<Vec2> f = {a, a + l * Vec2(std::cos(t), std::sin(t))};
    const Side side = n % 2 ? Side::Positive : Side::Negative;
    const auto vn = virtual_node<2>(f, side, R, delta);
    const bool wide = (f[1] - f[0]).norm() > 2 * (R - delta) * (1 + 1e-12);
    if (wide) {
      EXPECT_EQ(vn.status, VirtualNodeStatus::TooWide);
      continue;
    }
    if (vn.status == VirtualNodeStatus::VerifyFailed) continue;  // allowed, never wrong
    expect_valid_node<2>(f, side, R, delta, vn);
    const auto again = virtual_node<2>(f, side, R, delta);
    ASSERT_TRUE(again.ok());
    EXPECT_TRUE(bit_equal<2>(vn.p, again.p));
    ++ok;
  }
  EXPECT_GT(ok, 1500);
}

// ---- 3D virtual nodes ----

TEST(VirtualNode3D, HandBuiltRightTriangle) {
  const std::vector<Vec3> f = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  const double R = 1, delta = 0.1;
  const auto up = virtual_node<3>(f, Side::Positive, R, delta);
  expect_valid_node<3>(f, Side::Positive, R, delta, up);
  EXPECT_NEAR(up.p[0], 0.5, 1e-15);
  EXPECT_NEAR(up.p[1], 0.5, 1e-15);
  EXPECT_NEAR(up.p[2], std::sqrt(0.81 - 0.5), 1e-15);
  const auto down = virtual_node<3>(f, Side::Negative, R, delta);
  expect_valid_node<3>(f, Side::Negative, R, delta, down);
  EXPECT_NEAR(down.p[2], -std::sqrt(0.81 - 0.5), 1e-15);
  const std::vector<Vec3> swapped = {f[1], f[0], f[2]};
  const auto sw = virtual_node<3>(swapped, Side::Positive, R, delta);
  expect_valid_node<3>(swapped, Side::Positive, R, delta, sw);
  EXPECT_LT(sw.p[2], 0);
}

TEST(VirtualNode3D, EquilateralAndReproducible) {
  const std::vector<Vec3> f = {Vec3(1, 2, 3), Vec3(2, 2, 3), Vec3(1.5, 2 + std::sqrt(0.75), 3)};
  const double R = 1, delta = 0.1;
  const auto vn = virtual_node<3>(f, Side::Positive, R, delta);
  expect_valid_node<3>(f, Side::Positive, R, delta, vn);
  EXPECT_NEAR(vn.p[0], 1.5, 1e-12);
  EXPECT_NEAR(vn.p[1], 2 + std::sqrt(0.75) / 3, 1e-12);
  EXPECT_NEAR(vn.p[2], 3 + std::sqrt(0.81 - 1.0 / 3), 1e-12);
  for (int k = 0; k < 5; ++k) {
    EXPECT_TRUE(bit_equal<3>(virtual_node<3>(f, Side::Positive, R, delta).p, vn.p));
  }
}

TEST(VirtualNode3D, ObtuseTooWideAndCollinearDegenerate) {
  const double R = 1, delta = 0.1;
  // Longest edge 1.6 < 2(R - delta), yet the circumradius is 3.25.
  const std::vector<Vec3> obtuse = {Vec3(0, 0, 0), Vec3(1.6, 0, 0), Vec3(0.8, 0.1, 0)};
  EXPECT_EQ(virtual_node<3>(obtuse, Side::Positive, R, delta).status, VirtualNodeStatus::TooWide);
  const std::vector<Vec3> collinear = {Vec3(0, 0, 0), Vec3(1, 1, 1), Vec3(0.5, 0.5, 0.5)};
  EXPECT_EQ(virtual_node<3>(collinear, Side::Positive, R, delta).status,
            VirtualNodeStatus::Degenerate);
  const std::vector<Vec3> repeated = {Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0.5, 0, 0)};
  EXPECT_EQ(virtual_node<3>(repeated, Side::Negative, R, delta).status,
            VirtualNodeStatus::Degenerate);
}

// Right triangle 3-4-5: circumradius exactly 2.5. L = 2.5 is not too wide (but the node would be
// on the fence plane); L one ulp below 2.5 is too wide, decided exactly.
TEST(VirtualNode3D, ExactCircumradiusThreshold) {
  const std::vector<Vec3> f = {Vec3(0, 0, 0), Vec3(3, 0, 0), Vec3(0, 4, 0)};
  EXPECT_EQ(virtual_node<3>(f, Side::Positive, 3.0, 0.5).status, VirtualNodeStatus::VerifyFailed);
  const double R = std::nextafter(3.0, 0.0);
  ASSERT_LT(R - 0.5, 2.5);
  EXPECT_EQ(virtual_node<3>(f, Side::Positive, R, 0.5).status, VirtualNodeStatus::TooWide);
  const auto vn = virtual_node<3>(f, Side::Positive, 3.0, 0.4);
  expect_valid_node<3>(f, Side::Positive, 3.0, 0.4, vn);
}

TEST(VirtualNode3D, RandomFencesValid) {
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> pos(-50, 50), off(-0.9, 0.9);
  int ok = 0, wide = 0;
  for (int n = 0; n < 2000; ++n) {
    const double R = 2, delta = 0.1;
    const Vec3 a(pos(rng), pos(rng), pos(rng));
    const std::vector<Vec3> f = {a, a + Vec3(off(rng), off(rng), off(rng)) * 2,
                                 a + Vec3(off(rng), off(rng), off(rng)) * 2};
    const Side side = n % 2 ? Side::Positive : Side::Negative;
    const auto vn = virtual_node<3>(f, side, R, delta);
    if (vn.status == VirtualNodeStatus::TooWide) {
      const Vec3 u = f[1] - f[0], v = f[2] - f[0];
      const double rho = u.norm() * v.norm() * (f[1] - f[2]).norm() / (2 * u.cross(v).norm());
      EXPECT_GT(rho, (R - delta) * (1 - 1e-9));
      ++wide;
      continue;
    }
    if (vn.status == VirtualNodeStatus::VerifyFailed) continue;
    expect_valid_node<3>(f, side, R, delta, vn);
    ++ok;
  }
  EXPECT_GT(ok, 500);
  EXPECT_GT(wide, 100);
}

// ---- lattices grown from virtual nodes ----

// Grows a triangular lattice: every edge between lattice neighbours spawns virtual nodes on both
// sides. New nodes land (up to rounding) on lattice lines, giving many near-collinear triples.
TEST(Lattice2D, OrientationAgreesWithOracleForAllTriples) {
  const double R = 1, delta = 0.25, L = R - delta;
  std::vector<Vec2> pts = {Vec2(0.1, 0.2), Vec2(0.1 + L, 0.2)};
  std::vector<std::pair<int, int>> edges = {{0, 1}};
  for (std::size_t e = 0; e < edges.size() && pts.size() < 40; ++e) {
    const auto [i, j] = edges[e];
    for (Side side : {Side::Positive, Side::Negative}) {
      const auto vn = virtual_node<2>(std::vector<Vec2>{pts[i], pts[j]}, side, R, delta);
      ASSERT_TRUE(vn.ok());
      bool fresh = vn.p.norm() < 3;
      for (const Vec2& q : pts) fresh = fresh && (q - vn.p).norm() > 0.5 * L;
      if (!fresh) continue;
      pts.push_back(vn.p);
      const int k = static_cast<int>(pts.size()) - 1;
      edges.push_back({i, k});
      edges.push_back({j, k});
    }
  }
  ASSERT_GE(pts.size(), 30u);
  int near_collinear = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    for (std::size_t j = i + 1; j < pts.size(); ++j) {
      for (std::size_t k = j + 1; k < pts.size(); ++k) {
        const Vec2 &a = pts[i], &b = pts[j], &c = pts[k];
        ASSERT_EQ(to_int(orientation(a, b, c)), oracle_orientation(a, b, c));
        ASSERT_EQ(to_int(orientation(c, a, b)), oracle_orientation(a, b, c));
        const double det = (b - a)[0] * (c - a)[1] - (b - a)[1] * (c - a)[0];
        near_collinear += std::fabs(det) < 1e-12;
      }
    }
  }
  EXPECT_GT(near_collinear, 20);  // the test exercises lattice-line degeneracies
}

TEST(Lattice3D, OrientationAgreesWithOracleForAllQuadruples) {
  const double R = 1, delta = 0.2, L = R - delta;
  std::vector<Vec3> pts = {Vec3(0, 0, 0), Vec3(L, 0, 0), Vec3(L / 2, L * std::sqrt(0.75), 0)};
  std::vector<std::array<int, 3>> faces = {{0, 1, 2}};
  for (std::size_t f = 0; f < faces.size() && pts.size() < 22; ++f) {
    const auto [i, j, k] = faces[f];
    for (Side side : {Side::Positive, Side::Negative}) {
      const auto vn = virtual_node<3>(std::vector<Vec3>{pts[i], pts[j], pts[k]}, side, R, delta);
      if (!vn.ok()) continue;
      bool fresh = vn.p.norm() < 2.5;
      for (const Vec3& q : pts) fresh = fresh && (q - vn.p).norm() > 0.5 * L;
      if (!fresh) continue;
      pts.push_back(vn.p);
      const int m = static_cast<int>(pts.size()) - 1;
      faces.push_back({i, j, m});
      faces.push_back({i, k, m});
      faces.push_back({j, k, m});
    }
  }
  ASSERT_GE(pts.size(), 15u);
  const std::size_t n = pts.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      for (std::size_t k = j + 1; k < n; ++k)
        for (std::size_t l = k + 1; l < n; ++l) {
          ASSERT_EQ(to_int(orientation(pts[i], pts[j], pts[k], pts[l])),
                    oracle_orientation(pts[i], pts[j], pts[k], pts[l]));
        }
}

// ---- degenerate candidates ----

template <int D>
void expect_sorted_by_target(const std::vector<DegenerateCandidate<D>>& c, const Vec<D>& target) {
  for (std::size_t i = 1; i < c.size(); ++i) {
    const Q d0 = qdist2<D>(c[i - 1].p, target), d1 = qdist2<D>(c[i].p, target);
    EXPECT_TRUE(d0 < d1 || (d0 == d1 && c[i - 1].sample < c[i].sample)) << i;
  }
}

TEST(DegenerateVertex2D, CountOrderDistanceAhead) {
  const Vec2 v(0, 0), g(1, 0), target(10, 0);
  const double R = 1, delta = 0.1;
  const auto c = degenerate_vertex_candidates<2>(v, g, target, R, delta);
  ASSERT_EQ(c.size(), 11u);
  // Symmetric +-angle pairs tie exactly; ties go to the lower sample index.
  for (int i = 0; i < 11; ++i) EXPECT_EQ(c[i].sample, i);
  EXPECT_EQ(c[0].p, Vec2(0.9, 0));
  for (const auto& x : c) {
    EXPECT_NEAR(x.p.norm(), R - delta, 1e-9 * R);
    EXPECT_EQ(oracle_ahead<2>(v, g, x.p), 1);
    EXPECT_TRUE(oracle_within<2>(x.p, v, R));
  }
  expect_sorted_by_target<2>(c, target);
  // Sample 1 is +15 degrees (counter-clockwise), sample 2 is -15 degrees.
  EXPECT_GT(c[1].p[1], 0);
  EXPECT_LT(c[2].p[1], 0);
  EXPECT_NEAR(c[10].p[1], -0.9 * std::sin(75 * M_PI / 180), 1e-12);
}

TEST(DegenerateVertex2D, OffAxisTargetAndEmptyCases) {
  const Vec2 v(2, -1), g(3, 4);
  const Vec2 target = v + Vec2(-40, 70);
  const auto c = degenerate_vertex_candidates<2>(v, g, target, 1.0, 0.1);
  ASSERT_EQ(c.size(), 11u);
  expect_sorted_by_target<2>(c, target);
  std::set<int> samples;
  for (const auto& x : c) samples.insert(x.sample);
  EXPECT_EQ(samples.size(), 11u);
  // The target direction is +66.6 degrees from g; the nearest sample direction is +60 (sample 7).
  EXPECT_EQ(c[0].sample, 7);
  EXPECT_TRUE(degenerate_vertex_candidates<2>(v, Vec2(0, 0), target, 1.0, 0.1).empty());
  EXPECT_TRUE(degenerate_vertex_candidates<2>(v, g, target, 1.0, 1.0).empty());
  const auto again = degenerate_vertex_candidates<2>(v, g, target, 1.0, 0.1);
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_TRUE(bit_equal<2>(c[i].p, again[i].p));
    EXPECT_EQ(c[i].sample, again[i].sample);
  }
}

TEST(DegenerateVertex3D, CountOrderDistanceAhead) {
  const Vec3 v(1, 2, 3), g(0, 0, 2), target(1, 2, 100);
  const double R = 2, delta = 0.2;
  const auto c = degenerate_vertex_candidates<3>(v, g, target, R, delta);
  ASSERT_EQ(c.size(), 41u);
  EXPECT_EQ(c[0].sample, 0);
  EXPECT_EQ(c[0].p, Vec3(1, 2, 3 + 1.8));
  std::set<int> samples;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto& x = c[i];
    samples.insert(x.sample);
    EXPECT_NEAR((x.p - v).norm(), R - delta, 1e-9 * R);
    EXPECT_EQ(oracle_ahead<3>(v, g, x.p), 1);
    EXPECT_TRUE(oracle_within<3>(x.p, v, R));
    // Rings by polar angle: samples 1..8 at 15 degrees, 9..16 at 30, ...
    if (i > 0) {
      EXPECT_EQ((x.sample - 1) / 8, static_cast<int>(i - 1) / 8) << i;
    }
    const double polar = std::acos((x.p - v).normalized().dot(Vec3(0, 0, 1))) * 180 / M_PI;
    EXPECT_NEAR(polar, x.sample == 0 ? 0 : 15 * ((x.sample - 1) / 8 + 1), 1e-5);
  }
  EXPECT_EQ(samples.size(), 41u);
  expect_sorted_by_target<3>(c, target);
}

TEST(DegenerateVertex3D, RandomDirectionsValid) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(-10, 10);
  for (int n = 0; n < 200; ++n) {
    const Vec3 v(u(rng), u(rng), u(rng)), target(u(rng), u(rng), u(rng));
    const Vec3 g = n % 4 == 0 ? Vec3(0, u(rng), 0) : target - v;
    const auto c = degenerate_vertex_candidates<3>(v, g, target, 1.5, 0.3);
    ASSERT_EQ(c.size(), 41u);
    for (const auto& x : c) {
      EXPECT_NEAR((x.p - v).norm(), 1.2, 1.5e-9);
      EXPECT_EQ(oracle_ahead<3>(v, g, x.p), 1);
    }
    expect_sorted_by_target<3>(c, target);
  }
  EXPECT_TRUE(
      degenerate_vertex_candidates<3>(Vec3(1, 1, 1), Vec3::Zero(), Vec3(5, 5, 5), 1, 0.1).empty());
}

TEST(DegenerateEdge, CountOrderDistanceAhead) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), g(0, 1, 0), target(0.5, 10, 0);
  const double R = 1, delta = 0.1;
  const auto c = degenerate_edge_candidates(a, b, g, target, R, delta);
  ASSERT_EQ(c.size(), 11u);
  for (int i = 0; i < 11; ++i) EXPECT_EQ(c[i].sample, i);
  const double radius = std::sqrt(0.81 - 0.25);
  EXPECT_EQ(c[0].p[0], 0.5);
  EXPECT_NEAR(c[0].p[1], radius, 1e-15);
  EXPECT_EQ(c[0].p[2], 0.0);
  // Positive angles turn right-handedly about b - a = +x: from +y towards +z.
  EXPECT_GT(c[1].p[2], 0);
  EXPECT_LT(c[2].p[2], 0);
  for (const auto& x : c) {
    EXPECT_NEAR((x.p - a).norm(), R - delta, 1e-9 * R);
    EXPECT_NEAR((x.p - b).norm(), R - delta, 1e-9 * R);
    EXPECT_GT(x.p[1], 0);  // strictly ahead along w = g
    EXPECT_TRUE(oracle_within<3>(x.p, a, R) && oracle_within<3>(x.p, b, R));
  }
  expect_sorted_by_target<3>(c, target);
}

TEST(DegenerateEdge, ParallelShortAndLongEdges) {
  const Vec3 a(1, 2, 3), b(2, 3, 4);
  EXPECT_TRUE(degenerate_edge_candidates(a, b, Vec3(2, 2, 2), Vec3(9, 9, 9), 1, 0.1).empty());
  EXPECT_TRUE(degenerate_edge_candidates(a, b, Vec3(-1, -1, -1), Vec3(9, 9, 9), 1, 0.1).empty());
  EXPECT_TRUE(degenerate_edge_candidates(a, b, Vec3::Zero(), Vec3(9, 9, 9), 1, 0.1).empty());
  EXPECT_TRUE(degenerate_edge_candidates(a, a, Vec3(0, 1, 0), Vec3(9, 9, 9), 1, 0.1).empty());
  // |ab| = sqrt(3) > 2 (R - delta) = 1.6: no point at distance R - delta from both ends.
  EXPECT_TRUE(degenerate_edge_candidates(a, b, Vec3(0, 1, 0), Vec3(9, 9, 9), 1, 0.2).empty());
  // g oblique to the edge: w = g minus its edge component; everything strictly ahead along w.
  const Vec3 g(1, 3, -2), target = a + Vec3(4, 9, -3);
  const auto c = degenerate_edge_candidates(a, b, g, target, 1.2, 0.1);
  ASSERT_EQ(c.size(), 11u);
  for (const auto& x : c) {
    EXPECT_EQ(ahead_of_edge(a, b, g, x.p), Sign::Positive);
    EXPECT_NEAR((x.p - a).norm(), 1.1, 1.2e-9);
    EXPECT_NEAR((x.p - b).norm(), 1.1, 1.2e-9);
  }
  expect_sorted_by_target<3>(c, target);
}

}  // namespace
}  // namespace ripsnav
