// Exact separation of timed motions and exact move durations, against hand-built expectations,
// the existing point-segment predicate, a high-resolution sampled reference (only where the
// answer is provably far from the threshold) and an independent Exact_rational oracle.
#include "geometry/motion.hpp"

#include <CGAL/Exact_rational.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <random>
#include <vector>

#include "geometry/predicates.hpp"

// PrintTo(Sign) is defined once for this executable, in predicates_test.cpp.
namespace ripsnav {
void PrintTo(Sign s, std::ostream* os);
}  // namespace ripsnav

namespace ripsnav {
namespace {

using Q = CGAL::Exact_rational;
constexpr double kInf = HUGE_VAL;

template <int D>
TimedMove<D> mv(const Vec<D>& from, const Vec<D>& to, double t0, double t1) {
  return TimedMove<D>{from, to, t0, t1};
}
template <int D>
TimedMove<D> standing(const Vec<D>& p) {
  return TimedMove<D>{p, p, 0, 0};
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
  TimedMove<D> motion(double extent) {
    const double t0 = uni(0, 5);
    const bool stands = integer(0, 4) == 0;
    const Vec<D> from = vec<D>(-extent, extent);
    const Vec<D> to = stands ? from : vec<D>(-extent, extent);
    return mv<D>(from, to, t0, stands ? t0 : t0 + uni(0.1, 6));
  }
};

// The naive double formula: relative position p0 + t v on the common window, closest approach
// of the quadratic at t* = -(p0.v)/(v.v) clamped, compared squared with c^2.
template <int D>
bool naive_clear(const TimedMove<D>& a, const TimedMove<D>& b, double c) {
  const double T = a.t1 - a.t0;
  const Vec<D> va = (a.to - a.from) / T, vb = (b.to - b.from) / T;
  const Vec<D> p0 = b.from - a.from, v = vb - va;
  const double t = std::clamp(-p0.dot(v) / v.dot(v), 0.0, T);
  const Vec<D> p = p0 + t * v;
  return p.dot(p) >= c * c;
}

TEST(Motion, CrossingRobotsCollide) {
  const auto a = mv<2>(Vec2(0, 0), Vec2(10, 0), 0, 10);
  const auto b = mv<2>(Vec2(5, -5), Vec2(5, 5), 0, 10);
  EXPECT_EQ(compare_motion_separation<2>(a, b, 1, 0, kInf), Sign::Negative);
  EXPECT_EQ(compare_motion_separation<2>(a, b, 0, 0, kInf), Sign::Zero);  // they meet
  const ClosestApproach ca = closest_approach<2>(a, b, 0, kInf);
  EXPECT_EQ(ca.t, 5);
  EXPECT_EQ(ca.distance, 0);
  // Before t = 4 and after t = 6 they stay sqrt(2) > 1 apart.
  EXPECT_EQ(compare_motion_separation<2>(a, b, 1, 0, 4), Sign::Positive);
  EXPECT_EQ(compare_motion_separation<2>(a, b, 1, 6, kInf), Sign::Positive);
  // b waits until a has passed: clear.
  const auto late = mv<2>(Vec2(5, -5), Vec2(5, 5), 10, 20);
  EXPECT_EQ(compare_motion_separation<2>(a, late, 1, 0, kInf), Sign::Positive);
  // Same in 3D, lifted to z = 3.
  const auto a3 = mv<3>(Vec3(0, 0, 3), Vec3(10, 0, 3), 0, 10);
  const auto b3 = mv<3>(Vec3(5, -5, 3), Vec3(5, 5, 3), 0, 10);
  EXPECT_EQ(compare_motion_separation<3>(a3, b3, 1, 0, kInf), Sign::Negative);
}

// a walks 10 along (3,4)/5, b walks 10 the other way; at t = 5 their difference is (-4, 3).
TEST(Motion, PassingAtExactly2rIsClean) {
  const double r = 2.5;
  const auto a = mv<2>(Vec2(0, 0), Vec2(6, 8), 0, 10);
  const auto b = mv<2>(Vec2(2, 11), Vec2(-4, 3), 0, 10);
  EXPECT_EQ(compare_motion_separation<2>(a, b, 2 * r, 0, kInf), Sign::Zero);
  EXPECT_EQ(compare_motion_separation<2>(a, b, std::nextafter(2 * r, 0.0), 0, kInf),
            Sign::Positive);
  EXPECT_EQ(compare_motion_separation<2>(a, b, std::nextafter(2 * r, kInf), 0, kInf),
            Sign::Negative);
  const ClosestApproach ca = closest_approach<2>(a, b, 0, kInf);
  EXPECT_EQ(ca.t, 5);
  EXPECT_EQ(ca.distance, 5);
  const auto a3 = mv<3>(Vec3(0, 0, -7), Vec3(6, 8, -7), 0, 10);
  const auto b3 = mv<3>(Vec3(2, 11, -7), Vec3(-4, 3, -7), 0, 10);
  EXPECT_EQ(compare_motion_separation<3>(a3, b3, 2 * r, 0, kInf), Sign::Zero);
}

// The passing scene scaled by k, with b's start (or end) moved one ulp in y towards a: the
// midpoint of the relative segment moves to (-4, 3 - ulp/2), so the bodies come closer than 2r.
// The naive double formula must call at least one of these clear.
TEST(Motion, NearMissOneUlpInsideIsCaught) {
  const double c = 5;
  int naive_misses = 0, cases = 0;
  for (int k = 1; k <= 12; ++k) {
    for (int j = 0; j < 8; ++j) {
      for (int end = 0; end < 2; ++end) {
        const double t0 = 0.1 * j, t1 = t0 + 10.0 * k / 3.0;
        Vec2 b0(6.0 * k - 4, 8.0 * k + 3), b1(-4, 3);
        Vec2& nudged = end ? b1 : b0;
        nudged[1] = std::nextafter(nudged[1], -kInf);
        const auto a = mv<2>(Vec2(0, 0), Vec2(6.0 * k, 8.0 * k), t0, t1);
        const auto b = mv<2>(b0, b1, t0, t1);
        EXPECT_EQ(compare_motion_separation<2>(a, b, c, 0, kInf), Sign::Negative) << k << " " << j;
        EXPECT_EQ(compare_motion_separation<2>(b, a, c, t0, t1), Sign::Negative);
        ++cases;
        if (naive_clear<2>(a, b, c)) ++naive_misses;
      }
    }
  }
  EXPECT_GT(naive_misses, 0) << "of " << cases;
}

// A standing body against a moving one is the point-segment distance of the whole move when
// the window covers the move.
template <int D>
void check_standing_vs_moving(std::uint64_t seed) {
  Gen g(seed);
  int signs[3] = {0, 0, 0};
  for (int it = 0; it < 4000; ++it) {
    const bool grid = it % 2 == 0;
    Vec<D> p, a, b;
    for (int i = 0; i < D; ++i) {
      p[i] = grid ? g.integer(-4, 4) : g.uni(-5, 5);
      a[i] = grid ? g.integer(-4, 4) : g.uni(-5, 5);
      b[i] = grid ? g.integer(-4, 4) : g.uni(-5, 5);
    }
    double c = grid ? g.integer(0, 5) : g.uni(0, 6);
    if (!grid && it % 4 == 1) {  // right at the threshold, a few ulps either way
      const Vec<D> e = b - a;
      const double t = e.dot(e) == 0 ? 0 : std::clamp((p - a).dot(e) / e.dot(e), 0.0, 1.0);
      c = (p - (a + t * e)).norm();
      for (int n = g.integer(-3, 3); n != 0; n += n > 0 ? -1 : 1)
        c = std::nextafter(c, n > 0 ? kInf : 0.0);
    }
    const double t0 = g.uni(0, 3), t1 = a == b ? t0 : t0 + g.uni(0.5, 4);
    const auto m = mv<D>(a, b, t0, t1);
    const double lo = g.uni(-2, t0), hi = g.integer(0, 1) ? kInf : t1 + g.uni(0, 3);
    const Sign want = compare_point_segment_distance<D>(p, a, b, c);
    EXPECT_EQ(compare_motion_separation<D>(standing<D>(p), m, c, lo, hi), want) << it;
    EXPECT_EQ(compare_motion_separation<D>(m, standing<D>(p), c, lo, hi), want) << it;
    ++signs[to_int(want) + 1];
  }
  for (const int s : signs) EXPECT_GT(s, 0);
}

TEST(Motion, StandingVsMovingIsPointSegmentDistance) {
  check_standing_vs_moving<2>(11);
  check_standing_vs_moving<3>(12);
}

template <int D>
void check_symmetric(std::uint64_t seed) {
  Gen g(seed);
  for (int it = 0; it < 3000; ++it) {
    const auto a = g.motion<D>(4), b = g.motion<D>(4);
    const double c = g.uni(0, 4), lo = g.uni(-1, 6);
    const double hi = g.integer(0, 2) == 0 ? lo : (g.integer(0, 1) ? kInf : lo + g.uni(0, 8));
    EXPECT_EQ(compare_motion_separation<D>(a, b, c, lo, hi),
              compare_motion_separation<D>(b, a, c, lo, hi))
        << it;
    const ClosestApproach x = closest_approach<D>(a, b, lo, hi),
                          y = closest_approach<D>(b, a, lo, hi);
    EXPECT_EQ(x.t, y.t);
    EXPECT_EQ(x.distance, y.distance);
  }
}

TEST(Motion, SymmetricInTheTwoBodies) {
  check_symmetric<2>(21);
  check_symmetric<3>(22);
}

// Distance sampled at 4000 instants plus the breakpoints, in long double. The distance is
// Lipschitz with constant |va| + |vb|, so the true minimum lies in [m - L h / 2, m] for the
// sampled minimum m and the largest gap h: only answers outside that band (with a margin for
// the reference's own rounding) are checked.
template <int D>
long double distance_at(const TimedMove<D>& a, const TimedMove<D>& b, long double t) {
  long double s = 0;
  for (int i = 0; i < D; ++i) {
    auto at = [&](const TimedMove<D>& m) -> long double {
      if (t <= m.t0) return m.from[i];
      if (t >= m.t1) return m.to[i];
      return m.from[i] + (t - m.t0) / (m.t1 - m.t0) * ((long double)m.to[i] - m.from[i]);
    };
    const long double d = at(a) - at(b);
    s += d * d;
  }
  return std::sqrt(s);
}

template <int D>
void check_against_sampling(std::uint64_t seed) {
  Gen g(seed);
  int decided = 0, total = 0;
  for (int it = 0; it < 600; ++it) {
    const auto a = g.motion<D>(4), b = g.motion<D>(4);
    const double lo = g.uni(-1, 6);
    const bool open = g.integer(0, 1) == 1;
    const double hi = open ? kInf : lo + g.uni(0, 8);
    const double end = open ? std::max({lo, a.t1, b.t1}) + 1 : hi;
    std::vector<long double> ts;
    constexpr int kSamples = 4000;
    for (int k = 0; k <= kSamples; ++k) ts.push_back(lo + (end - lo) * (long double)k / kSamples);
    for (const double t : {a.t0, a.t1, b.t0, b.t1})
      if (t >= lo && t <= end) ts.push_back(t);
    std::sort(ts.begin(), ts.end());
    long double m = INFINITY, h = 0;
    for (std::size_t k = 0; k < ts.size(); ++k) {
      m = std::min(m, distance_at<D>(a, b, ts[k]));
      if (k > 0) h = std::max(h, ts[k] - ts[k - 1]);
    }
    auto speed = [](const TimedMove<D>& x) {
      return x.t1 > x.t0 ? (x.to - x.from).norm() / (x.t1 - x.t0) : 0.0;
    };
    const long double band = (speed(a) + speed(b)) * h / 2 + 1e-9;
    const double c = g.uni(0, 5);
    const Sign s = compare_motion_separation<D>(a, b, c, lo, hi);
    ++total;
    if (m < c - 1e-9) {
      EXPECT_EQ(s, Sign::Negative) << it;
      ++decided;
    } else if (m - band > c) {
      EXPECT_EQ(s, Sign::Positive) << it;
      ++decided;
    }
    const ClosestApproach ca = closest_approach<D>(a, b, lo, hi);
    EXPECT_LE(ca.distance, m + 1e-9) << it;
    EXPECT_GE(ca.distance, m - band) << it;
    EXPECT_GE(ca.t, lo);
    EXPECT_LE(ca.t, open ? end : hi);
    EXPECT_NEAR((double)distance_at<D>(a, b, ca.t), ca.distance, 1e-9) << it;
  }
  EXPECT_GT(decided, total * 9 / 10);
}

TEST(Motion, AgreesWithSampledReferenceFarFromThreshold) {
  check_against_sampling<2>(31);
  check_against_sampling<3>(32);
}

TEST(Motion, ClosestApproachOfStandingBodiesIsTheWindowStart) {
  const auto a = mv<2>(Vec2(0, 0), Vec2(4, 0), 0, 4);
  const auto b = standing<2>(Vec2(10, 3));
  const ClosestApproach ca = closest_approach<2>(a, b, 0, kInf);
  EXPECT_EQ(ca.t, 4);  // a stands at (4, 0) from t = 4 on: the earliest instant of the minimum
  EXPECT_DOUBLE_EQ(ca.distance, std::hypot(6.0, 3.0));
  const ClosestApproach late = closest_approach<2>(a, b, 7, kInf);
  EXPECT_EQ(late.t, 7);
  const ClosestApproach point = closest_approach<2>(a, b, 2, 2);
  EXPECT_EQ(point.t, 2);
  EXPECT_DOUBLE_EQ(point.distance, std::hypot(8.0, 3.0));
  EXPECT_EQ(position_at<2>(a, 1), Vec2(1, 0));
  EXPECT_EQ(position_at<2>(a, 9), Vec2(4, 0));
}

// ---- durations ----

template <int D>
bool fits_exactly(const Vec<D>& from, const Vec<D>& to, double v, double t0, double t1) {
  Q s = 0;
  for (int i = 0; i < D; ++i) {
    const Q d = Q(to[i]) - Q(from[i]);
    s += d * d;
  }
  const Q l = Q(v) * (Q(t1) - Q(t0));
  return s <= l * l;
}

TEST(MotionDuration, HandBuilt) {
  EXPECT_EQ(move_duration<2>(Vec2(0, 0), Vec2(3, 4), 1), 5);
  EXPECT_EQ(move_duration<2>(Vec2(1, 1), Vec2(4, -3), 2), 2.5);
  EXPECT_EQ(move_duration<3>(Vec3(0, 0, 0), Vec3(1, 2, 2), 1), 3);
  EXPECT_EQ(move_duration<3>(Vec3(1, 1, 1), Vec3(3, 4, 7), 1), 7);
  EXPECT_EQ(move_duration<2>(Vec2(2, 2), Vec2(2, 2), 1), 0);
  // 0.1 is not a double: the result is the smallest t that covers 5 at speed fl(0.1).
  const double t = move_duration<2>(Vec2(0, 0), Vec2(3, 4), 0.1);
  EXPECT_TRUE(fits_exactly<2>(Vec2(0, 0), Vec2(3, 4), 0.1, 0, t));
  EXPECT_FALSE(fits_exactly<2>(Vec2(0, 0), Vec2(3, 4), 0.1, 0, std::nextafter(t, 0.0)));
  EXPECT_NEAR(t, 50, 1e-12);
  EXPECT_EQ(compare_move_speed<2>(mv<2>(Vec2(0, 0), Vec2(3, 4), 1, 6), 1), Sign::Zero);
  EXPECT_EQ(compare_move_speed<2>(mv<2>(Vec2(0, 0), Vec2(3, 4), 1, 5.5), 1), Sign::Positive);
  EXPECT_EQ(compare_move_speed<2>(mv<2>(Vec2(0, 0), Vec2(3, 4), 1, 7), 1), Sign::Negative);
}

template <int D>
void check_durations(std::uint64_t seed) {
  Gen g(seed);
  int quotient_too_short = 0;
  for (int it = 0; it < 3000; ++it) {
    const Vec<D> from = g.vec<D>(-50, 50), to = g.vec<D>(-50, 50);
    const double v = g.integer(0, 1) ? g.uni(0.05, 3) : g.integer(1, 4);
    const double t0 = it % 3 == 0 ? 0.0 : g.uni(0, 1000);
    const double t1 = move_end_time<D>(from, to, v, t0);
    EXPECT_TRUE(fits_exactly<D>(from, to, v, t0, t1)) << it;
    EXPECT_FALSE(fits_exactly<D>(from, to, v, t0, std::nextafter(t1, -kInf))) << it;
    EXPECT_EQ(compare_move_speed<D>(mv<D>(from, to, t0, t1), v) == Sign::Positive, false);
    EXPECT_NEAR(t1 - t0, (to - from).norm() / v, 1e-9 * (1 + t0));
    if (t0 == 0) {
      EXPECT_EQ(move_duration<D>(from, to, v), t1);
      if (!fits_exactly<D>(from, to, v, 0, (to - from).norm() / v)) ++quotient_too_short;
    }
  }
  EXPECT_GT(quotient_too_short, 0);  // rounding up is needed, so the test is not vacuous
}

TEST(MotionDuration, SmallestExactDurationOnRandomInputs) {
  check_durations<2>(41);
  check_durations<3>(42);
}

}  // namespace
}  // namespace ripsnav
