#include "maps/free_space.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "geometry/assert.hpp"

namespace ripsnav {

const char* to_string(Reach r) {
  switch (r) {
    case Reach::Connected:
      return "connected";
    case Reach::Disconnected:
      return "disconnected";
    case Reach::StartBlocked:
      return "start blocked";
    case Reach::GoalBlocked:
      return "goal blocked";
  }
  return "?";
}

namespace {

// Squared distances are stored capped: min(true, kCap) is exact for every value below kCap
// (a capped input only ever produces results >= kCap), and kFar marks "no site at all".
constexpr std::uint16_t kFar = std::numeric_limits<std::uint16_t>::max();
constexpr std::uint16_t kCap = kFar - 1;

// Felzenszwalb-Huttenlocher 1D squared distance transform of f (kFar = no site) in place.
// Integer results stay exact: every value is below 2^53.
void transform_line(std::vector<double>& f, std::vector<double>& d, std::vector<int>& v,
                    std::vector<double>& z) {
  const int n = static_cast<int>(f.size());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f[q] == kInf) continue;
    const double fq = f[q] + double(q) * q;
    double s = 0.0;
    while (k >= 0) {
      const int p = v[k];
      s = (fq - (f[p] + double(p) * p)) / (2.0 * (q - p));
      if (s > z[k]) break;
      --k;
    }
    ++k;
    v[k] = q;
    z[k] = k == 0 ? -kInf : s;
    z[k + 1] = kInf;
  }
  if (k < 0) return;  // no site on this line: everything stays infinite
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z[j + 1] < q) ++j;
    const double dq = double(q - v[j]);
    d[q] = dq * dq + f[v[j]];
  }
  f.swap(d);
}

// Squared EDT (in cells^2) of a grid whose zero cells are sites, kFar elsewhere, in place.
template <int D>
void distance_transform(std::vector<std::uint16_t>& g, const std::array<int, D>& n) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::size_t stride = 1;
  for (int axis = 0; axis < D; ++axis) {
    const int len = n[axis];
    std::vector<double> f(len), d(len), z(len + 1);
    std::vector<int> v(len);
    const std::size_t lines = g.size() / len;
    for (std::size_t line = 0; line < lines; ++line) {
      // Start of this line: split `line` into the part below and above `axis`.
      const std::size_t lo = line % stride;
      const std::size_t hi = line / stride;
      const std::size_t base = lo + hi * stride * len;
      for (int q = 0; q < len; ++q) {
        const std::uint16_t x = g[base + q * stride];
        f[q] = x == kFar ? kInf : double(x);
      }
      transform_line(f, d, v, z);
      for (int q = 0; q < len; ++q) {
        g[base + q * stride] =
            f[q] == kInf ? kFar : static_cast<std::uint16_t>(std::min<double>(f[q], kCap));
      }
    }
    stride *= len;
  }
}

// Range of cell indices [lo, hi] whose centres min + (i + 0.5) h lie in [a, b], clamped.
bool centre_range(double a, double b, double min, double h, int n, int& lo, int& hi) {
  lo = static_cast<int>(std::max(0.0, std::ceil((a - min) / h - 0.5)));
  const double top = std::floor((b - min) / h - 0.5);
  if (top < 0.0) return false;
  hi = static_cast<int>(std::min<double>(n - 1, top));
  return lo <= hi;
}

// Range of cells [lo, hi] that meet the closed interval [a, b], clamped.
bool touch_range(double a, double b, double min, double h, int n, int& lo, int& hi) {
  lo = static_cast<int>(std::max(0.0, std::ceil((a - min) / h) - 1.0));
  const double top = std::floor((b - min) / h);
  if (top < 0.0) return false;
  hi = static_cast<int>(std::min<double>(n - 1, top));
  return lo <= hi;
}

double point_segment_distance2(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0.0 ? (p - a).dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * ab - p).squaredNorm();
}

template <int D>
void mark_boxes(const Aabb<D>& gb, double h, const std::array<int, D>& n, const Aabb<D>& box,
                bool centres, std::vector<std::uint8_t>& mask) {
  std::array<int, D> lo{}, hi{};
  for (int k = 0; k < D; ++k) {
    const bool ok = centres ? centre_range(box.min[k], box.max[k], gb.min[k], h, n[k], lo[k], hi[k])
                            : touch_range(box.min[k], box.max[k], gb.min[k], h, n[k], lo[k], hi[k]);
    if (!ok) return;
  }
  if constexpr (D == 2) {
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int x = lo[0]; x <= hi[0]; ++x) mask[std::size_t(y) * n[0] + x] = 1;
  } else {
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) mask[(std::size_t(z) * n[1] + y) * n[0] + x] = 1;
  }
}

}  // namespace

