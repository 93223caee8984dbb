// Exact predicates. Orientation/collinearity use CGAL's statically filtered Epick predicates;
// the others are polynomials in the input doubles, evaluated first with a floating-point filter
// and, only when the filter cannot certify the sign, exactly in CGAL::Exact_rational (GMP).
#include <array>
#include <cfloat>
#include <cmath>
#include <type_traits>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"

namespace ripsnav {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Interval = CGAL::Interval_nt<false>;  // needs an enclosing Protect_FPU_rounding
using Rational = CGAL::Exact_rational;

Sign to_sign(CGAL::Sign s) { return static_cast<Sign>(static_cast<int>(s)); }

Kernel::Point_2 point(const Vec2& p) { return {p[0], p[1]}; }
Kernel::Point_3 point(const Vec3& p) { return {p[0], p[1], p[2]}; }

template <int D>
void require_finite(const Vec<D>& p) {
  for (int i = 0; i < D; ++i) RIPSNAV_ASSERT(std::isfinite(p[i]), "non-finite coordinate");
}

// Sign of expr(NT) for a generic polynomial expression: interval arithmetic first (upward
// rounding, so the enclosure is rigorous also under overflow/underflow), exact rationals when the
// interval contains 0. expr receives a zero of the number type, builds everything from it and
// must return NT explicitly (-> decltype(zero)): with gmpxx, Exact_rational products are lazy
// expression templates that would dangle once the lambda's temporaries are gone.
template <class Expr>
Sign filtered_sign(const Expr& expr) {
  {
    static_assert(std::is_same_v<decltype(expr(Rational(0))), Rational>);
    CGAL::Protect_FPU_rounding<true> upward;
    const CGAL::Uncertain<CGAL::Sign> s = CGAL::sign(expr(Interval(0)));
    if (s.is_certain()) return to_sign(s.make_certain());
  }
  return to_sign(CGAL::sign(expr(Rational(0))));
}

// Coordinates as NT, differences computed in NT (exact for Rational, enclosed for Interval).
template <class NT, int D>
std::array<NT, D> diff(const Vec<D>& p, const Vec<D>& q) {
  std::array<NT, D> d;
  for (int i = 0; i < D; ++i) d[i] = NT(p[i]) - NT(q[i]);
  return d;
}
template <class NT, int D>
std::array<NT, D> as_nt(const Vec<D>& p) {
  std::array<NT, D> d;
  for (int i = 0; i < D; ++i) d[i] = NT(p[i]);
  return d;
}
template <class NT, std::size_t D>
NT dot(const std::array<NT, D>& a, const std::array<NT, D>& b) {
  NT s = a[0] * b[0];
  for (std::size_t i = 1; i < D; ++i) s += a[i] * b[i];
  return s;
}

// Out of line so that the filter's fast path stays a leaf without a big stack frame.
template <int D>
[[gnu::noinline]] Sign compare_distance_exact(const Vec<D>& p, const Vec<D>& q, double R) {
  require_finite<D>(p);
  require_finite<D>(q);
  if (R == HUGE_VAL) return Sign::Negative;
  RIPSNAV_ASSERT(std::isfinite(R), "non-finite distance bound");
  const auto d = diff<Rational, D>(p, q);
  const Rational r(R);
  return to_sign(CGAL::sign(dot(d, d) - r * r));
}

// Static filter for sign(S - R^2), S = sum (p_i - q_i)^2, with s, r2 their round-to-nearest
// values (u = 2^-53, D <= 3). Without overflow and with s + r2 >= 2^-900 (so that underflow in
// the squares, at most 4 * 2^-1075 in total, is negligible):
//   |s - S| <= gamma_{D+2} S + 3 * 2^-1075,  |r2 - R^2| <= u R^2 + 2^-1075,
// hence |(s - r2) - (S - R^2)| < 5.01 u (s + r2). The three roundings in the test
// |fl(s - r2)| > fl(8u fl(s + r2)) shrink the margin by < 3u (s + r2), so it certifies the sign.
constexpr double kU = DBL_EPSILON / 2;
constexpr double kRelErr = 8 * kU;
constexpr double kMinSum = 0x1p-900;

}  // namespace

Sign orientation(const Vec2& a, const Vec2& b, const Vec2& c) {
  return to_sign(CGAL::orientation(point(a), point(b), point(c)));
}

Sign orientation(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return to_sign(CGAL::orientation(point(a), point(b), point(c), point(d)));
}

