// Exact predicates against hand-built expectations and an independent Exact_rational oracle.
// Near-degenerate tests also check that the naive double formula gets the sign wrong at least
// once, so they cannot pass vacuously.
#include "geometry/predicates.hpp"

#include <CGAL/Exact_rational.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <ostream>
#include <random>
#include <vector>

namespace ripsnav {
void PrintTo(Sign s, std::ostream* os) { *os << "Sign(" << to_int(s) << ")"; }
void PrintTo(Side s, std::ostream* os) { *os << "Side(" << to_int(s) << ")"; }
}  // namespace ripsnav

namespace ripsnav {
namespace {

using Q = CGAL::Exact_rational;

// ---- oracle (exact rationals, written independently of the implementation) ----

Sign sign_of(const Q& x) { return x > 0 ? Sign::Positive : (x < 0 ? Sign::Negative : Sign::Zero); }
Sign sign_of(double x) { return x > 0 ? Sign::Positive : (x < 0 ? Sign::Negative : Sign::Zero); }

template <int D>
std::vector<Q> qv(const Vec<D>& p) {
  std::vector<Q> v;
  for (int i = 0; i < D; ++i) v.emplace_back(p[i]);
  return v;
}
std::vector<Q> qsub(const std::vector<Q>& a, const std::vector<Q>& b) {
  std::vector<Q> r;
  for (std::size_t i = 0; i < a.size(); ++i) r.push_back(a[i] - b[i]);
  return r;
}
Q qdot(const std::vector<Q>& a, const std::vector<Q>& b) {
  Q s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

Sign oracle_orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  const auto u = qsub(qv<2>(b), qv<2>(a)), v = qsub(qv<2>(c), qv<2>(a));
  return sign_of(u[0] * v[1] - u[1] * v[0]);
}
Sign oracle_orientation(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const auto u = qsub(qv<3>(b), qv<3>(a)), v = qsub(qv<3>(c), qv<3>(a)),
             w = qsub(qv<3>(d), qv<3>(a));
  return sign_of(u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
                 u[2] * (v[0] * w[1] - v[1] * w[0]));
}
template <int D>
Sign oracle_distance(const Vec<D>& p, const Vec<D>& q, double R) {
  const auto d = qsub(qv<D>(p), qv<D>(q));
  return sign_of(qdot(d, d) - Q(R) * Q(R));
}
template <int D>
Sign oracle_ahead(const Vec<D>& o, const Vec<D>& g, const Vec<D>& p) {
  return sign_of(qdot(qsub(qv<D>(p), qv<D>(o)), qv<D>(g)));
}
// Projects g orthogonally to the edge with rationals, then takes the plain dot product.
Sign oracle_ahead_edge(const Vec3& a, const Vec3& b, const Vec3& g, const Vec3& p) {
  const auto e = qsub(qv<3>(b), qv<3>(a));
  const Q ee = qdot(e, e);
  if (ee == 0) return Sign::Zero;
  const auto gq = qv<3>(g);
  const Q k = qdot(gq, e) / ee;
  std::vector<Q> w;
  for (int i = 0; i < 3; ++i) w.push_back(gq[i] - k * e[i]);
  return sign_of(qdot(qsub(qv<3>(p), qv<3>(a)), w));
}
// Clamped rational projection parameter, then the squared distance to the closest point.
template <int D>
Sign oracle_segment(const Vec<D>& p, const Vec<D>& a, const Vec<D>& b, double c) {
  const auto e = qsub(qv<D>(b), qv<D>(a));
  const auto w = qsub(qv<D>(p), qv<D>(a));
  const Q ee = qdot(e, e);
  Q t = ee == 0 ? Q(0) : qdot(w, e) / ee;
  if (t < 0) t = 0;
  if (t > 1) t = 1;
  std::vector<Q> r;
  for (int i = 0; i < D; ++i) r.push_back(w[i] - t * e[i]);
  return sign_of(qdot(r, r) - Q(c) * Q(c));
}

// ---- naive double formulas (what the exact predicates replace) ----

Sign naive_orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  return sign_of((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}
Sign naive_orientation(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 u = b - a, v = c - a, w = d - a;
  return sign_of(u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
                 u[2] * (v[0] * w[1] - v[1] * w[0]));
}
bool naive_within2(const Vec2& p, const Vec2& q, double R) {
  const double dx = p[0] - q[0], dy = p[1] - q[1];
  return dx * dx + dy * dy <= R * R;
}
template <int D>
Sign naive_ahead(const Vec<D>& o, const Vec<D>& g, const Vec<D>& p) {
  double s = 0;
  for (int i = 0; i < D; ++i) s += (p[i] - o[i]) * g[i];
  return sign_of(s);
}
Sign naive_ahead_edge(const Vec3& a, const Vec3& b, const Vec3& g, const Vec3& p) {
  const Vec3 e = b - a, w = p - a;
  return sign_of(w.dot(g) * e.dot(e) - g.dot(e) * w.dot(e));
}
template <int D>
Sign naive_segment(const Vec<D>& p, const Vec<D>& a, const Vec<D>& b, double c) {
  const Vec<D> e = b - a;
  double t = e.dot(e) == 0 ? 0 : (p - a).dot(e) / e.dot(e);
  t = std::clamp(t, 0.0, 1.0);
  const Vec<D> r = p - (a + t * e);
  return sign_of(r.dot(r) - c * c);
}

// ---- input helpers ----

double nudge(double x, int ulps) {
  for (; ulps > 0; --ulps) x = std::nextafter(x, HUGE_VAL);
  for (; ulps < 0; ++ulps) x = std::nextafter(x, -HUGE_VAL);
  return x;
}

struct Gen {
  std::mt19937_64 rng;
  explicit Gen(std::uint64_t seed) : rng(seed) {}
  double uni(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); }
  template <int D>
  Vec<D> vec(double lo, double hi) {
    Vec<D> v;
    for (int i = 0; i < D; ++i) v[i] = uni(lo, hi);
    return v;
  }
  template <int D>
  Vec<D> grid(int lo, int hi) {
    Vec<D> v;
    for (int i = 0; i < D; ++i) v[i] = integer(lo, hi);
    return v;
  }
  template <int D>
  Vec<D> nudged(Vec<D> v, int max_ulps) {
    for (int i = 0; i < D; ++i) v[i] = nudge(v[i], integer(-max_ulps, max_ulps));
    return v;
  }
};

// ---- orientation ----

TEST(Orientation2D, HandBuilt) {
  EXPECT_EQ(orientation(Vec2(0, 0), Vec2(1, 0), Vec2(0, 1)), Sign::Positive);
  EXPECT_EQ(orientation(Vec2(0, 0), Vec2(0, 1), Vec2(1, 0)), Sign::Negative);
  EXPECT_EQ(orientation(Vec2(0, 0), Vec2(1, 1), Vec2(2, 2)), Sign::Zero);
  EXPECT_EQ(orientation(Vec2(1, 2), Vec2(1, 2), Vec2(5, -3)), Sign::Zero);
  EXPECT_EQ(orientation(Vec2(-1, -1), Vec2(3, 1), Vec2(7, 3)), Sign::Zero);
  EXPECT_EQ(orientation(Vec2(-1, -1), Vec2(3, 1), Vec2(7, 3.5)), Sign::Positive);
}

TEST(Orientation3D, HandBuilt) {
  const Vec3 o(0, 0, 0), x(1, 0, 0), y(0, 1, 0);
  EXPECT_EQ(orientation(o, x, y, Vec3(0, 0, 1)), Sign::Positive);
  EXPECT_EQ(orientation(o, x, y, Vec3(0, 0, -1)), Sign::Negative);
  EXPECT_EQ(orientation(o, y, x, Vec3(0, 0, 1)), Sign::Negative);
  EXPECT_EQ(orientation(o, x, y, Vec3(5, -7, 0)), Sign::Zero);
  EXPECT_EQ(orientation(Vec3(1, 1, 1), Vec3(2, 3, 4), Vec3(3, 5, 7), Vec3(0, 9, 2)), Sign::Zero);
  EXPECT_EQ(orientation(Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(0, 0, 0)),
            Sign::Negative);
}

TEST(SideOfFence, MatchesOrientationInGivenOrder) {
  const std::vector<Vec2> f2 = {Vec2(0, 0), Vec2(2, 0)};
  const std::vector<Vec2> r2 = {Vec2(2, 0), Vec2(0, 0)};
  EXPECT_EQ(side_of_fence<2>(f2, Vec2(1, 1)), Side::Positive);
  EXPECT_EQ(side_of_fence<2>(r2, Vec2(1, 1)), Side::Negative);
  EXPECT_EQ(side_of_fence<2>(f2, Vec2(7, 0)), Side::OnHyperplane);
  const std::vector<Vec3> f3 = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  const std::vector<Vec3> r3 = {Vec3(1, 0, 0), Vec3(0, 0, 0), Vec3(0, 1, 0)};
  EXPECT_EQ(side_of_fence<3>(f3, Vec3(0.2, 0.2, 3)), Side::Positive);
  EXPECT_EQ(side_of_fence<3>(r3, Vec3(0.2, 0.2, 3)), Side::Negative);
  EXPECT_EQ(side_of_fence<3>(f3, Vec3(-4, 9, 0)), Side::OnHyperplane);
}

// Kettner et al.'s classroom example: a walks over a 64x64 ulp grid near the line y = x through
// b and c; the naive determinant reports wrong signs for a sizeable part of the grid.
TEST(Orientation2D, UlpGridNearLine) {
  const Vec2 b(12, 12), c(24, 24);
  int naive_wrong = 0, zeros = 0;
  double x = 0.5;
  for (int i = 0; i < 64; ++i, x = std::nextafter(x, 1.0)) {
    double y = 0.5;
    for (int j = 0; j < 64; ++j, y = std::nextafter(y, 1.0)) {
      const Vec2 a(x, y);
      const Sign want = oracle_orientation(a, b, c);
      ASSERT_EQ(orientation(a, b, c), want) << i << "," << j;
      ASSERT_EQ(orientation(b, c, a), want);
      ASSERT_EQ(orientation(c, b, a), static_cast<Sign>(-to_int(want)));
      naive_wrong += naive_orientation(a, b, c) != want;
      zeros += want == Sign::Zero;
    }
  }
  EXPECT_EQ(zeros, 64);  // exactly the diagonal x == y is on the line
  EXPECT_GT(naive_wrong, 100);
}

// Points rounded onto the line through a and b, then moved by a few ulps.
TEST(Orientation2D, RoundedOntoLineThenNudged) {
  Gen gen(11);
  int naive_wrong = 0;
  for (int n = 0; n < 4000; ++n) {
    const Vec2 a = gen.vec<2>(-100, 100), b = gen.vec<2>(-100, 100);
    const double t = gen.uni(-3, 3);
    const Vec2 on = a + t * (b - a);
    const Vec2 c = gen.nudged<2>(on, 2);
    const Sign want = oracle_orientation(a, b, c);
    ASSERT_EQ(orientation(a, b, c), want);
    naive_wrong += naive_orientation(a, b, c) != want;
  }
  EXPECT_GT(naive_wrong, 0);
}

TEST(Orientation3D, RoundedOntoPlaneThenNudged) {
  Gen gen(12);
  int naive_wrong = 0;
  for (int n = 0; n < 4000; ++n) {
    const Vec3 a = gen.vec<3>(-50, 50), b = gen.vec<3>(-50, 50), c = gen.vec<3>(-50, 50);
    const double s = gen.uni(-2, 2), t = gen.uni(-2, 2);
    const Vec3 on = a + s * (b - a) + t * (c - a);
    const Vec3 d = gen.nudged<3>(on, 2);
    const Sign want = oracle_orientation(a, b, c, d);
    ASSERT_EQ(orientation(a, b, c, d), want);
    ASSERT_EQ(side_of_fence<3>(std::vector<Vec3>{a, b, c}, d), to_side(want));
    naive_wrong += naive_orientation(a, b, c, d) != want;
  }
  EXPECT_GT(naive_wrong, 0);
}

// ---- distances ----

TEST(Within, ExactlyAtR) {
  EXPECT_TRUE(within<2>(Vec2(0, 0), Vec2(6, 8), 10));
  EXPECT_EQ(compare_distance<2>(Vec2(0, 0), Vec2(6, 8), 10), Sign::Zero);
  EXPECT_EQ(compare_distance<2>(Vec2(6, 8), Vec2(0, 0), 10), Sign::Zero);
  EXPECT_EQ(compare_distance<2>(Vec2(0, 0), Vec2(6, 8), std::nextafter(10.0, 0.0)), Sign::Positive);
  EXPECT_FALSE(within<2>(Vec2(0, 0), Vec2(6, 8), std::nextafter(10.0, 0.0)));
  EXPECT_EQ(compare_distance<2>(Vec2(0, 0), Vec2(6, 8), std::nextafter(10.0, 11.0)),
            Sign::Negative);
  EXPECT_FALSE(within<2>(Vec2(0, 0), Vec2(6, std::nextafter(8.0, 9.0)), 10));

  EXPECT_TRUE(within<3>(Vec3(0, 0, 0), Vec3(2, 3, 6), 7));
  EXPECT_EQ(compare_distance<3>(Vec3(0, 0, 0), Vec3(2, 3, 6), 7), Sign::Zero);
  EXPECT_EQ(compare_distance<3>(Vec3(1, 1, 1), Vec3(3, 4, 7), 7), Sign::Zero);
  EXPECT_FALSE(within<3>(Vec3(0, 0, 0), Vec3(2, 3, std::nextafter(6.0, 7.0)), 7));
  EXPECT_EQ(compare_distance<3>(Vec3(0, 0, 0), Vec3(2, 3, 6), 7.5), Sign::Negative);

  EXPECT_TRUE(within<2>(Vec2(-1e300, 0), Vec2(1e300, 0), HUGE_VAL));
  EXPECT_EQ(compare_distance<2>(Vec2(3, 4), Vec2(3, 4), 0), Sign::Zero);
  EXPECT_TRUE(within<2>(Vec2(3, 4), Vec2(3, 4), 0));
  EXPECT_EQ(compare_distance<2>(Vec2(3, 4), Vec2(3, 4), 1e-300), Sign::Negative);
  EXPECT_EQ(compare_distance<2>(Vec2(3, 4), Vec2(3, std::nextafter(4.0, 5.0)), 0), Sign::Positive);
  // Subnormal and huge magnitudes go to the exact path and stay exact.
  const double tiny = std::ldexp(1.0, -1074);  // smallest subnormal
  EXPECT_EQ(compare_distance<2>(Vec2(0, 0), Vec2(6 * tiny, 8 * tiny), 10 * tiny), Sign::Zero);
  EXPECT_EQ(compare_distance<2>(Vec2(0, 0), Vec2(6 * tiny, 8 * tiny), 9 * tiny), Sign::Positive);
  EXPECT_EQ(compare_distance<2>(Vec2(0, 0), Vec2(0x1.8p1000, 0x1p1001), 0x1.4p1001), Sign::Zero);
  EXPECT_EQ(compare_distance<2>(Vec2(-0x1p1023, 0), Vec2(0x1p1023, 0), 0x1.fffffffffffffp1023),
            Sign::Positive);
}

// R = 0.1 is not a dyadic number, so R*R rounds. Exactly, |p - q|^2 = 0.1^2 + 2.5e-19 > R^2, but
// both the naive formula and a comparison against the rounded R*R say "within".
TEST(Within, RoundedRSquaredIsNotEnough) {
  const double R = 0.1;
  const Vec2 p(0, 0), q(0.1, 5e-10);
  EXPECT_EQ(oracle_distance<2>(p, q, R), Sign::Positive);
  EXPECT_EQ(compare_distance<2>(p, q, R), Sign::Positive);
  EXPECT_FALSE(within<2>(p, q, R));
  EXPECT_TRUE(naive_within2(p, q, R));
  const Q dist2 = Q(0.1) * Q(0.1) + Q(5e-10) * Q(5e-10);
  EXPECT_LE(dist2, Q(R * R));  // "exact squared distance vs rounded R*R" is wrong as well
  EXPECT_EQ(compare_distance<2>(p, Vec2(0.1, 0), R), Sign::Zero);
  EXPECT_EQ(compare_distance<2>(Vec2(0.2, 0.3), Vec2(0.2, 0.4), R),
            oracle_distance<2>(Vec2(0.2, 0.3), Vec2(0.2, 0.4), R));
}

// Seeded search for pairs whose rounded difference or squared distance lands on the wrong side
// of R.
TEST(Within, RoundingAcrossRAgreesWithOracle) {
  Gen gen(13);
  int naive_wrong = 0;
  for (int n = 0; n < 10000; ++n) {
    const double R = n % 3 == 0 ? 0.1 * gen.integer(1, 30) : gen.uni(0.01, 50);
    const double ang = gen.uni(0, 6.283185307179586);
    const Vec2 p = gen.vec<2>(-1000, 1000);
    Vec2 q = p + R * Vec2(std::cos(ang), std::sin(ang));
    q = gen.nudged<2>(q, 3);
    const Sign want = oracle_distance<2>(p, q, R);
    ASSERT_EQ(compare_distance<2>(p, q, R), want) << n;
    ASSERT_EQ(within<2>(p, q, R), want != Sign::Positive);
    naive_wrong += naive_within2(p, q, R) != (want != Sign::Positive);
  }
  EXPECT_GT(naive_wrong, 0);
}

TEST(Within, Random3DAgreesWithOracle) {
  Gen gen(14);
  int zeros = 0;
  for (int n = 0; n < 10000; ++n) {
    Vec3 p, q;
    double R;
    switch (n % 3) {
      case 0:  // integer grid: many exact ties (Pythagorean quadruples)
        p = gen.grid<3>(-6, 6);
        q = gen.grid<3>(-6, 6);
        R = gen.integer(0, 12);
        break;
      case 1: {
        p = gen.vec<3>(-100, 100);
        R = gen.uni(0, 20);
        const Vec3 dir = gen.vec<3>(-1, 1).normalized();
        q = gen.nudged<3>(p + R * dir, 4);
        break;
      }
      default:
        p = gen.vec<3>(-1e-3, 1e-3) * std::ldexp(1.0, gen.integer(-600, 600));
        q = gen.vec<3>(-1e-3, 1e-3) * std::ldexp(1.0, gen.integer(-600, 600));
        R = gen.uni(0, 1e-3) * std::ldexp(1.0, gen.integer(-600, 600));
    }
    const Sign want = oracle_distance<3>(p, q, R);
    ASSERT_EQ(compare_distance<3>(p, q, R), want) << n;
    ASSERT_EQ(within<3>(p, q, R), want != Sign::Positive);
    zeros += want == Sign::Zero;
  }
  EXPECT_GT(zeros, 10);
}

// ---- affine independence ----

TEST(AffinelyIndependent, HandBuilt) {
  using V2 = std::vector<Vec2>;
  using V3 = std::vector<Vec3>;
  EXPECT_TRUE(affinely_independent<2>(V2{Vec2(1, 1)}));
  EXPECT_FALSE(affinely_independent<2>(V2{Vec2(1, 1), Vec2(1, 1)}));
  EXPECT_TRUE(affinely_independent<2>(V2{Vec2(1, 1), Vec2(1, std::nextafter(1.0, 2.0))}));
  EXPECT_FALSE(affinely_independent<2>(V2{Vec2(0, 0), Vec2(1, 2), Vec2(3, 6)}));
  EXPECT_TRUE(affinely_independent<2>(V2{Vec2(0, 0), Vec2(1, 2), Vec2(3, 6.5)}));
  EXPECT_TRUE(affinely_independent<3>(V3{Vec3(1, 2, 3)}));
  EXPECT_FALSE(affinely_independent<3>(V3{Vec3(1, 2, 3), Vec3(1, 2, 3)}));
  EXPECT_TRUE(affinely_independent<3>(V3{Vec3(1, 2, 3), Vec3(1, 2, 4)}));
  EXPECT_FALSE(affinely_independent<3>(V3{Vec3(0, 0, 0), Vec3(1, 2, 3), Vec3(-2, -4, -6)}));
  EXPECT_TRUE(affinely_independent<3>(V3{Vec3(0, 0, 0), Vec3(1, 2, 3), Vec3(-2, -4, -5)}));
  EXPECT_FALSE(
      affinely_independent<3>(V3{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(3, 4, 0)}));
  EXPECT_TRUE(
      affinely_independent<3>(V3{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(3, 4, 1e-300)}));
}

// 3D points rounded onto a line and nudged: collinearity must match the oracle (all three 2x2
// minors of the cross product zero), while the naive cross product errs.
TEST(AffinelyIndependent, RoundedOntoLine3D) {
  Gen gen(15);
  int naive_wrong = 0, collinear = 0;
  for (int n = 0; n < 4000; ++n) {
    Vec3 a = gen.vec<3>(-100, 100), b = gen.vec<3>(-100, 100);
    Vec3 c = gen.nudged<3>(a + gen.uni(-2, 2) * (b - a), 1);
    if (n % 4 == 0) {  // exactly collinear grid triples, also a nudged copy
      a = gen.grid<3>(-3, 3);
      b = gen.grid<3>(-3, 3);
      c = a + gen.integer(-3, 3) * (b - a);
      const int k = gen.integer(0, 2);
      if (n % 8 == 0) c[k] = std::nextafter(c[k], 100.0);
    }
    const auto u = qsub(qv<3>(b), qv<3>(a)), v = qsub(qv<3>(c), qv<3>(a));
    const bool want =
        !(u[1] * v[2] == u[2] * v[1] && u[2] * v[0] == u[0] * v[2] && u[0] * v[1] == u[1] * v[0]);
    ASSERT_EQ(affinely_independent<3>(std::vector<Vec3>{a, b, c}), want) << n;
    collinear += !want;
    const Vec3 cr = (b - a).cross(c - a);
    naive_wrong += (cr != Vec3::Zero()) != want;
  }
  EXPECT_GT(naive_wrong, 0);
  EXPECT_GT(collinear, 0);
}

TEST(AffinelyIndependent, RandomAgreesWithOracle) {
  Gen gen(16);
  for (int n = 0; n < 10000; ++n) {
    std::vector<Vec3> pts;
    for (int k = 0; k < 4; ++k) pts.push_back(gen.grid<3>(-2, 2));
    if (n % 2)
      pts[3] = gen.nudged<3>(pts[0] + 0.5 * (pts[1] - pts[0]) + 0.25 * (pts[2] - pts[0]), 1);
    const bool want = oracle_orientation(pts[0], pts[1], pts[2], pts[3]) != Sign::Zero;
    ASSERT_EQ(affinely_independent<3>(pts), want);
    std::vector<Vec2> p2 = {pts[0].head<2>(), pts[1].head<2>(), pts[2].head<2>()};
    ASSERT_EQ(affinely_independent<2>(p2), oracle_orientation(p2[0], p2[1], p2[2]) != Sign::Zero);
  }
}

// ---- ahead ----

TEST(AheadOfPoint, HandBuilt) {
  EXPECT_EQ(ahead_of_point<2>(Vec2(0, 0), Vec2(1, 0), Vec2(1, 5)), Sign::Positive);
  EXPECT_EQ(ahead_of_point<2>(Vec2(0, 0), Vec2(1, 0), Vec2(0, 5)), Sign::Zero);
  EXPECT_EQ(ahead_of_point<2>(Vec2(0, 0), Vec2(1, 0), Vec2(-1e-300, 5)), Sign::Negative);
  EXPECT_EQ(ahead_of_point<2>(Vec2(1, 1), Vec2(1, 1), Vec2(2, 0)), Sign::Zero);
  // (p - o).g = 1e-400 underflows to 0 in doubles.
  EXPECT_EQ(ahead_of_point<2>(Vec2(0, 0), Vec2(1e-200, 0), Vec2(1e-200, 5)), Sign::Positive);
  EXPECT_EQ(naive_ahead<2>(Vec2(0, 0), Vec2(1e-200, 0), Vec2(1e-200, 5)), Sign::Zero);
  EXPECT_EQ(ahead_of_point<2>(Vec2(1, 1), Vec2(0, 0), Vec2(2, 0)), Sign::Zero);
  // p - o = (2, -1, 0) and (2, -1, 1); g = (1, 2, 2).
  EXPECT_EQ(ahead_of_point<3>(Vec3(1, 2, 3), Vec3(1, 2, 2), Vec3(3, 1, 3)), Sign::Zero);
  EXPECT_EQ(ahead_of_point<3>(Vec3(1, 2, 3), Vec3(1, 2, 2), Vec3(3, 1, 4)), Sign::Positive);
  EXPECT_EQ(ahead_of_point<3>(Vec3(1, 2, 3), Vec3(-1, -2, -2), Vec3(3, 1, 4)), Sign::Negative);
}

TEST(AheadOfPoint, NearPerpendicularAgreesWithOracle) {
  Gen gen(17);
  int naive_wrong2 = 0, naive_wrong3 = 0;
  for (int n = 0; n < 5000; ++n) {
    const Vec2 o = gen.vec<2>(-100, 100), g = gen.vec<2>(-10, 10);
    const Vec2 p = gen.nudged<2>(o + gen.uni(-50, 50) * Vec2(-g[1], g[0]), 2);
    const Sign want = oracle_ahead<2>(o, g, p);
    ASSERT_EQ(ahead_of_point<2>(o, g, p), want);
    naive_wrong2 += naive_ahead<2>(o, g, p) != want;

    const Vec3 o3 = gen.vec<3>(-100, 100), g3 = gen.vec<3>(-10, 10);
    const Vec3 perp = g3.cross(gen.vec<3>(-1, 1));
    const Vec3 p3 = gen.nudged<3>(o3 + gen.uni(-5, 5) * perp, 2);
    const Sign want3 = oracle_ahead<3>(o3, g3, p3);
    ASSERT_EQ(ahead_of_point<3>(o3, g3, p3), want3);
    naive_wrong3 += naive_ahead<3>(o3, g3, p3) != want3;
  }
  EXPECT_GT(naive_wrong2, 0);
  EXPECT_GT(naive_wrong3, 0);
}

TEST(AheadOfEdge, HandBuilt) {
  const Vec3 a(0, 0, 0), b(1, 0, 0), g(0, 1, 0);
  EXPECT_EQ(ahead_of_edge(a, b, g, Vec3(5, 1, 0)), Sign::Positive);
  EXPECT_EQ(ahead_of_edge(a, b, g, Vec3(5, -1, 3)), Sign::Negative);
  EXPECT_EQ(ahead_of_edge(a, b, g, Vec3(7, 0, 9)), Sign::Zero);
  // Only the part of g orthogonal to the edge counts.
  EXPECT_EQ(ahead_of_edge(a, b, Vec3(100, 1, 0), Vec3(-50, 0.5, 0)), Sign::Positive);
  EXPECT_EQ(ahead_of_edge(a, b, Vec3(100, 1, 0), Vec3(50, -0.5, 0)), Sign::Negative);
  // g parallel to the edge: Zero everywhere.
  EXPECT_EQ(ahead_of_edge(a, b, Vec3(2, 0, 0), Vec3(5, 1, 0)), Sign::Zero);
  EXPECT_EQ(ahead_of_edge(Vec3(1, 1, 1), Vec3(2, 3, 4), Vec3(-3, -6, -9), Vec3(5, -1, 2)),
            Sign::Zero);
  EXPECT_EQ(ahead_of_edge(Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(0, 1, 0), Vec3(5, 4, 2)), Sign::Zero);
}

TEST(AheadOfEdge, NearBoundaryAgreesWithOracle) {
  Gen gen(18);
  int naive_wrong = 0, zeros = 0;
  for (int n = 0; n < 5000; ++n) {
    Vec3 a, b, g, p;
    if (n % 5 == 0) {  // grid: exact zeros, including g parallel to the edge
      a = gen.grid<3>(-3, 3);
      b = gen.grid<3>(-3, 3);
      g = n % 10 == 0 ? (b - a) * gen.integer(-2, 2) : gen.grid<3>(-3, 3);
      p = gen.grid<3>(-3, 3);
    } else {
      a = gen.vec<3>(-50, 50);
      b = gen.vec<3>(-50, 50);
      g = gen.vec<3>(-5, 5);
      const Vec3 e = b - a;
      const Vec3 w = g - g.dot(e) / e.dot(e) * e;
      const Vec3 inplane = w.cross(e);  // orthogonal to w
      p = gen.nudged<3>(a + gen.uni(-2, 2) * e + gen.uni(-1, 1) * inplane, 2);
    }
    const Sign want = oracle_ahead_edge(a, b, g, p);
    ASSERT_EQ(ahead_of_edge(a, b, g, p), want) << n;
    naive_wrong += naive_ahead_edge(a, b, g, p) != want;
    zeros += want == Sign::Zero;
  }
  EXPECT_GT(naive_wrong, 0);
  EXPECT_GT(zeros, 0);
}

// ---- point-segment distance ----

TEST(PointSegmentDistance, HandBuilt2D) {
  const Vec2 a(0, 0), b(4, 0);
  EXPECT_EQ(compare_point_segment_distance<2>(Vec2(2, 3), a, b, 3), Sign::Zero);
  EXPECT_EQ(compare_point_segment_distance<2>(Vec2(2, 3), a, b, 2.5), Sign::Positive);
  EXPECT_EQ(compare_point_segment_distance<2>(Vec2(2, 3), a, b, 4), Sign::Negative);
  EXPECT_EQ(compare_point_segment_distance<2>(Vec2(2, 3), a, b, -3), Sign::Zero);  // c^2
  EXPECT_EQ(compare_point_segment_distance<2>(Vec2(-3, 4), a, b, 5), Sign::Zero);  // nearest a
  EXPECT_EQ(compare_point_segment_distance<2>(Vec2(-3, 4), a, b, 4), Sign::Positive);
  EXPECT_EQ(compare_point_segment_distance<2>(Vec2(7, 4), a, b, 5), Sign::Zero);  // nearest b
  EXPECT_EQ(compare_point_segment_distance<2>(Vec2(1, 0), a, b, 0), Sign::Zero);  // on segment
  EXPECT_EQ(compare_point_segment_distance<2>(Vec2(5, 0), a, b, 1), Sign::Zero);
  // Oblique segment, foot in the interior: (1.5, 2) + (4, -3) is at distance 5 from [0,(3,4)].
  EXPECT_EQ(compare_point_segment_distance<2>(Vec2(5.5, -1), a, Vec2(3, 4), 5), Sign::Zero);
  EXPECT_EQ(
      compare_point_segment_distance<2>(Vec2(5.5, -1), a, Vec2(3, 4), std::nextafter(5.0, 0.0)),
      Sign::Positive);
  // Degenerate segment a == b.
  EXPECT_EQ(compare_point_segment_distance<2>(Vec2(6, 8), a, a, 10), Sign::Zero);
  EXPECT_EQ(compare_point_segment_distance<2>(Vec2(6, 8), a, a, 9), Sign::Positive);
}

TEST(PointSegmentDistance, HandBuilt3D) {
  const Vec3 a(0, 0, 0), b(0, 0, 10);
  EXPECT_EQ(compare_point_segment_distance<3>(Vec3(3, 4, 5), a, b, 5), Sign::Zero);
  EXPECT_EQ(compare_point_segment_distance<3>(Vec3(3, 4, 5), a, b, 6), Sign::Negative);
  EXPECT_EQ(compare_point_segment_distance<3>(Vec3(2, 3, -6), a, b, 7), Sign::Zero);
  EXPECT_EQ(compare_point_segment_distance<3>(Vec3(2, 3, 16), a, b, 7), Sign::Zero);
  EXPECT_EQ(compare_point_segment_distance<3>(Vec3(2, 3, 16), a, b, 6.9), Sign::Positive);
  EXPECT_EQ(compare_point_segment_distance<3>(Vec3(2, 3, 6), a, a, 7), Sign::Zero);
}

TEST(PointSegmentDistance, NearBoundaryAgreesWithOracle) {
  Gen gen(19);
  int naive_wrong2 = 0, naive_wrong3 = 0, zeros = 0;
  for (int n = 0; n < 5000; ++n) {
    {
      Vec2 a = gen.vec<2>(-10, 10), b = gen.vec<2>(-10, 10), p;
      double c = gen.uni(0, 3);
      if (n % 5 == 0) {
        a = gen.grid<2>(-3, 3);
        b = n % 10 == 0 ? a : gen.grid<2>(-3, 3);
        p = gen.grid<2>(-5, 5);
        c = gen.integer(0, 5);
      } else {
        const Vec2 e = b - a;
        const Vec2 nrm = Vec2(-e[1], e[0]).normalized();
        p = gen.nudged<2>(a + gen.uni(-0.3, 1.3) * e + c * nrm, 3);
      }
      const Sign want = oracle_segment<2>(p, a, b, c);
      ASSERT_EQ(compare_point_segment_distance<2>(p, a, b, c), want) << n;
      naive_wrong2 += naive_segment<2>(p, a, b, c) != want;
      zeros += want == Sign::Zero;
    }
    {
      const Vec3 a = gen.vec<3>(-10, 10), b = gen.vec<3>(-10, 10);
      const double c = gen.uni(0, 3);
      const Vec3 e = b - a;
      const Vec3 nrm = e.cross(gen.vec<3>(-1, 1)).normalized();
      const Vec3 p = gen.nudged<3>(a + gen.uni(-0.3, 1.3) * e + c * nrm, 3);
      const Sign want = oracle_segment<3>(p, a, b, c);
      ASSERT_EQ(compare_point_segment_distance<3>(p, a, b, c), want) << n;
      naive_wrong3 += naive_segment<3>(p, a, b, c) != want;
    }
  }
  EXPECT_GT(naive_wrong2, 0);
  EXPECT_GT(naive_wrong3, 0);
  EXPECT_GT(zeros, 0);
}

// The double filter decides most calls; at every coordinate scale (tiny ones reach the underflow
// guard, huge ones the overflow guard) and with the nearest point at a, at b or inside, it must
// agree with the rational oracle.
TEST(PointSegmentDistance, FilterAgreesWithOracleAtEveryScale) {
  Gen gen(23);
  for (const double scale : {1e-300, 1e-160, 1e-3, 1.0, 1e3, 1e150, 1e300}) {
    for (int n = 0; n < 2000; ++n) {
      const Vec2 a = scale * gen.vec<2>(-1, 1), b = scale * gen.vec<2>(-1, 1);
      const Vec2 p = scale * gen.vec<2>(-2, 2);
      const double c = scale * gen.uni(0, 1.5);
      ASSERT_EQ(compare_point_segment_distance<2>(p, a, b, c), oracle_segment<2>(p, a, b, c))
          << scale << " " << n;
      const Vec3 a3 = scale * gen.vec<3>(-1, 1), b3 = scale * gen.vec<3>(-1, 1);
      const Vec3 p3 = scale * gen.vec<3>(-2, 2);
      ASSERT_EQ(compare_point_segment_distance<3>(p3, a3, b3, c), oracle_segment<3>(p3, a3, b3, c))
          << scale << " " << n;
    }
  }
}

// ---- mixed random property test ----

TEST(Predicates, RandomMixAgreesWithOracle) {
  Gen gen(20);
  int zeros = 0;
  for (int n = 0; n < 10000; ++n) {
    const int kind = n % 3;
    const auto pick2 = [&] {
      if (kind == 0) return Vec2(gen.grid<2>(-4, 4));
      if (kind == 1) return Vec2(gen.vec<2>(-1, 1) * std::ldexp(1.0, gen.integer(-30, 30)));
      return Vec2(gen.vec<2>(-10, 10));
    };
    const Vec2 a = pick2(), b = pick2();
    // Third point: independent, or snapped onto line ab and nudged.
    const Vec2 c = n % 2 ? pick2() : gen.nudged<2>(a + gen.uni(-2, 2) * (b - a), 1);
    const Sign o2 = oracle_orientation(a, b, c);
    ASSERT_EQ(orientation(a, b, c), o2) << n;
    ASSERT_EQ(side_of_fence<2>(std::vector<Vec2>{a, b}, c), to_side(o2));
    zeros += o2 == Sign::Zero;
    ASSERT_EQ(ahead_of_point<2>(a, b, c), oracle_ahead<2>(a, b, c));
    const double r = kind == 0 ? gen.integer(0, 6) : gen.uni(0, 10);
    ASSERT_EQ(compare_point_segment_distance<2>(c, a, b, r), oracle_segment<2>(c, a, b, r));
    ASSERT_EQ(compare_distance<2>(a, c, r), oracle_distance<2>(a, c, r));

    const auto pick3 = [&] {
      if (kind == 0) return Vec3(gen.grid<3>(-3, 3));
      if (kind == 1) return Vec3(gen.vec<3>(-1, 1) * std::ldexp(1.0, gen.integer(-30, 30)));
      return Vec3(gen.vec<3>(-10, 10));
    };
    const Vec3 p = pick3(), q = pick3(), s = pick3();
    const Vec3 t =
        n % 2 ? pick3() : gen.nudged<3>(p + gen.uni(-2, 2) * (q - p) + gen.uni(-2, 2) * (s - p), 1);
    ASSERT_EQ(orientation(p, q, s, t), oracle_orientation(p, q, s, t)) << n;
    ASSERT_EQ(ahead_of_point<3>(p, q, t), oracle_ahead<3>(p, q, t));
    ASSERT_EQ(ahead_of_edge(p, q, s, t), oracle_ahead_edge(p, q, s, t));
    ASSERT_EQ(compare_point_segment_distance<3>(t, p, q, r), oracle_segment<3>(t, p, q, r));
    ASSERT_EQ(compare_distance<3>(p, t, r), oracle_distance<3>(p, t, r));
  }
  EXPECT_GT(zeros, 100);
}

// The box filter: never claims "far" for a point at distance <= |c| (exact predicate as the
// reference), including points exactly on the grown box's faces and lattice-like ties; and it
// does claim far points, or it would filter nothing.
TEST(PointSegmentDistance, SurelyFarFilterIsConservative) {
  const Vec2 a(0, 0), b(4, 0);
  EXPECT_FALSE(surely_far_from_segment<2>(Vec2(-1, 0), a, b, 1));  // at distance exactly 1
  EXPECT_FALSE(surely_far_from_segment<2>(Vec2(5, 0), a, b, 1));
  EXPECT_FALSE(surely_far_from_segment<2>(Vec2(2, 1), a, b, 1));
  EXPECT_FALSE(surely_far_from_segment<2>(Vec2(5, 1), a, b, 1));  // box corner: not near, not filtered
  EXPECT_TRUE(surely_far_from_segment<2>(Vec2(2, 1.01), a, b, 1));
  EXPECT_TRUE(surely_far_from_segment<2>(Vec2(-1.01, 0), a, b, -1));  // |c|
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-20, 20);
  std::uniform_int_distribution<int> lat(-8, 8);
  int far = 0;
  for (int k = 0; k < 200000; ++k) {
    const bool lattice = k % 2 == 0;  // exact ties and collinearity
    const auto v3 = [&] {
      return lattice ? Vec3(0.5 * lat(rng), 0.5 * lat(rng), 0.5 * lat(rng)) : Vec3(u(rng), u(rng), u(rng));
    };
    const Vec3 p = v3(), q = v3(), r = v3();
    const double c = lattice ? 0.5 * std::abs(lat(rng)) : std::abs(u(rng)) / 4;
    const Vec2 p2 = p.head<2>(), q2 = q.head<2>(), r2 = r.head<2>();
    if (surely_far_from_segment<2>(p2, q2, r2, c)) {
      ++far;
      ASSERT_EQ(compare_point_segment_distance<2>(p2, q2, r2, c), Sign::Positive) << k;
    }
    if (surely_far_from_segment<3>(p, q, r, c)) {
      ASSERT_EQ(compare_point_segment_distance<3>(p, q, r, c), Sign::Positive) << k;
    }
  }
  EXPECT_GT(far, 50000);
}

}  // namespace
}  // namespace ripsnav