template <int D>
void ClearanceGrid<D>::init(const Aabb<D>& bounds, const FreeSpaceDef& def) {
  RIPSNAV_ASSERT(def.cell > 0.0 && def.max_cells > 0, "bad FreeSpaceDef");
  bounds_ = bounds;
  h_ = def.cell;
  for (;;) {
    double cells = 1.0;
    for (int k = 0; k < D; ++k) {
      n_[k] = std::max(1, static_cast<int>(std::ceil((bounds.max[k] - bounds.min[k]) / h_)));
      cells *= n_[k];
    }
    if (cells <= double(def.max_cells)) break;
    h_ *= std::pow(cells / double(def.max_cells), 1.0 / D) * 1.001;
  }
  size_ = 1;
  for (int k = 0; k < D; ++k) size_ *= static_cast<std::size_t>(n_[k]);
  double padded = 1.0;
  for (int k = 0; k < D; ++k) padded *= n_[k] + 2;
  RIPSNAV_ASSERT(padded < 4294967296.0, "grid too large for 32-bit cell ids");
}

template <int D>
void ClearanceGrid<D>::finish(std::vector<std::uint8_t>& strict,
                              std::vector<std::uint8_t>& conservative) {
  auto to_sites = [](const std::vector<std::uint8_t>& m) {
    std::vector<std::uint16_t> g(m.size());
    for (std::size_t i = 0; i < m.size(); ++i) g[i] = m[i] ? 0 : kFar;
    return g;
  };
  edt_strict_ = to_sites(strict);
  strict = {};
  distance_transform<D>(edt_strict_, n_);
  edt_conservative_ = to_sites(conservative);
  conservative = {};
  distance_transform<D>(edt_conservative_, n_);
}

template <int D>
ClearanceGrid<D> ClearanceGrid<D>::from_world(const World2& world,
                                              const FreeSpaceDef& def) requires(D == 2) {
  // Clang 14 instantiates constrained members in explicit instantiations: guard the body.
  if constexpr (D == 2) {
    ClearanceGrid g;
    g.init(world.bounds(), def);
    const double h = g.h_;
    const Aabb2& gb = g.bounds_;
    std::vector<std::uint8_t> strict(g.size_, 0);
    // Strict: scanline parity at cell-centre rows, half-open in y so every crossing counts once.
    std::vector<double> xs;
    const auto& boxes = world.obstacle_boxes();
    for (std::size_t o = 0; o < world.obstacles().size(); ++o) {
      const Polygon& poly = world.obstacles()[o];
      int ylo, yhi;
      if (!centre_range(boxes[o].min.y(), boxes[o].max.y(), gb.min.y(), h, g.n_[1], ylo, yhi))
        continue;
      for (int row = ylo; row <= yhi; ++row) {
        const double y = gb.min.y() + (row + 0.5) * h;
        xs.clear();
        auto add_ring = [&](const std::vector<Vec2>& ring) {
          for (std::size_t i = 0; i < ring.size(); ++i) {
            const Vec2& a = ring[i];
            const Vec2& b = ring[(i + 1) % ring.size()];
            if ((a.y() <= y && y < b.y()) || (b.y() <= y && y < a.y()))
              xs.push_back(a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y()));
          }
        };
        add_ring(poly.outer);
        for (const auto& hole : poly.holes) add_ring(hole);
        std::sort(xs.begin(), xs.end());
        for (std::size_t i = 0; i + 1 < xs.size(); i += 2) {
          int xlo, xhi;
          if (!centre_range(xs[i], xs[i + 1], gb.min.x(), h, g.n_[0], xlo, xhi)) continue;
          for (int x = xlo; x <= xhi; ++x) strict[std::size_t(row) * g.n_[0] + x] = 1;
        }
      }
    }
    // Conservative: strict plus every cell whose centre is within half a diagonal of an edge
    // (a cell holding an obstacle point but not its centre is crossed by the boundary).
    std::vector<std::uint8_t> conservative = strict;
    const double e = h * std::sqrt(2.0) / 2.0;
    for (const Segment2& s : world.segments()) {
      int xlo, xhi, ylo, yhi;
      if (!centre_range(std::min(s.a.x(), s.b.x()) - e, std::max(s.a.x(), s.b.x()) + e, gb.min.x(), h,
                        g.n_[0], xlo, xhi) ||
          !centre_range(std::min(s.a.y(), s.b.y()) - e, std::max(s.a.y(), s.b.y()) + e, gb.min.y(), h,
                        g.n_[1], ylo, yhi))
        continue;
      for (int y = ylo; y <= yhi; ++y)
        for (int x = xlo; x <= xhi; ++x) {
          const Vec2 c(gb.min.x() + (x + 0.5) * h, gb.min.y() + (y + 0.5) * h);
          if (point_segment_distance2(c, s.a, s.b) <= e * e * (1.0 + 1e-9))
            conservative[std::size_t(y) * g.n_[0] + x] = 1;
        }
    }
    g.finish(strict, conservative);
    return g;
  } else {
    RIPSNAV_ASSERT(false, "ClearanceGrid::from_world(World2) needs D == 2");
    return {};
  }
}

