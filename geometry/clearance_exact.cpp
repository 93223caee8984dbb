// Exact polynomial predicates behind geometry/clearance.hpp (the ones predicates.hpp lacks):
// interval arithmetic first, CGAL::Exact_rational when the interval contains 0.
#include <array>
#include <cmath>
#include <limits>

#include "geometry/assert.hpp"
#include "geometry/clearance.hpp"
#include "geometry/predicates.hpp"

namespace ripsnav {
namespace {

using Interval = CGAL::Interval_nt<false>;  // needs an enclosing Protect_FPU_rounding
using Rational = CGAL::Exact_rational;

Sign to_sign(CGAL::Sign s) { return static_cast<Sign>(static_cast<int>(s)); }

// expr receives a zero of the number type and must build everything from it.
template <class Expr>
Sign exact_sign(const Expr& expr) {
  {
    CGAL::Protect_FPU_rounding<true> upward;
    const CGAL::Uncertain<CGAL::Sign> s = CGAL::sign(expr(Interval(0)));
    if (s.is_certain()) return to_sign(s.make_certain());
  }
  return to_sign(CGAL::sign(expr(Rational(0))));
}

template <class NT>
using V3 = std::array<NT, 3>;

template <class NT>
V3<NT> sub(const Vec3& p, const Vec3& q) {
  return {NT(p[0]) - NT(q[0]), NT(p[1]) - NT(q[1]), NT(p[2]) - NT(q[2])};
}
template <class NT>
NT dot(const V3<NT>& a, const V3<NT>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
template <class NT>
V3<NT> cross(const V3<NT>& a, const V3<NT>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

void require_bound(double c) {
  RIPSNAV_ASSERT(std::isfinite(c) && c >= 0, "distance bound must be finite and >= 0");
}

}  // namespace

Sign compare_offset(double x, double lo, double r) {
  // Double filter: the two roundings move (x - lo) - r by less than 3 u (|x| + |lo| + |r|).
  const double d = (x - lo) - r;
  const double err = 4 * std::numeric_limits<double>::epsilon() * (std::fabs(x) + std::fabs(lo) + std::fabs(r));
  if (d > err) return Sign::Positive;
  if (d < -err) return Sign::Negative;
  return exact_sign([&](auto zero) -> decltype(zero) {
    using NT = decltype(zero);
    return (NT(x) - NT(lo)) - NT(r);
  });
}

Sign compare_point_triangle_distance(const Vec3& p, const Triangle3& t, double c) {
  require_bound(c);
  Sign s = Sign::Positive;
  for (int k = 0; k < 3; ++k)
    s = min_sign(s, compare_point_segment_distance<3>(p, t[k], t[(k + 1) % 3], c));
  if (s == Sign::Negative) return s;
  // p projects into the closed triangle iff it is on the inner side of the three planes through
  // the edges orthogonal to the triangle; then the distance is the distance to the plane.
  for (int k = 0; k < 3; ++k) {
    const Sign inner = exact_sign([&](auto zero) -> decltype(zero) {
      using NT = decltype(zero);
      const V3<NT> n = cross(sub<NT>(t[1], t[0]), sub<NT>(t[2], t[0]));
      return dot(cross(n, sub<NT>(t[(k + 1) % 3], t[k])), sub<NT>(p, t[k]));
    });
    if (inner == Sign::Negative) return s;
  }
  const Sign face = exact_sign([&](auto zero) -> decltype(zero) {
    using NT = decltype(zero);
    const V3<NT> n = cross(sub<NT>(t[1], t[0]), sub<NT>(t[2], t[0]));
    const NT h = dot(n, sub<NT>(p, t[0]));
    return h * h - NT(c) * NT(c) * dot(n, n);
  });
  return min_sign(s, face);
}

// When the closest points of the two supporting lines lie strictly inside both segments, their
// distance is a candidate of the segment distance.
Sign detail::compare_segment_segment_interior3(const Vec3& a, const Vec3& b, const Vec3& c,
                                               const Vec3& d, double r) {
  // d1 = b - a, d2 = d - c, w = a - c; closest line parameters s = sN / den, t = tN / den.
  auto den_of = [&](auto zero) -> decltype(zero) {
    using NT = decltype(zero);
    const V3<NT> d1 = sub<NT>(b, a), d2 = sub<NT>(d, c);
    const NT B = dot(d1, d2);
    return dot(d1, d1) * dot(d2, d2) - B * B;
  };
  if (exact_sign(den_of) == Sign::Zero) return Sign::Positive;  // parallel: endpoints decide
  auto s_num = [&](auto zero) -> decltype(zero) {
    using NT = decltype(zero);
    const V3<NT> d1 = sub<NT>(b, a), d2 = sub<NT>(d, c), w = sub<NT>(a, c);
    return dot(d1, d2) * dot(d2, w) - dot(d2, d2) * dot(d1, w);
  };
  auto t_num = [&](auto zero) -> decltype(zero) {
    using NT = decltype(zero);
    const V3<NT> d1 = sub<NT>(b, a), d2 = sub<NT>(d, c), w = sub<NT>(a, c);
    return dot(d1, d1) * dot(d2, w) - dot(d1, d2) * dot(d1, w);
  };
  auto strictly_inside = [&](auto num) {
    if (exact_sign(num) != Sign::Positive) return false;
    return exact_sign([&](auto zero) -> decltype(zero) { return den_of(zero) - num(zero); }) ==
           Sign::Positive;
  };
  if (!strictly_inside(s_num) || !strictly_inside(t_num)) return Sign::Positive;
  return exact_sign([&](auto zero) -> decltype(zero) {
    using NT = decltype(zero);
    const V3<NT> n = cross(sub<NT>(b, a), sub<NT>(d, c));
    const NT h = dot(n, sub<NT>(a, c));
    return h * h - NT(r) * NT(r) * dot(n, n);
  });
}

}  // namespace ripsnav
