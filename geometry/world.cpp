#include "geometry/world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"

namespace ripsnav {

WorldError::WorldError(WorldIssue issue_, std::size_t element_, std::size_t ring_,
                       const std::string& what)
    : std::invalid_argument(what), issue(issue_), element(element_), ring(ring_) {}

namespace {

template <int D>
bool finite_and_bounded(const Vec<D>& p) {
  for (int i = 0; i < D; ++i)
    if (!std::isfinite(p[i]) || std::abs(p[i]) > kMaxAbsWorldCoordinate) return false;
  return true;
}

template <int D>
void check_bounds(const Aabb<D>& b) {
  if (!finite_and_bounded<D>(b.min) || !finite_and_bounded<D>(b.max))
    throw WorldError(WorldIssue::BadBounds, 0, 0, "bounds must be finite and within 1e12");
  for (int i = 0; i < D; ++i)
    if (!(b.min[i] < b.max[i]))
      throw WorldError(WorldIssue::BadBounds, 0, 0, "bounds need min < max on every axis");
}

template <int D, class It>
Aabb<D> box_of(It first, It last) {
  Aabb<D> b;
  b.min = *first;
  b.max = *first;
  for (It it = first; it != last; ++it) {
    b.min = b.min.cwiseMin(*it);
    b.max = b.max.cwiseMax(*it);
  }
  return b;
}

template <int D>
Aabb<D> merge(const Aabb<D>& a, const Aabb<D>& b) {
  return {a.min.cwiseMin(b.min), a.max.cwiseMax(b.max)};
}

// Drops repeated consecutive vertices (cyclically), checks, and orients the ring: CCW when
// `ccw`, CW otherwise. The turn at the lexicographically lowest vertex is the ring's orientation.
void normalise_ring(std::vector<Vec2>& ring, bool ccw, std::size_t obstacle, std::size_t r) {
  for (const Vec2& v : ring)
    if (!finite_and_bounded<2>(v))
      throw WorldError(WorldIssue::NonFiniteVertex, obstacle, r,
                       "vertex is not finite or exceeds 1e12 in magnitude");
  ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
  while (ring.size() > 1 && ring.front() == ring.back()) ring.pop_back();
  if (ring.size() < 3)
    throw WorldError(WorldIssue::TooFewVertices, obstacle, r, "ring needs 3 distinct vertices");
  const auto lowest = std::min_element(ring.begin(), ring.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  const std::size_t i = static_cast<std::size_t>(lowest - ring.begin());
  const std::size_t n = ring.size();
  const Sign turn = orientation(ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]);
  if (turn == Sign::Zero)
    throw WorldError(WorldIssue::DegenerateRing, obstacle, r,
                     "ring orientation undecidable (collinear at its lowest vertex)");
  if ((turn == Sign::Positive) != ccw) std::reverse(ring.begin(), ring.end());
}

// Closed segment [a,b] contains p, exactly.
bool on_segment(const Vec2& a, const Vec2& b, const Vec2& p) {
  if (p.x() < std::min(a.x(), b.x()) || p.x() > std::max(a.x(), b.x())) return false;
  if (p.y() < std::min(a.y(), b.y()) || p.y() > std::max(a.y(), b.y())) return false;
  return orientation(a, b, p) == Sign::Zero;
}

// Half-open crossing rule for the ray from p towards +x. Sets `boundary` when p is on the ring.
bool ring_crossings_odd(const std::vector<Vec2>& ring, const Vec2& p, bool& boundary) {
  bool odd = false;
  const std::size_t n = ring.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = ring[i];
    const Vec2& b = ring[(i + 1) % n];
    if (p.x() > std::max(a.x(), b.x())) continue;  // edge entirely left of p
    if (on_segment(a, b, p)) {
      boundary = true;
      return false;
    }
    if ((a.y() > p.y()) == (b.y() > p.y())) continue;
    const Sign o = orientation(a, b, p);
    // Upward edge crosses the ray iff p is left of it; downward iff p is right of it.
    if ((b.y() > a.y()) ? (o == Sign::Positive) : (o == Sign::Negative)) odd = !odd;
  }
  return odd;
}

constexpr int kMaxCellsPerAxis = 2048;
constexpr double kMaxCells = 4194304.0;  // 2^22

}  // namespace