template <int D>
ClearanceGrid<D> ClearanceGrid<D>::from_boxes(const Aabb<D>& bounds, std::span<const Aabb<D>> boxes,
                                              const FreeSpaceDef& def) {
  ClearanceGrid g;
  g.init(bounds, def);
  std::vector<std::uint8_t> strict(g.size_, 0), conservative(g.size_, 0);
  for (const Aabb<D>& b : boxes) {
    mark_boxes<D>(g.bounds_, g.h_, g.n_, b, true, strict);
    mark_boxes<D>(g.bounds_, g.h_, g.n_, b, false, conservative);
  }
  g.finish(strict, conservative);
  return g;
}

template <int D>
std::size_t ClearanceGrid<D>::index(const std::array<int, D>& c) const {
  std::size_t i = 0;
  for (int k = D - 1; k >= 0; --k) i = i * n_[k] + c[k];
  return i;
}

template <int D>
bool ClearanceGrid<D>::cell_of(const Vec<D>& p, std::array<int, D>& c) const {
  for (int k = 0; k < D; ++k) {
    const double t = std::floor((p[k] - bounds_.min[k]) / h_);
    if (!(t >= 0.0 && t < n_[k])) return false;
    c[k] = static_cast<int>(t);
  }
  return true;
}

template <int D>
double ClearanceGrid<D>::bounds_distance(std::size_t i) const {
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < D; ++k) {
    const double c = bounds_.min[k] + (double(i % n_[k]) + 0.5) * h_;
    i /= n_[k];
    best = std::min({best, c - bounds_.min[k], bounds_.max[k] - c});
  }
  return best;
}

// The mask in padded layout: every axis gets one extra cell on both ends, always 0, so the
// search needs no bounds checks. free(i, bounds_distance) decides cell i (unpadded index).
template <int D>
template <class F>
std::vector<std::uint8_t> ClearanceGrid<D>::padded_mask(F&& free) const {
  std::array<std::vector<double>, D> axis_dist;
  for (int k = 0; k < D; ++k)
    for (int x = 0; x < n_[k]; ++x) {
      const double c = bounds_.min[k] + (x + 0.5) * h_;
      axis_dist[k].push_back(std::min(c - bounds_.min[k], bounds_.max[k] - c));
    }
  std::size_t padded = 1;
  for (int k = 0; k < D; ++k) padded *= static_cast<std::size_t>(n_[k] + 2);
  std::vector<std::uint8_t> m(padded, 0);
  const int nz = D == 3 ? n_[D - 1] : 1;
  const std::size_t px = n_[0] + 2, py = n_[1] + 2;
  std::size_t i = 0;
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < n_[1]; ++y) {
      const double dyz = D == 3 ? std::min(axis_dist[1][y], axis_dist[D - 1][z]) : axis_dist[1][y];
      const std::size_t row = ((D == 3 ? std::size_t(z + 1) : 0) * py + (y + 1)) * px + 1;
      for (int x = 0; x < n_[0]; ++x, ++i)
        m[row + x] = free(i, std::min(dyz, axis_dist[0][x])) ? 1 : 0;
    }
  return m;
}

