// Virtual nodes and degenerate candidates. Constructions are plain double arithmetic written out
// coordinate by coordinate (fixed evaluation order, no Eigen reductions) so every robot gets the
// same bits; all decisions (too wide, side, within R, ahead, ordering) are exact. CGAL is used
// only for the exact too-wide test and the exact distance ordering.
#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>

#include <CGAL/Mpzf.h>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"
#include "geometry/virtual_node.hpp"

namespace ripsnav {
namespace {

using Interval = CGAL::Interval_nt<false>;  // needs an enclosing Protect_FPU_rounding
// The expressions here are sums and products of doubles: Mpzf (a binary float with an exact,
// growing mantissa, limbs kept inline) computes them exactly without Gmpq's allocations and gcds.
using Exact = CGAL::Mpzf;

// Interval filter, then exact (same scheme as predicates_exact.cpp; expr must return NT
// explicitly, expression templates would dangle).
template <class Expr>
int filtered_sign(const Expr& expr) {
  {
    static_assert(std::is_same_v<decltype(expr(Exact(0))), Exact>);
    CGAL::Protect_FPU_rounding<true> upward;
    const CGAL::Uncertain<CGAL::Sign> s = CGAL::sign(expr(Interval(0)));
    if (s.is_certain()) return static_cast<int>(s.make_certain());
  }
  return static_cast<int>(CGAL::sign(expr(Exact(0))));
}

template <class NT, int D>
std::array<NT, D> diff_nt(const Vec<D>& p, const Vec<D>& q) {
  std::array<NT, D> d;
  for (int i = 0; i < D; ++i) d[i] = NT(p[i]) - NT(q[i]);
  return d;
}
template <class NT, std::size_t D>
NT dot_nt(const std::array<NT, D>& a, const std::array<NT, D>& b) {
  NT s = a[0] * b[0];
  for (std::size_t i = 1; i < D; ++i) s += a[i] * b[i];
  return s;
}

// cos/sin of k * 15 degrees, k = 0..6, from correctly rounded sqrt (libm-independent bits).
struct AngleTable {
  std::array<double, 7> cos;
  std::array<double, 7> sin;
};
const AngleTable& angles() {
  static const AngleTable table = [] {
    const double s2 = std::sqrt(2.0), s3 = std::sqrt(3.0), s6 = std::sqrt(6.0);
    AngleTable t;
    t.cos = {1.0, (s6 + s2) / 4, s3 / 2, s2 / 2, 0.5, (s6 - s2) / 4, 0.0};
    for (int k = 0; k < 7; ++k) t.sin[k] = t.cos[6 - k];
    return t;
  }();
  return table;
}

double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross3(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// g / |g|, scaled by its largest coordinate first so |g| cannot overflow or underflow.
template <int D>
bool unit(const Vec<D>& g, Vec<D>* out) {
  double m = 0;
  for (int i = 0; i < D; ++i) m = std::max(m, std::fabs(g[i]));
  if (!(m > 0) || !std::isfinite(m)) return false;
  Vec<D> x;
  double n2 = 0;
  for (int i = 0; i < D; ++i) {
    x[i] = g[i] / m;
    n2 += x[i] * x[i];
  }
  const double n = std::sqrt(n2);
  for (int i = 0; i < D; ++i) (*out)[i] = x[i] / n;
  return true;
}

template <int D>
Vec<D> along(const Vec<D>& o, double t, const Vec<D>& dir) {
  Vec<D> p;
  for (int i = 0; i < D; ++i) p[i] = o[i] + t * dir[i];
  return p;
}

template <int D>
Vec<D> midpoint(const Vec<D>& a, const Vec<D>& b) {
  Vec<D> m;
  for (int i = 0; i < D; ++i) m[i] = 0.5 * (a[i] + b[i]);
  return m;
}

// Circumradius of triangle abc exceeds L >= 0, exactly: with u = b-a, v = c-a,
// rho^2 = |u|^2 |v|^2 |u-v|^2 / (4 |u x v|^2), so rho > L <=> |u|^2|v|^2|b-c|^2 > 4 L^2 |u x v|^2.
bool too_wide_3(const Vec3& a, const Vec3& b, const Vec3& c, double L) {
  return filtered_sign([&](auto zero) -> decltype(zero) {
           using NT = decltype(zero);
           const auto u = diff_nt<NT, 3>(b, a);
           const auto v = diff_nt<NT, 3>(c, a);
           const auto w = diff_nt<NT, 3>(b, c);
           const std::array<NT, 3> n = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                                        u[0] * v[1] - u[1] * v[0]};
           const NT l(L);
           return dot_nt(u, u) * dot_nt(v, v) * dot_nt(w, w) - NT(4) * l * l * dot_nt(n, n);
         }) > 0;
}

// Side::Positive is orientation(a, b, p) > 0, i.e. left of a->b.
Vec2 construct(const Vec2& a, const Vec2& b, Side side, double L) {
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  const double len = std::sqrt(dx * dx + dy * dy);
  const double half = 0.5 * len;
  const double h = std::sqrt(std::max(0.0, (L - half) * (L + half)));
  const double s = side == Side::Positive ? h : -h;
  const Vec2 n(-dy / len, dx / len);
  return along<2>(midpoint<2>(a, b), s, n);
}

// Circumcentre a + (|u|^2 (v x n) + |v|^2 (n x u)) / (2|n|^2), n = u x v; orientation(a,b,c,p)
// is sign(n . (p - a)), so Side::Positive lifts along +n.
Vec3 construct(const Vec3& a, const Vec3& b, const Vec3& c, Side side, double L) {
  const Vec3 u(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
  const Vec3 v(c[0] - a[0], c[1] - a[1], c[2] - a[2]);
  const Vec3 n = cross3(u, v);
  const double uu = dot3(u, u), vv = dot3(v, v), nn = dot3(n, n);
  const Vec3 vn = cross3(v, n), nu = cross3(n, u);
  Vec3 off;
  for (int i = 0; i < 3; ++i) off[i] = (uu * vn[i] + vv * nu[i]) / (2 * nn);
  const double rho2 = dot3(off, off);
  const double h = std::sqrt(std::max(0.0, L * L - rho2));
  const double s = side == Side::Positive ? h : -h;
  const double len = std::sqrt(nn);
  const Vec3 nhat(n[0] / len, n[1] / len, n[2] / len);
  return along<3>(along<3>(a, 1.0, off), s, nhat);
}

// |p - t|^2 in doubles. Five roundings (the differences, the squares, two sums) of non-negative
// terms: within 5u/(1-5u) of the exact value, relative, while no term underflows.
template <int D>
double dist2(const Vec<D>& p, const Vec<D>& t) {
  double s = 0;
  for (int i = 0; i < D; ++i) {
    const double d = p[i] - t[i];
    s += d * d;
  }
  return s;
}

// Ascending exact distance to target, then sample: a strict order, so the result is unique. The
// double keys decide when they differ by more than their error (8u of their sum; sums below
// 1e-270 or not finite go exact); the rest, the mirrored fan samples mostly, exactly.
template <int D>
void sort_by_target(std::vector<DegenerateCandidate<D>>* cands, const Vec<D>& target) {
  constexpr std::size_t kMax = D == 2 ? 11 : 41;  // the most samples a fan keeps
  RIPSNAV_ASSERT(cands->size() <= kMax, "more degenerate samples than a fan has");
  struct Keyed {
    double d2;
    DegenerateCandidate<D> c;
  };
  std::array<Keyed, kMax> k;
  const std::size_t n = std::min(cands->size(), kMax);  // the bound made visible to the compiler
  for (std::size_t i = 0; i < n; ++i) k[i] = {dist2<D>((*cands)[i].p, target), (*cands)[i]};
  const auto less = [&](const Keyed& x, const Keyed& y) {
    const double sum = x.d2 + y.d2, diff = x.d2 - y.d2;
    if (sum >= 1e-270 && sum <= 1e300 && std::fabs(diff) > 0x1p-50 * sum) return diff < 0;
    const int s = filtered_sign([&](auto zero) -> decltype(zero) {
      using NT = decltype(zero);
      const auto dx = diff_nt<NT, D>(x.c.p, target);
      const auto dy = diff_nt<NT, D>(y.c.p, target);
      return dot_nt(dx, dx) - dot_nt(dy, dy);
    });
    return s < 0 || (s == 0 && x.c.sample < y.c.sample);
  };
  // Insertion sort: at most 41 entries, cheap comparisons.
  for (std::size_t i = 1; i < n; ++i) {
    const Keyed x = k[i];
    std::size_t j = i;
    for (; j > 0 && less(x, k[j - 1]); --j) k[j] = k[j - 1];
    k[j] = x;
  }
  for (std::size_t i = 0; i < n; ++i) (*cands)[i] = k[i].c;
}

// Sample order shared by the 2D vertex and 3D edge fans: 0, +15, -15, ..., +75, -75 degrees.
template <class Emit>
void fan(const Emit& emit) {
  const AngleTable& t = angles();
  emit(t.cos[0], t.sin[0], 0);
  for (int k = 1; k <= 5; ++k) {
    emit(t.cos[k], t.sin[k], 2 * k - 1);
    emit(t.cos[k], -t.sin[k], 2 * k);
  }
}

// Orthonormal frame (e1, e2) perpendicular to unit ghat: e1 = unit(ghat x axis_i), i the axis
// with the smallest |ghat_i| (first on ties); e2 = ghat x e1.
void frame(const Vec3& ghat, Vec3* e1, Vec3* e2) {
  int i = 0;
  for (int j = 1; j < 3; ++j) {
    if (std::fabs(ghat[j]) < std::fabs(ghat[i])) i = j;
  }
  Vec3 axis = Vec3::Zero();
  axis[i] = 1.0;
  const bool ok = unit<3>(cross3(ghat, axis), e1);
  RIPSNAV_ASSERT(ok, "degenerate frame");
  *e2 = cross3(ghat, *e1);
}

}  // namespace

template <int D>
VirtualNode<D> virtual_node(std::span<const Vec<D>> fence, Side side, double R, double delta) {
  RIPSNAV_ASSERT(fence.size() == static_cast<std::size_t>(D), "fence needs D vertices");
  RIPSNAV_ASSERT(side != Side::OnHyperplane, "virtual node needs a side");
  RIPSNAV_ASSERT(std::isfinite(R) && std::isfinite(delta), "non-finite R or delta");
  VirtualNode<D> out;
  if (!affinely_independent<D>(fence)) {
    out.status = VirtualNodeStatus::Degenerate;
    return out;
  }
  const double L = R - delta;
  bool wide = !(L >= 0);
  if (!wide) {
    if constexpr (D == 2) {
      wide = compare_distance<2>(fence[0], fence[1], 2 * L) == Sign::Positive;
    } else {
      wide = too_wide_3(fence[0], fence[1], fence[2], L);
    }
  }
  if (wide) {
    out.status = VirtualNodeStatus::TooWide;
    return out;
  }
  Vec<D> p;
  if constexpr (D == 2) {
    p = construct(fence[0], fence[1], side, L);
  } else {
    p = construct(fence[0], fence[1], fence[2], side, L);
  }
  bool ok = p.allFinite() && side_of_fence<D>(fence, p) == side;
  for (const Vec<D>& v : fence) ok = ok && within<D>(p, v, R);
  out.status = ok ? VirtualNodeStatus::Ok : VirtualNodeStatus::VerifyFailed;
  if (ok) out.p = p;
  return out;
}

template <int D>
std::vector<DegenerateCandidate<D>> degenerate_vertex_candidates(const Vec<D>& v, const Vec<D>& g,
                                                                 const Vec<D>& target, double R,
                                                                 double delta) {
  std::vector<DegenerateCandidate<D>> out;
  const double L = R - delta;
  Vec<D> ghat;
  if (!(L > 0) || !unit<D>(g, &ghat)) return out;
  const auto keep = [&](const Vec<D>& dir, int sample) {
    const Vec<D> p = along<D>(v, L, dir);
    if (ahead_of_point<D>(v, g, p) == Sign::Positive && within<D>(p, v, R)) {
      out.push_back({p, sample});
    }
  };
  if constexpr (D == 2) {
    // Positive angles turn counter-clockwise from g.
    fan([&](double c, double s, int sample) {
      keep(Vec2(c * ghat[0] - s * ghat[1], s * ghat[0] + c * ghat[1]), sample);
    });
  } else {
    const AngleTable& t = angles();
    Vec3 e1, e2;
    frame(ghat, &e1, &e2);
    keep(ghat, 0);
    // Azimuth j * 45 degrees from e1 towards e2.
    const std::array<double, 8> ca = {1, t.cos[3], 0, -t.cos[3], -1, -t.cos[3], 0, t.cos[3]};
    const std::array<double, 8> sa = {0, t.sin[3], 1, t.sin[3], 0, -t.sin[3], -1, -t.sin[3]};
    for (int k = 1; k <= 5; ++k) {
      for (int j = 0; j < 8; ++j) {
        Vec3 dir;
        for (int i = 0; i < 3; ++i) {
          dir[i] = t.cos[k] * ghat[i] + t.sin[k] * (ca[j] * e1[i] + sa[j] * e2[i]);
        }
        keep(dir, 1 + 8 * (k - 1) + j);
      }
    }
  }
  sort_by_target<D>(&out, target);
  return out;
}

std::vector<DegenerateCandidate<3>> degenerate_edge_candidates(const Vec3& a, const Vec3& b,
                                                               const Vec3& g, const Vec3& target,
                                                               double R, double delta) {
  std::vector<DegenerateCandidate<3>> out;
  const double L = R - delta;
  const Vec3 e(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
  Vec3 ehat;
  if (!(L > 0) || !unit<3>(e, &ehat)) return out;
  const double half = 0.5 * std::sqrt(dot3(e, e));
  const double r2 = (L - half) * (L + half);
  if (!(r2 > 0)) return out;
  const double radius = std::sqrt(r2);
  const double ge = dot3(g, ehat);
  const Vec3 w(g[0] - ge * ehat[0], g[1] - ge * ehat[1], g[2] - ge * ehat[2]);
  Vec3 what;
  // When g is (nearly) parallel to e, w is zero or noise; the exact ahead_of_edge test below
  // then rejects every point that is not truly ahead.
  if (!unit<3>(w, &what)) return out;
  const Vec3 u2 = cross3(ehat, what);  // positive angles turn right-handedly about b - a
  const Vec3 m = midpoint<3>(a, b);
  fan([&](double c, double s, int sample) {
    Vec3 dir;
    for (int i = 0; i < 3; ++i) dir[i] = c * what[i] + s * u2[i];
    const Vec3 p = along<3>(m, radius, dir);
    if (ahead_of_edge(a, b, g, p) == Sign::Positive && within<3>(p, a, R) && within<3>(p, b, R)) {
      out.push_back({p, sample});
    }
  });
  sort_by_target<3>(&out, target);
  return out;
}

template VirtualNode<2> virtual_node<2>(std::span<const Vec2>, Side, double, double);
template VirtualNode<3> virtual_node<3>(std::span<const Vec3>, Side, double, double);
template std::vector<DegenerateCandidate<2>> degenerate_vertex_candidates<2>(const Vec2&,
                                                                             const Vec2&,
                                                                             const Vec2&, double,
                                                                             double);
template std::vector<DegenerateCandidate<3>> degenerate_vertex_candidates<3>(const Vec3&,
                                                                             const Vec3&,
                                                                             const Vec3&, double,
                                                                             double);

}  // namespace ripsnav