// ---------------------------------------------------------------------------------------------
// UniformGrid

template <int D>
UniformGrid<D>::UniformGrid(const Aabb<D>& box, std::span<const Aabb<D>> items,
                            double target_per_cell)
    : box_(box) {
  RIPSNAV_ASSERT(items.size() < std::numeric_limits<std::uint32_t>::max(), "too many grid items");
  const double want =
      std::clamp(static_cast<double>(items.size()) / target_per_cell, 1.0, kMaxCells);
  const Vec<D> ext = box.max - box.min;
  double volume = 1.0;
  int positive = 0;
  for (int i = 0; i < D; ++i)
    if (ext[i] > 0) volume *= ext[i], ++positive;
  const double cell = positive > 0 ? std::pow(volume / want, 1.0 / positive) : 1.0;
  std::size_t total = 1;
  for (int i = 0; i < D; ++i) {
    n_[i] = 1;
    if (ext[i] > 0 && cell > 0) {
      const double k = std::ceil(ext[i] / cell);
      n_[i] = static_cast<int>(std::clamp(k, 1.0, static_cast<double>(kMaxCellsPerAxis)));
    }
    inv_size_[i] = ext[i] > 0 ? n_[i] / ext[i] : 0.0;
    total *= static_cast<std::size_t>(n_[i]);
  }
  // Counting pass, then fill pass (CSR layout).
  std::vector<std::uint32_t> count(total + 1, 0);
  auto for_cells = [&](const Aabb<D>& b, auto&& fn) {
    std::array<int, D> lo, hi, c;
    for (int i = 0; i < D; ++i) lo[i] = cell_of(i, b.min[i]), hi[i] = cell_of(i, b.max[i]);
    c = lo;
    while (true) {
      std::size_t idx = 0;
      for (int i = D - 1; i >= 0; --i) idx = idx * static_cast<std::size_t>(n_[i]) + c[i];
      fn(idx);
      int i = 0;
      while (i < D && c[i] == hi[i]) c[i] = lo[i], ++i;
      if (i == D) break;
      ++c[i];
    }
  };
  for (const Aabb<D>& b : items) for_cells(b, [&](std::size_t idx) { ++count[idx + 1]; });
  std::partial_sum(count.begin(), count.end(), count.begin());
  offsets_ = count;
  ids_.resize(offsets_.back());
  for (std::uint32_t id = 0; id < items.size(); ++id)
    for_cells(items[id], [&](std::size_t idx) { ids_[count[idx]++] = id; });
}

template <int D>
int UniformGrid<D>::cell_of(int axis, double x) const {
  const double t = (x - box_.min[axis]) * inv_size_[axis];
  if (!(t > 0)) return 0;
  if (t >= n_[axis]) return n_[axis] - 1;
  return static_cast<int>(t);
}