template <int D>
std::size_t ClearanceGrid<D>::padded_index(const std::array<int, D>& c) const {
  std::size_t i = 0;
  for (int k = D - 1; k >= 0; --k) i = i * (n_[k] + 2) + (c[k] + 1);
  return i;
}

template <int D>
std::vector<std::uint8_t> ClearanceGrid<D>::sure_mask(double r) const {
  const double diag = h_ * std::sqrt(double(D));
  const double t = (r + diag) / h_;
  RIPSNAV_ASSERT(t * t < kCap, "radius too large for the grid cell");
  return padded_mask([&](std::size_t i, double bd) {
    const std::uint16_t d2 = edt_conservative_[i];
    return (d2 == kFar || double(d2) > t * t) && bd - diag / 2 > r;
  });
}

template <int D>
std::vector<std::uint8_t> ClearanceGrid<D>::possible_mask(double r) const {
  const double half_diag = h_ * std::sqrt(double(D)) / 2;
  const double t = (r - half_diag) / h_;
  RIPSNAV_ASSERT(t <= 0.0 || t * t < kCap, "radius too large for the grid cell");
  return padded_mask([&](std::size_t i, double bd) {
    const std::uint16_t d2 = edt_strict_[i];
    const bool far = t <= 0.0 || d2 == kFar || double(d2) >= t * t;
    return far && bd >= r - half_diag;
  });
}

template <int D>
Reach ClearanceGrid<D>::search(const Vec<D>& a, const Vec<D>& b, std::vector<std::uint8_t> open,
                               bool corner_adjacency) const {
  // open (padded layout): 1 = free and not yet visited.
  std::array<int, D> ca{}, cb{};
  if (!cell_of(a, ca) || !open[padded_index(ca)]) return Reach::StartBlocked;
  if (!cell_of(b, cb) || !open[padded_index(cb)]) return Reach::GoalBlocked;
  const std::size_t target = padded_index(cb);
  // Neighbour offsets: faces only, or every cell sharing at least a corner.
  std::array<std::ptrdiff_t, D> stride{};
  stride[0] = 1;
  for (int k = 1; k < D; ++k) stride[k] = stride[k - 1] * (n_[k - 1] + 2);
  std::vector<std::ptrdiff_t> offs;
  const int total = D == 2 ? 9 : 27;
  for (int code = 0; code < total; ++code) {
    int c = code, nonzero = 0;
    std::ptrdiff_t off = 0;
    for (int k = 0; k < D; ++k) {
      const int o = c % 3 - 1;
      c /= 3;
      nonzero += o != 0;
      off += o * stride[k];
    }
    if (nonzero == 0 || (!corner_adjacency && nonzero != 1)) continue;
    offs.push_back(off);
  }
  std::vector<std::uint32_t> queue{static_cast<std::uint32_t>(padded_index(ca))};
  open[queue[0]] = 0;
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const std::size_t cur = queue[head];
    if (cur == target) return Reach::Connected;
    for (const std::ptrdiff_t off : offs) {
      const std::size_t ni = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(cur) + off);
      if (!open[ni]) continue;
      open[ni] = 0;
      queue.push_back(static_cast<std::uint32_t>(ni));
    }
  }
  return Reach::Disconnected;
}

template <int D>
Reach ClearanceGrid<D>::surely_connected(const Vec<D>& a, const Vec<D>& b, double r) const {
  return search(a, b, sure_mask(r), false);
}

template <int D>
Reach ClearanceGrid<D>::possibly_connected(const Vec<D>& a, const Vec<D>& b, double r) const {
  return search(a, b, possible_mask(r), true);
}

template <int D>
bool ClearanceGrid<D>::surely_clear(const Vec<D>& p, double r) const {
  std::array<int, D> c{};
  if (!cell_of(p, c)) return false;
  const std::size_t i = index(c);
  const double diag = h_ * std::sqrt(double(D));
  const double t = (r + diag) / h_;
  RIPSNAV_ASSERT(t * t < kCap, "radius too large for the grid cell");
  const std::uint16_t d2 = edt_conservative_[i];
  return (d2 == kFar || double(d2) > t * t) && bounds_distance(i) - diag / 2 > r;
}

template class ClearanceGrid<2>;
template class ClearanceGrid<3>;

// ---- union measure ----