template <int D>
Side side_of_fence(std::span<const Vec<D>> fence, const Vec<D>& p) {
  RIPSNAV_ASSERT(fence.size() == static_cast<std::size_t>(D), "fence needs D vertices");
  if constexpr (D == 2) {
    return to_side(orientation(fence[0], fence[1], p));
  } else {
    return to_side(orientation(fence[0], fence[1], fence[2], p));
  }
}

template <int D>
Sign compare_distance(const Vec<D>& p, const Vec<D>& q, double R) {
  RIPSNAV_ASSERT(R >= 0, "distance bound must be >= 0");
  double s = 0;
  for (int i = 0; i < D; ++i) {
    const double d = p[i] - q[i];
    s += d * d;
  }
  const double r2 = R * R;
  const double sum = s + r2;
  const double delta = s - r2;
  // The range test is false for NaN and inf, which then take the exact path. The sign itself is
  // computed without a branch: callers' results are data dependent, so a branch would mispredict.
  if (sum >= kMinSum && sum <= DBL_MAX && std::fabs(delta) > kRelErr * sum) {
    return static_cast<Sign>(static_cast<int>(delta > 0) - static_cast<int>(delta < 0));
  }
  return compare_distance_exact<D>(p, q, R);
}

template <int D>
bool within(const Vec<D>& p, const Vec<D>& q, double R) {
  return compare_distance<D>(p, q, R) != Sign::Positive;
}

template <int D>
bool affinely_independent(std::span<const Vec<D>> pts) {
  RIPSNAV_ASSERT(pts.size() <= static_cast<std::size_t>(D + 1), "too many points");
  switch (pts.size()) {
    case 0:
    case 1:
      return true;
    case 2:
      return pts[0] != pts[1];  // coordinate-wise ==, exact
    case 3:
      return !CGAL::collinear(point(pts[0]), point(pts[1]), point(pts[2]));
    default:
      if constexpr (D == 3) {
        return orientation(pts[0], pts[1], pts[2], pts[3]) != Sign::Zero;
      }
      RIPSNAV_ASSERT(false, "unreachable");
      return false;
  }
}

namespace {
template <int D>
[[gnu::noinline]] Sign ahead_of_point_slow(const Vec<D>& o, const Vec<D>& g, const Vec<D>& p) {
  require_finite<D>(o);
  require_finite<D>(g);
  require_finite<D>(p);
  return filtered_sign([&](auto zero) -> decltype(zero) {
    using NT = decltype(zero);
    return dot(diff<NT, D>(p, o), as_nt<NT, D>(g));
  });
}
}  // namespace

// Static filter as for compare_distance: with m = sum |fl((p_i - o_i) g_i)| the rounding error of
// the dot product is below gamma_{D+1} m (1 + O(u)) + 3 * 2^-1075 < 4.01 u m for m >= 2^-900.
template <int D>
Sign ahead_of_point(const Vec<D>& o, const Vec<D>& g, const Vec<D>& p) {
  double v = 0, m = 0;
  for (int i = 0; i < D; ++i) {
    const double t = (p[i] - o[i]) * g[i];
    v += t;
    m += std::fabs(t);
  }
  if (m >= kMinSum && m <= DBL_MAX && std::fabs(v) > kRelErr * m) {
    return static_cast<Sign>(static_cast<int>(v > 0) - static_cast<int>(v < 0));
  }
  return ahead_of_point_slow<D>(o, g, p);
}

Sign ahead_of_edge(const Vec3& a, const Vec3& b, const Vec3& g, const Vec3& p) {
  require_finite<3>(a);
  require_finite<3>(b);
  require_finite<3>(g);
  require_finite<3>(p);
  return filtered_sign([&](auto zero) -> decltype(zero) {
    using NT = decltype(zero);
    const auto e = diff<NT, 3>(b, a);
    const auto w = diff<NT, 3>(p, a);
    const auto gg = as_nt<NT, 3>(g);
    return dot(w, gg) * dot(e, e) - dot(gg, e) * dot(w, e);
  });
}