template <int D>
void UniformGrid<D>::query(const Aabb<D>& box, std::vector<std::uint32_t>& out) const {
  out.clear();
  query_unsorted(box, out);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

template <int D>
void UniformGrid<D>::query_unsorted(const Aabb<D>& box, std::vector<std::uint32_t>& out) const {
  if (offsets_.empty()) return;
  std::array<int, D> lo, hi, c;
  for (int i = 0; i < D; ++i) lo[i] = cell_of(i, box.min[i]), hi[i] = cell_of(i, box.max[i]);
  c = lo;
  while (true) {
    std::size_t idx = 0;
    for (int i = D - 1; i >= 0; --i) idx = idx * static_cast<std::size_t>(n_[i]) + c[i];
    out.insert(out.end(), ids_.begin() + offsets_[idx], ids_.begin() + offsets_[idx + 1]);
    int i = 0;
    while (i < D && c[i] == hi[i]) c[i] = lo[i], ++i;
    if (i == D) break;
    ++c[i];
  }
}

template <int D>
void UniformGrid<D>::query(const Vec<D>& p, std::vector<std::uint32_t>& out) const {
  query(Aabb<D>{p, p}, out);
}

template class UniformGrid<2>;
template class UniformGrid<3>;

// ---------------------------------------------------------------------------------------------
// World2

World2 World2::create(const Aabb2& bounds, std::vector<Polygon> obstacles, std::string source,
                      std::optional<double> occupied_fraction) {
  check_bounds<2>(bounds);
  if (obstacles.size() >= std::numeric_limits<std::uint32_t>::max())
    throw WorldError(WorldIssue::TooLarge, 0, 0, "too many obstacles");
  World2 w;
  w.bounds_ = bounds;
  w.source_ = std::move(source);
  w.occupied_fraction_ = occupied_fraction;
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    Polygon& poly = obstacles[k];
    normalise_ring(poly.outer, true, k, 0);
    for (std::size_t h = 0; h < poly.holes.size(); ++h)
      normalise_ring(poly.holes[h], false, k, h + 1);
  }
  w.obstacles_ = std::move(obstacles);

  std::vector<Aabb2> segment_boxes;
  Aabb2 all = bounds;
  for (std::size_t k = 0; k < w.obstacles_.size(); ++k) {
    const Polygon& poly = w.obstacles_[k];
    w.obstacle_boxes_.push_back(box_of<2>(poly.outer.begin(), poly.outer.end()));
    all = merge(all, w.obstacle_boxes_.back());
    for (std::size_t r = 0; r <= poly.holes.size(); ++r) {
      const auto& ring = r == 0 ? poly.outer : poly.holes[r - 1];
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const Vec2& a = ring[i];
        const Vec2& b = ring[(i + 1) % ring.size()];
        w.segments_.push_back({a, b, static_cast<std::uint32_t>(k), static_cast<std::uint32_t>(r),
                               static_cast<std::uint32_t>(i)});
        segment_boxes.push_back({a.cwiseMin(b), a.cwiseMax(b)});
      }
    }
    if (w.segments_.size() >= std::numeric_limits<std::uint32_t>::max())
      throw WorldError(WorldIssue::TooLarge, k, 0, "too many obstacle edges");
  }
  w.segment_grid_ = UniformGrid<2>(all, segment_boxes);
  w.obstacle_grid_ = UniformGrid<2>(all, w.obstacle_boxes_);
  return w;
}

std::array<std::array<Vec2, 2>, 4> World2::bounds_segments() const {
  const Vec2 a = bounds_.min, c = bounds_.max;
  const Vec2 b(c.x(), a.y()), d(a.x(), c.y());
  return {{{a, b}, {b, c}, {c, d}, {d, a}}};
}

PointLocation locate_in_polygon(const Polygon& poly, const Vec2& p) {
  bool boundary = false;
  bool odd = ring_crossings_odd(poly.outer, p, boundary);
  for (const auto& hole : poly.holes) {
    if (boundary) break;
    odd ^= ring_crossings_odd(hole, p, boundary);
  }
  if (boundary) return PointLocation::Boundary;
  return odd ? PointLocation::Inside : PointLocation::Outside;
}

PointLocation World2::locate(const Vec2& p) const {
  thread_local std::vector<std::uint32_t> ids;  // reused: locate() is called in hot loops
  obstacle_grid_.query(p, ids);
  bool boundary = false;
  for (std::uint32_t k : ids) {
    if (!obstacle_boxes_[k].contains(p)) continue;
    const PointLocation loc = locate_in_polygon(obstacles_[k], p);
    if (loc == PointLocation::Inside) return loc;
    boundary |= loc == PointLocation::Boundary;
  }
  return boundary ? PointLocation::Boundary : PointLocation::Outside;
}