namespace {

// Segment tree over elementary intervals of sorted unique coordinates `ys`: covered length.
class CoverTree {
 public:
  explicit CoverTree(const std::vector<double>& ys)
      : ys_(ys), count_(4 * ys.size() + 4, 0), len_(4 * ys.size() + 4, 0.0) {}
  void add(int lo, int hi, int delta) {
    if (lo < hi) update(1, 0, static_cast<int>(ys_.size()) - 1, lo, hi, delta);
  }
  double covered() const { return len_[1]; }

 private:
  void update(int node, int l, int r, int lo, int hi, int delta) {
    if (hi <= l || r <= lo) return;
    if (lo <= l && r <= hi) {
      count_[node] += delta;
    } else {
      const int m = (l + r) / 2;
      update(2 * node, l, m, lo, hi, delta);
      update(2 * node + 1, m, r, lo, hi, delta);
    }
    if (count_[node] > 0) {
      len_[node] = ys_[r] - ys_[l];
    } else if (r - l == 1) {
      len_[node] = 0.0;
    } else {
      len_[node] = len_[2 * node] + len_[2 * node + 1];
    }
  }
  const std::vector<double>& ys_;
  std::vector<int> count_;
  std::vector<double> len_;
};

bool clip_box(const Aabb2& clip, const Aabb2& b, Aabb2& out) {
  out.min = b.min.cwiseMax(clip.min);
  out.max = b.max.cwiseMin(clip.max);
  return out.min.x() < out.max.x() && out.min.y() < out.max.y();
}

}  // namespace

double union_measure(const Aabb2& clip, std::span<const Aabb2> boxes) {
  std::vector<Aabb2> bs;
  for (const Aabb2& b : boxes) {
    Aabb2 c;
    if (clip_box(clip, b, c)) bs.push_back(c);
  }
  if (bs.empty()) return 0.0;
  std::vector<double> ys;
  for (const Aabb2& b : bs) {
    ys.push_back(b.min.y());
    ys.push_back(b.max.y());
  }
  std::sort(ys.begin(), ys.end());
  ys.erase(std::unique(ys.begin(), ys.end()), ys.end());
  struct Event {
    double x;
    int lo, hi, delta;
  };
  std::vector<Event> ev;
  auto yi = [&](double y) {
    return static_cast<int>(std::lower_bound(ys.begin(), ys.end(), y) - ys.begin());
  };
  for (const Aabb2& b : bs) {
    ev.push_back({b.min.x(), yi(b.min.y()), yi(b.max.y()), +1});
    ev.push_back({b.max.x(), yi(b.min.y()), yi(b.max.y()), -1});
  }
  std::sort(ev.begin(), ev.end(), [](const Event& a, const Event& b) { return a.x < b.x; });
  CoverTree tree(ys);
  double area = 0.0;
  for (std::size_t i = 0; i < ev.size(); ++i) {
    if (i > 0) area += tree.covered() * (ev[i].x - ev[i - 1].x);
    tree.add(ev[i].lo, ev[i].hi, ev[i].delta);
  }
  return area;
}

double union_measure(const Aabb3& clip, std::span<const Aabb3> boxes) {
  std::vector<Aabb3> bs;
  std::vector<double> zs;
  for (const Aabb3& b : boxes) {
    Aabb3 c;
    c.min = b.min.cwiseMax(clip.min);
    c.max = b.max.cwiseMin(clip.max);
    if (!(c.min.x() < c.max.x() && c.min.y() < c.max.y() && c.min.z() < c.max.z())) continue;
    bs.push_back(c);
    zs.push_back(c.min.z());
    zs.push_back(c.max.z());
  }
  std::sort(zs.begin(), zs.end());
  zs.erase(std::unique(zs.begin(), zs.end()), zs.end());
  const Aabb2 clip2{clip.min.head<2>(), clip.max.head<2>()};
  double volume = 0.0;
  std::vector<Aabb2> slab;
  for (std::size_t k = 0; k + 1 < zs.size(); ++k) {
    slab.clear();
    for (const Aabb3& b : bs)
      if (b.min.z() <= zs[k] && zs[k + 1] <= b.max.z())
        slab.push_back({b.min.head<2>(), b.max.head<2>()});
    volume += union_measure(clip2, slab) * (zs[k + 1] - zs[k]);
  }
  return volume;
}

}  // namespace ripsnav