// Branches on the exact sign of the projection parameter's numerator instead of computing the
// rational t = (p-a).e / e.e: t <= 0 -> nearest point a, t >= 1 -> b, otherwise the squared
// distance is w.w - (w.e)^2 / e.e and, as e.e > 0, its comparison with c^2 is polynomial.
template <int D>
[[gnu::noinline]] Sign compare_point_segment_distance_exact(const Vec<D>& p, const Vec<D>& a, const Vec<D>& b, double c) {
  RIPSNAV_ASSERT(std::isfinite(c), "non-finite distance bound");
  const double r = std::fabs(c);  // only c^2 matters
  if (a == b) return compare_distance<D>(p, a, r);
  const Sign at_a = filtered_sign([&](auto zero) -> decltype(zero) {
    using NT = decltype(zero);
    return dot(diff<NT, D>(p, a), diff<NT, D>(b, a));
  });
  if (at_a != Sign::Positive) return compare_distance<D>(p, a, r);
  const Sign at_b = filtered_sign([&](auto zero) -> decltype(zero) {
    using NT = decltype(zero);
    return dot(diff<NT, D>(p, b), diff<NT, D>(b, a));
  });
  if (at_b != Sign::Negative) return compare_distance<D>(p, b, r);
  return filtered_sign([&](auto zero) -> decltype(zero) {
    using NT = decltype(zero);
    const auto e = diff<NT, D>(b, a);
    const auto w = diff<NT, D>(p, a);
    const NT we = dot(w, e);
    return (dot(w, w) - NT(r) * NT(r)) * dot(e, e) - we * we;
  });
}

// Static filter for the three signs above, in double. Each polynomial is evaluated with at most
// 7 dependent roundings (differences, products, D <= 3 terms, the final combination), so its
// error is below 7u times the same polynomial in absolute values (first order; the second-order
// terms are far below the 2x slack of 16u / 32u, and the bound's own rounding below 3u). Sums of
// absolute values under 2^-900 (where underflow could matter) and any inf/NaN take the exact
// path, as does every sign the filter cannot certify.
template <int D>
Sign compare_point_segment_distance(const Vec<D>& p, const Vec<D>& a, const Vec<D>& b, double c) {
  RIPSNAV_ASSERT(std::isfinite(c), "non-finite distance bound");
  const double r = std::fabs(c);
  if (a == b) return compare_distance<D>(p, a, r);
  double we = 0, we_abs = 0, wbe = 0, wbe_abs = 0, ww = 0, ee = 0;
  for (int i = 0; i < D; ++i) {
    const double e = b[i] - a[i], w = p[i] - a[i], wb = p[i] - b[i];
    we += w * e;
    we_abs += std::fabs(w * e);
    wbe += wb * e;
    wbe_abs += std::fabs(wb * e);
    ww += w * w;
    ee += e * e;
  }
  constexpr double kTiny = 0x1p-900, kLin = 16 * kU, kQuad = 32 * kU;
  if (!(we_abs >= kTiny && wbe_abs >= kTiny && we_abs <= DBL_MAX && wbe_abs <= DBL_MAX))
    return compare_point_segment_distance_exact<D>(p, a, b, c);
  if (we < -kLin * we_abs) return compare_distance<D>(p, a, r);  // projection before a
  if (!(we > kLin * we_abs)) return compare_point_segment_distance_exact<D>(p, a, b, c);
  if (wbe > kLin * wbe_abs) return compare_distance<D>(p, b, r);  // projection past b
  if (!(wbe < -kLin * wbe_abs)) return compare_point_segment_distance_exact<D>(p, a, b, c);
  const double r2 = r * r;
  const double v = (ww - r2) * ee - we * we;
  const double bound = kQuad * ((ww + r2) * ee + we_abs * we_abs);
  if (bound >= kTiny && bound <= DBL_MAX && std::fabs(v) > bound)
    return v > 0 ? Sign::Positive : Sign::Negative;
  return compare_point_segment_distance_exact<D>(p, a, b, c);
}

template Side side_of_fence<2>(std::span<const Vec2>, const Vec2&);
template Side side_of_fence<3>(std::span<const Vec3>, const Vec3&);
template Sign compare_distance<2>(const Vec2&, const Vec2&, double);
template Sign compare_distance<3>(const Vec3&, const Vec3&, double);
template bool within<2>(const Vec2&, const Vec2&, double);
template bool within<3>(const Vec3&, const Vec3&, double);
template bool affinely_independent<2>(std::span<const Vec2>);
template bool affinely_independent<3>(std::span<const Vec3>);
template Sign ahead_of_point<2>(const Vec2&, const Vec2&, const Vec2&);
template Sign ahead_of_point<3>(const Vec3&, const Vec3&, const Vec3&);
template Sign compare_point_segment_distance<2>(const Vec2&, const Vec2&, const Vec2&, double);
template Sign compare_point_segment_distance<3>(const Vec3&, const Vec3&, const Vec3&, double);

}  // namespace ripsnav