void World2::segments_near(const Aabb2& box, std::vector<std::uint32_t>& out) const {
  segment_grid_.query(box, out);
}

void World2::obstacles_near(const Aabb2& box, std::vector<std::uint32_t>& out) const {
  obstacle_grid_.query(box, out);
}

// ---------------------------------------------------------------------------------------------
// World3

bool is_degenerate(const Triangle3& t) {
  return !affinely_independent<3>(std::span<const Vec3>(t.data(), 3));
}

namespace {

// Closed 2D triangle test after dropping coordinate `drop` (the projection must be regular).
bool in_projected_triangle(const Triangle3& t, const Vec3& p, int drop) {
  auto pr = [drop](const Vec3& v) {
    return drop == 0 ? Vec2(v.y(), v.z()) : drop == 1 ? Vec2(v.z(), v.x()) : Vec2(v.x(), v.y());
  };
  const Vec2 a = pr(t[0]), b = pr(t[1]), c = pr(t[2]), q = pr(p);
  const Sign s1 = orientation(a, b, q), s2 = orientation(b, c, q), s3 = orientation(c, a, q);
  const bool has_pos = s1 == Sign::Positive || s2 == Sign::Positive || s3 == Sign::Positive;
  const bool has_neg = s1 == Sign::Negative || s2 == Sign::Negative || s3 == Sign::Negative;
  return !(has_pos && has_neg);
}

bool on_segment3(const Vec3& a, const Vec3& b, const Vec3& p) {
  if (!Aabb3{a.cwiseMin(b), a.cwiseMax(b)}.contains(p)) return false;
  if (p == a || p == b) return true;
  const std::array<Vec3, 3> pts{a, b, p};
  return !affinely_independent<3>(std::span<const Vec3>(pts.data(), 3));
}

}  // namespace

bool on_triangle(const Triangle3& t, const Vec3& p) {
  if (orientation(t[0], t[1], t[2], p) != Sign::Zero) return false;
  for (int drop = 0; drop < 3; ++drop) {
    auto pr = [drop](const Vec3& v) {
      return drop == 0 ? Vec2(v.y(), v.z()) : drop == 1 ? Vec2(v.z(), v.x()) : Vec2(v.x(), v.y());
    };
    if (orientation(pr(t[0]), pr(t[1]), pr(t[2])) != Sign::Zero)
      return in_projected_triangle(t, p, drop);
  }
  // Collinear triangle: the union of its three edges.
  return on_segment3(t[0], t[1], p) || on_segment3(t[1], t[2], p) || on_segment3(t[2], t[0], p);
}

namespace {

struct Dsu {
  std::vector<std::uint32_t> parent;
  explicit Dsu(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Vertex ids: equal coordinates share an id, numbered in coordinate order. The keys are sorted
// by value (not as indices into the soup) to keep the sort in cache.
std::vector<std::uint32_t> vertex_ids(const std::vector<Triangle3>& tris) {
  const std::size_t n = tris.size() * 3;
  if (n == 0) return {};
  struct Key {
    double x, y, z;
    std::uint32_t i;
  };
  std::vector<Key> keys(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& v = tris[i / 3][i % 3];
    keys[i] = {v.x(), v.y(), v.z(), static_cast<std::uint32_t>(i)};
  }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    if (a.x != b.x) return a.x < b.x;
    if (a.y != b.y) return a.y < b.y;
    if (a.z != b.z) return a.z < b.z;
    return a.i < b.i;
  });
  std::vector<std::uint32_t> id(n);
  std::uint32_t next = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0 && (keys[k].x != keys[k - 1].x || keys[k].y != keys[k - 1].y ||
                  keys[k].z != keys[k - 1].z))
      ++next;
    id[keys[k].i] = next;
  }
  return id;
}

}  // namespace

