// Exact predicates on timed motions (geometry/motion.hpp). Between consecutive breakpoints (the
// instants where either body starts or stops) both bodies move linearly, so their difference
// sweeps a segment at constant speed and the piece's minimum distance is the distance from the
// origin to that segment: the point-segment cascade of predicates_exact.cpp on the rational
// relative positions at the breakpoints. Interval arithmetic decides most pieces; the rest are
// re-evaluated in CGAL::Exact_rational.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include <CGAL/Mpzf.h>

#include "geometry/assert.hpp"
#include "geometry/motion.hpp"

namespace ripsnav {
namespace {

using Interval = CGAL::Interval_nt<false>;  // needs an enclosing Protect_FPU_rounding
using Rational = CGAL::Exact_rational;

template <class NT, int D>
using Pt = std::array<NT, D>;

Sign to_sign(CGAL::Sign s) { return static_cast<Sign>(static_cast<int>(s)); }
Sign min_of(Sign a, Sign b) { return to_int(a) <= to_int(b) ? a : b; }

std::optional<Sign> certain_sign(const Interval& x) {
  const CGAL::Uncertain<CGAL::Sign> s = CGAL::sign(x);
  if (!s.is_certain()) return std::nullopt;
  return to_sign(s.make_certain());
}
std::optional<Sign> certain_sign(const Rational& x) { return to_sign(CGAL::sign(x)); }

// Every NT value is declared with its type: with gmpxx, Exact_rational products are lazy
// expression templates that must not outlive their operands.
template <class NT, int D>
NT dot(const Pt<NT, D>& a, const Pt<NT, D>& b) {
  NT s = a[0] * b[0];
  for (int i = 1; i < D; ++i) s += a[i] * b[i];
  return s;
}
template <class NT, int D>
Pt<NT, D> minus(const Pt<NT, D>& a, const Pt<NT, D>& b) {
  Pt<NT, D> d;
  for (int i = 0; i < D; ++i) d[i] = a[i] - b[i];
  return d;
}

template <int D>
void require_motion(const TimedMove<D>& m) {
  for (int i = 0; i < D; ++i)
    RIPSNAV_ASSERT(std::isfinite(m.from[i]) && std::isfinite(m.to[i]), "non-finite coordinate");
  RIPSNAV_ASSERT(std::isfinite(m.t0) && std::isfinite(m.t1) && m.t0 <= m.t1, "bad move times");
  RIPSNAV_ASSERT(m.t0 < m.t1 || m.from == m.to, "a move of zero duration must stand still");
}

void require_window(double c, double lo, double hi) {
  RIPSNAV_ASSERT(std::isfinite(c) && c >= 0, "distance bound must be finite and >= 0");
  RIPSNAV_ASSERT(std::isfinite(lo) && lo <= hi, "bad time window");  // hi NaN fails lo <= hi
}

// Exact position at a double instant t (branches on doubles only).
template <class NT, int D>
Pt<NT, D> position(const TimedMove<D>& m, double t) {
  Pt<NT, D> p;
  if (t <= m.t0 || t >= m.t1) {
    const Vec<D>& q = t <= m.t0 ? m.from : m.to;
    for (int i = 0; i < D; ++i) p[i] = NT(q[i]);
    return p;
  }
  const NT l = (NT(t) - NT(m.t0)) / (NT(m.t1) - NT(m.t0));
  for (int i = 0; i < D; ++i) p[i] = NT(m.from[i]) + l * (NT(m.to[i]) - NT(m.from[i]));
  return p;
}

// Sorted distinct breakpoints of [lo, hi]: lo, the starts and stops inside, and hi when finite.
// After the last one both bodies stand still, so an infinite hi adds no piece.
struct Breakpoints {
  std::array<double, 6> t{};
  int n = 0;
};
template <int D>
Breakpoints breakpoints(const TimedMove<D>& a, const TimedMove<D>& b, double lo, double hi) {
  Breakpoints bp;
  bp.t[bp.n++] = lo;
  for (const double t : {a.t0, a.t1, b.t0, b.t1})
    if (t > lo && t < hi) bp.t[bp.n++] = t;
  if (hi != HUGE_VAL && hi > lo) bp.t[bp.n++] = hi;
  // Insertion sort that drops duplicates (at most 6 values).
  int n = 1;
  for (int k = 1; k < bp.n; ++k) {
    const double t = bp.t[k];
    int j = n;
    while (j > 0 && bp.t[j - 1] > t) --j;
    if (j > 0 && bp.t[j - 1] == t) continue;
    for (int m = n; m > j; --m) bp.t[m] = bp.t[m - 1];
    bp.t[j] = t;
    ++n;
  }
  bp.n = n;
  return bp;
}

template <class NT, int D>
std::array<Pt<NT, D>, 6> relative_positions(const TimedMove<D>& a, const TimedMove<D>& b,
                                            const Breakpoints& bp) {
  std::array<Pt<NT, D>, 6> w;
  for (int k = 0; k < bp.n; ++k)
    w[static_cast<std::size_t>(k)] =
        minus<NT, D>(position<NT, D>(a, bp.t[k]), position<NT, D>(b, bp.t[k]));
  return w;
}

// sign(dist(0, [w0, w1])^2 - c2), or nothing when an interval sign is uncertain. The nearest
// point is w0 when w0.e >= 0, w1 when w1.e <= 0 (e = w1 - w0), otherwise interior, where
// dist^2 = w0.w0 - (w0.e)^2 / e.e and e.e > 0. `still`: both bodies stand, w1 == w0 (said
// explicitly, as intervals cannot see that w1 - w0 is 0).
template <class NT, int D>
std::optional<Sign> segment_sign(const Pt<NT, D>& w0, const Pt<NT, D>& w1, const NT& c2,
                                 bool still) {
  const NT w0w0 = dot<NT, D>(w0, w0);
  if (still) return certain_sign(NT(w0w0 - c2));
  const Pt<NT, D> e = minus<NT, D>(w1, w0);
  const NT w0e = dot<NT, D>(w0, e);
  const std::optional<Sign> at0 = certain_sign(w0e);
  if (!at0) return std::nullopt;
  if (*at0 != Sign::Negative) return certain_sign(NT(w0w0 - c2));
  const std::optional<Sign> at1 = certain_sign(NT(dot<NT, D>(w1, e)));
  if (!at1) return std::nullopt;
  if (*at1 != Sign::Positive) return certain_sign(NT(dot<NT, D>(w1, w1) - c2));
  const NT v = (w0w0 - c2) * dot<NT, D>(e, e) - w0e * w0e;
  return certain_sign(v);
}

// Pieces of the window: consecutive breakpoints, or the single instant when lo == hi.
int piece_count(const Breakpoints& bp) { return bp.n == 1 ? 1 : bp.n - 1; }
int piece_end(const Breakpoints& bp, int k) { return bp.n == 1 ? k : k + 1; }

// Neither body moves during piece k (no breakpoint lies inside a piece).
template <int D>
bool stands(const TimedMove<D>& m, double s, double e) {
  return e <= m.t0 || s >= m.t1 || m.from == m.to;
}
template <int D>
bool still_piece(const TimedMove<D>& a, const TimedMove<D>& b, const Breakpoints& bp, int k) {
  const double s = bp.t[k], e = bp.t[piece_end(bp, k)];
  return stands<D>(a, s, e) && stands<D>(b, s, e);
}

}  // namespace

template <int D>
Sign compare_motion_separation(const TimedMove<D>& a, const TimedMove<D>& b, double c, double lo,
                               double hi) {
  require_motion<D>(a);
  require_motion<D>(b);
  require_window(c, lo, hi);
  if (motion_boxes_apart<D>(a, b, c)) return Sign::Positive;
  const Breakpoints bp = breakpoints<D>(a, b, lo, hi);
  const int pieces = piece_count(bp);
  Sign best = Sign::Positive;
  std::array<bool, 6> undecided{};
  bool any_undecided = false;
  {
    CGAL::Protect_FPU_rounding<true> upward;
    const auto w = relative_positions<Interval, D>(a, b, bp);
    const Interval c2 = Interval(c) * Interval(c);
    for (int k = 0; k < pieces; ++k) {
      const auto s = segment_sign<Interval, D>(w[static_cast<std::size_t>(k)],
                                               w[static_cast<std::size_t>(piece_end(bp, k))], c2,
                                               still_piece<D>(a, b, bp, k));
      if (!s) {
        undecided[static_cast<std::size_t>(k)] = any_undecided = true;
      } else if (*s == Sign::Negative) {
        return Sign::Negative;
      } else {
        best = min_of(best, *s);
      }
    }
  }
  if (!any_undecided) return best;
  const auto w = relative_positions<Rational, D>(a, b, bp);
  const Rational c2 = Rational(c) * Rational(c);
  for (int k = 0; k < pieces; ++k) {
    if (!undecided[static_cast<std::size_t>(k)]) continue;
    const Sign s = *segment_sign<Rational, D>(w[static_cast<std::size_t>(k)],
                                              w[static_cast<std::size_t>(piece_end(bp, k))], c2,
                                              still_piece<D>(a, b, bp, k));
    if (s == Sign::Negative) return s;
    best = min_of(best, s);
  }
  return best;
}

template <int D>
ClosestApproach closest_approach(const TimedMove<D>& a, const TimedMove<D>& b, double lo,
                                 double hi) {
  require_motion<D>(a);
  require_motion<D>(b);
  require_window(0, lo, hi);
  const Breakpoints bp = breakpoints<D>(a, b, lo, hi);
  const auto w = relative_positions<Rational, D>(a, b, bp);
  std::optional<Rational> best_d2;
  Rational best_t(lo);
  for (int k = 0; k < piece_count(bp); ++k) {
    const int j = piece_end(bp, k);
    const Pt<Rational, D>& w0 = w[static_cast<std::size_t>(k)];
    const Pt<Rational, D> e = minus<Rational, D>(w[static_cast<std::size_t>(j)], w0);
    const Rational ee = dot<Rational, D>(e, e);
    Rational u(0);
    if (CGAL::sign(ee) == CGAL::POSITIVE) {
      u = -dot<Rational, D>(w0, e) / ee;
      if (u < Rational(0)) u = Rational(0);
      if (u > Rational(1)) u = Rational(1);
    }
    Pt<Rational, D> p;
    for (int i = 0; i < D; ++i) p[i] = w0[i] + u * e[i];
    const Rational d2 = dot<Rational, D>(p, p);
    if (best_d2 && !(d2 < *best_d2)) continue;  // ties keep the earlier instant
    best_d2 = d2;
    best_t = Rational(bp.t[k]) + u * (Rational(bp.t[j]) - Rational(bp.t[k]));
  }
  return {CGAL::to_double(best_t), std::sqrt(CGAL::to_double(*best_d2))};
}

template <int D>
Sign compare_move_speed(const TimedMove<D>& m, double max_speed) {
  for (int i = 0; i < D; ++i)
    RIPSNAV_ASSERT(std::isfinite(m.from[i]) && std::isfinite(m.to[i]), "non-finite coordinate");
  RIPSNAV_ASSERT(std::isfinite(m.t0) && std::isfinite(m.t1), "non-finite move times");
  RIPSNAV_ASSERT(std::isfinite(max_speed) && max_speed >= 0, "bad speed bound");
  auto expr = [&](auto zero) -> decltype(zero) {
    using NT = decltype(zero);
    Pt<NT, D> d;
    for (int i = 0; i < D; ++i) d[i] = NT(m.to[i]) - NT(m.from[i]);
    const NT s = NT(max_speed) * (NT(m.t1) - NT(m.t0));
    return dot<NT, D>(d, d) - s * s;
  };
  {
    CGAL::Protect_FPU_rounding<true> upward;
    if (const auto s = certain_sign(expr(Interval(0)))) return *s;
  }
  // move_end_time asks exactly at the boundary, where the filter never decides. The expression
  // has no division: binary floating point with a GMP mantissa (no gcd, small values on the
  // stack) is exact and many times cheaper than rationals.
  return to_sign(CGAL::sign(expr(CGAL::Mpzf(0))));
}

template <int D>
double move_end_time(const Vec<D>& from, const Vec<D>& to, double max_speed, double t_start) {
  RIPSNAV_ASSERT(std::isfinite(max_speed) && max_speed > 0, "max_speed must be > 0 and finite");
  RIPSNAV_ASSERT(std::isfinite(t_start), "non-finite start time");
  if (from == to) return t_start;
  // t_start itself fails (|d| > 0), and the test is monotone for t >= t_start.
  auto fits = [&](double t) {
    return compare_move_speed<D>(TimedMove<D>{from, to, t_start, t}, max_speed) != Sign::Positive;
  };
  double t = t_start + (to - from).norm() / max_speed;
  RIPSNAV_ASSERT(std::isfinite(t), "move duration overflows");
  if (!(t > t_start)) t = std::nextafter(t_start, HUGE_VAL);
  if (fits(t)) {
    for (double p = std::nextafter(t, -HUGE_VAL); p > t_start && fits(p);
         p = std::nextafter(p, -HUGE_VAL))
      t = p;
  } else {
    do {
      t = std::nextafter(t, HUGE_VAL);
      RIPSNAV_ASSERT(std::isfinite(t), "move duration overflows");
    } while (!fits(t));
  }
  return t;
}

template Sign compare_motion_separation<2>(const TimedMove<2>&, const TimedMove<2>&, double, double,
                                           double);
template Sign compare_motion_separation<3>(const TimedMove<3>&, const TimedMove<3>&, double, double,
                                           double);
template ClosestApproach closest_approach<2>(const TimedMove<2>&, const TimedMove<2>&, double,
                                             double);
template ClosestApproach closest_approach<3>(const TimedMove<3>&, const TimedMove<3>&, double,
                                             double);
template Sign compare_move_speed<2>(const TimedMove<2>&, double);
template Sign compare_move_speed<3>(const TimedMove<3>&, double);
template double move_end_time<2>(const Vec2&, const Vec2&, double, double);
template double move_end_time<3>(const Vec3&, const Vec3&, double, double);

}  // namespace ripsnav