World3 World3::create(const Aabb3& bounds, std::vector<Triangle3> triangles, std::string source) {
  check_bounds<3>(bounds);
  if (triangles.size() >= std::numeric_limits<std::uint32_t>::max() / 3)
    throw WorldError(WorldIssue::TooLarge, 0, 0, "too many triangles");
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    for (const Vec3& v : triangles[i])
      if (!finite_and_bounded<3>(v))
        throw WorldError(WorldIssue::NonFiniteVertex, i, 0,
                         "vertex is not finite or exceeds 1e12 in magnitude");
    if (is_degenerate(triangles[i]))
      throw WorldError(WorldIssue::DegenerateTriangle, i, 0, "triangle has zero area");
  }
  const std::size_t n = triangles.size();
  std::vector<std::uint32_t> vid = vertex_ids(triangles);

  // Components by shared vertices, numbered by their first triangle.
  Dsu dsu(n * 3);
  for (std::size_t t = 0; t < n; ++t) {
    dsu.unite(vid[3 * t], vid[3 * t + 1]);
    dsu.unite(vid[3 * t], vid[3 * t + 2]);
  }
  std::vector<std::uint32_t> comp_of_root(n * 3, std::numeric_limits<std::uint32_t>::max());
  std::vector<std::uint32_t> comp(n);
  std::uint32_t ncomp = 0;
  for (std::size_t t = 0; t < n; ++t) {
    std::uint32_t& c = comp_of_root[dsu.find(vid[3 * t])];
    if (c == std::numeric_limits<std::uint32_t>::max()) c = ncomp++;
    comp[t] = c;
  }
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return comp[a] < comp[b]; });

  World3 w;
  w.bounds_ = bounds;
  w.source_ = std::move(source);
  w.triangles_.reserve(n);
  for (std::uint32_t t : order) w.triangles_.push_back(triangles[t]);
  w.components_.resize(ncomp);
  for (std::size_t k = 0; k < n; ++k) {
    MeshComponent& c = w.components_[comp[order[k]]];
    const Triangle3& tri = w.triangles_[k];
    const Aabb3 tb = box_of<3>(tri.begin(), tri.end());
    if (c.count == 0) c.first = static_cast<std::uint32_t>(k), c.box = tb;
    c.box = merge(c.box, tb);
    ++c.count;
    w.triangle_boxes_.push_back(tb);
  }

  // Edge multiplicities: (low id, high id, component).
  std::vector<std::array<std::uint32_t, 3>> edges;
  edges.reserve(3 * n);
  for (std::size_t t = 0; t < n; ++t)
    for (int e = 0; e < 3; ++e) {
      std::uint32_t a = vid[3 * t + e], b = vid[3 * t + (e + 1) % 3];
      if (a > b) std::swap(a, b);
      edges.push_back({a, b, comp[t]});
    }
  std::sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j][0] == edges[i][0] && edges[j][1] == edges[i][1]) ++j;
    MeshComponent& c = w.components_[edges[i][2]];
    if (j - i == 1) ++c.boundary_edges;
    if (j - i > 2) ++c.nonmanifold_edges;
    i = j;
  }
  for (MeshComponent& c : w.components_)
    c.closed = c.boundary_edges == 0 && c.nonmanifold_edges == 0;

  Aabb3 all = bounds;
  for (const MeshComponent& c : w.components_) all = merge(all, c.box);
  w.triangle_grid_ = UniformGrid<3>(all, w.triangle_boxes_);
  w.build_solid_index();
  return w;
}

bool World3::all_closed() const {
  return std::all_of(components_.begin(), components_.end(),
                     [](const MeshComponent& c) { return c.closed; });
}

void World3::triangles_near(const Aabb3& box, std::vector<std::uint32_t>& out) const {
  triangle_grid_.query(box, out);
}

}  // namespace ripsnav
