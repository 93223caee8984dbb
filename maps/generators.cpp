#include "maps/generators.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <sstream>

#include "geometry/assert.hpp"
#include "geometry/rng.hpp"
#include "maps/free_space.hpp"
#include "maps/generators_grid.hpp"

namespace ripsnav {
namespace {

constexpr double kS2 = kMaxGeneratorScale2, kS3 = kMaxGeneratorScale3;
// rooms / maze: nominal fractions at the defaults and scale 1 (not controlled).
constexpr BuiltinInfo kBuiltins[] = {
    {"thesis-free", 2, 0.0, false, true, kS2},
    {"thesis-sparse", 2, 0.10, false, true, kS2},
    {"thesis-dense", 2, 0.30, true, true, kS2},
    {"rooms", 2, 0.035, false, false, kMaxGridScale},
    {"maze", 2, 0.215, false, false, kMaxGridScale},
    {"3d-free", 3, 0.0, false, true, kS3},
    {"3d-sparse", 3, 0.10, false, true, kS3},
    {"3d-window", 3, 0.04, true, false, kS3},
    {"3d-dense", 3, 0.30, true, true, kS3},
};

constexpr double kFractionTolerance = 0.02;  // accepted |fraction - target|
constexpr double kFillTolerance = 0.0025;    // the fill loop ends within half of this
constexpr double kRobotRadius = 1.0;
constexpr double kCommRadius = 10.0;
constexpr int kCorridorWidth = 5;
constexpr int kCorridorLength = 6;  // = wall thickness
constexpr int kCorridorKeepout = 10;
constexpr int kWindowSide = 6;
constexpr int kSlabThickness = 4;
constexpr int kWindowKeepout = 6;

// Closed integer box [lo, hi] (unit cells lo..hi-1 on each axis).
template <int D>
struct IBox {
  std::array<int, D> lo{}, hi{};
};

template <int D>
Aabb<D> to_aabb(const IBox<D>& b) {
  Aabb<D> a;
  for (int k = 0; k < D; ++k) {
    a.min[k] = b.lo[k];
    a.max[k] = b.hi[k];
  }
  return a;
}

// Open interiors intersect.
template <int D>
bool interiors_meet(const IBox<D>& a, const IBox<D>& b) {
  for (int k = 0; k < D; ++k)
    if (!(a.lo[k] < b.hi[k] && b.lo[k] < a.hi[k])) return false;
  return true;
}

// The closed box meets the closed ball.
template <int D>
bool meets_ball(const IBox<D>& b, const Vec<D>& c, double radius) {
  double d2 = 0.0;
  for (int k = 0; k < D; ++k) {
    const double t = std::clamp(c[k], double(b.lo[k]), double(b.hi[k])) - c[k];
    d2 += t * t;
  }
  return d2 <= radius * radius;
}

// Unit cells of the integer bounds: counts exactly how much of the bounds a union covers.
template <int D>
class Occupancy {
 public:
  explicit Occupancy(const IBox<D>& bounds) : b_(bounds) {
    std::size_t n = 1;
    for (int k = 0; k < D; ++k) n *= static_cast<std::size_t>(b_.hi[k] - b_.lo[k]);
    cells_.assign(n, 0);
  }
  std::int64_t total() const { return static_cast<std::int64_t>(cells_.size()); }
  std::int64_t filled() const { return filled_; }
  std::int64_t count_new(const IBox<D>& box) const {
    std::int64_t n = 0;
    visit(box, [&](std::size_t i) { n += cells_[i] == 0; });
    return n;
  }
  void add(const IBox<D>& box) {
    visit(box, [&](std::size_t i) {
      filled_ += cells_[i] == 0;
      cells_[i] = 1;
    });
  }

 private:
  template <class F>
  void visit(const IBox<D>& box, F&& f) const {
    std::array<int, D> lo{}, hi{};
    for (int k = 0; k < D; ++k) {
      lo[k] = std::max(box.lo[k], b_.lo[k]) - b_.lo[k];
      hi[k] = std::min(box.hi[k], b_.hi[k]) - b_.lo[k];
      if (lo[k] >= hi[k]) return;
    }
    const int nx = b_.hi[0] - b_.lo[0];
    const int ny = b_.hi[1] - b_.lo[1];
    const int zlo = D == 3 ? lo[D - 1] : 0;
    const int zhi = D == 3 ? hi[D - 1] : 1;
    for (int z = zlo; z < zhi; ++z)
      for (int y = lo[1]; y < hi[1]; ++y)
        for (int x = lo[0]; x < hi[0]; ++x) f((std::size_t(z) * ny + y) * nx + x);
  }
  IBox<D> b_;
  std::vector<std::uint8_t> cells_;
  std::int64_t filled_ = 0;
};

template <int D>
struct Layout {
  IBox<D> bounds;
  Vec<D> start = Vec<D>::Zero();
  Vec<D> goal = Vec<D>::Zero();
  double start_clear = 0.0;
  double goal_clear = 0.0;
};

int iround(double x) { return static_cast<int>(std::lround(x)); }

Layout<2> layout2(double s) {
  Layout<2> L;
  L.bounds.lo = {iround(-30 * s), iround(-30 * s)};
  L.bounds.hi = {iround(180 * s), iround(280 * s)};
  L.goal = Vec2(150 * s, 250 * s);
  L.start_clear = 20 * s;
  L.goal_clear = 10 * s;
  return L;
}

Layout<3> layout3(double s) {
  Layout<3> L;
  L.bounds.lo = {iround(-20 * s), iround(-20 * s), iround(-20 * s)};
  L.bounds.hi = {iround(80 * s), iround(80 * s), iround(80 * s)};
  L.goal = Vec3(60 * s, 60 * s, 60 * s);
  L.start_clear = 15 * s;
  L.goal_clear = 10 * s;
  return L;
}

// Uniform integer in [lo, hi].
int uniform_int(Rng& rng, int lo, int hi) {
  RIPSNAV_ASSERT(lo <= hi, "empty integer range");
  return lo + static_cast<int>(rng.below(static_cast<std::uint64_t>(hi - lo) + 1));
}

using Vertex3 = std::array<int, 3>;

template <int D>
struct FillSpec {
  int side_min = 4;
  int side_max = 16;
  double target = 0.1;
  std::vector<IBox<D>> keepouts;
};

// Adds random boxes (inside the bounds, clear of the start/goal balls and keepouts) until the
// occupancy is within kFillTolerance/2 of the target; a box that would overshoot is skipped.
// In 3D `vertices` holds every mesh vertex so far: World3 merges bit-identical vertices, and a
// corner shared by two boxes would fuse them into one non-manifold (open) component.
template <int D>
void fill_random(Rng& rng, const Layout<D>& L, const FillSpec<D>& spec, Occupancy<D>& occ,
                 std::vector<IBox<D>>& boxes, std::set<Vertex3>* vertices) {
  const double total = double(occ.total());
  const double goal_cells = spec.target * total;
  const double tol = kFillTolerance * total;
  const double mean_side = 0.5 * (spec.side_min + spec.side_max);
  const double expected = goal_cells / std::pow(mean_side, D) + 1.0;
  const std::int64_t max_draws = 10000 + static_cast<std::int64_t>(400 * expected);
  for (std::int64_t draw = 0; draw < max_draws && occ.filled() < goal_cells - tol / 2; ++draw) {
    IBox<D> b;
    for (int k = 0; k < D; ++k) {
      const int side = uniform_int(rng, spec.side_min, spec.side_max);
      b.lo[k] = uniform_int(rng, L.bounds.lo[k], L.bounds.hi[k] - side);
      b.hi[k] = b.lo[k] + side;
    }
    if (meets_ball<D>(b, L.start, L.start_clear) || meets_ball<D>(b, L.goal, L.goal_clear))
      continue;
    bool blocked = false;
    for (const auto& k : spec.keepouts) blocked = blocked || interiors_meet<D>(b, k);
    if (blocked) continue;
    if (occ.filled() + occ.count_new(b) > goal_cells + tol / 2) continue;
    if constexpr (D == 3) {
      std::array<Vertex3, 8> corners;
      for (int c = 0; c < 8; ++c)
        corners[c] = {c & 1 ? b.hi[0] : b.lo[0], c & 2 ? b.hi[1] : b.lo[1],
                      c & 4 ? b.hi[2] : b.lo[2]};
      bool shared = false;
      for (const auto& v : corners) shared = shared || vertices->count(v) > 0;
      if (shared) continue;
      vertices->insert(corners.begin(), corners.end());
    }
    occ.add(b);
    boxes.push_back(b);
  }
}

// ---- 2D ----

Polygon rect_polygon(const IBox<2>& b) {
  Polygon p;
  p.outer = {Vec2(b.lo[0], b.lo[1]), Vec2(b.hi[0], b.lo[1]), Vec2(b.hi[0], b.hi[1]),
             Vec2(b.lo[0], b.hi[1])};
  return p;
}

std::string source_name(const GeneratorDef& def) {
  std::ostringstream os;
  os << "builtin:" << def.name << " seed=" << def.seed << " scale=" << def.scale;
  return os.str();
}

struct Attempt2 {
  std::vector<IBox<2>> boxes;
  std::int64_t filled = 0;
  std::int64_t total = 0;
};

// The wall across the way, its corridors, their keepouts and the bar near the goal.
void dense_fixed_2d(Rng& rng, const Layout<2>& L, double s, std::vector<IBox<2>>& fixed,
                    std::vector<IBox<2>>& keepouts) {
  const int wy0 = iround(125 * s) - kCorridorLength / 2;
  const int wy1 = wy0 + kCorridorLength;
  const int x0 = L.bounds.lo[0];
  const int width = L.bounds.hi[0] - x0;
  const int corridors = std::max(1, iround(s));
  int wall_from = x0 - 1;  // the wall reaches past the bounds: no way around it
  for (int c = 0; c < corridors; ++c) {
    const int span_lo = x0 + c * width / corridors;
    const int span_hi = x0 + (c + 1) * width / corridors;
    const int cx = uniform_int(rng, span_lo + 15, span_hi - 15 - kCorridorWidth);
    fixed.push_back({{wall_from, wy0}, {cx, wy1}});
    keepouts.push_back({{cx - kCorridorKeepout / 2, wy0 - kCorridorKeepout},
                        {cx + kCorridorWidth + kCorridorKeepout / 2, wy1 + kCorridorKeepout}});
    wall_from = cx + kCorridorWidth;
  }
  fixed.push_back({{wall_from, wy0}, {L.bounds.hi[0] + 1, wy1}});
  // A 16x4 bar just outside the goal clear disk, between the approach and the goal.
  const int top = static_cast<int>(std::floor(L.goal.y() - L.goal_clear - 2.0));
  const int cx = iround(L.goal.x()) + uniform_int(rng, -4, 4);
  fixed.push_back({{cx - 8, top - 4}, {cx + 8, top}});
}

Attempt2 attempt2(const BuiltinInfo& info, const Layout<2>& L, double s, Rng& rng) {
  Attempt2 a;
  Occupancy<2> occ(L.bounds);
  FillSpec<2> spec;
  spec.target = info.target_fraction;
  if (info.name == "thesis-dense") {
    dense_fixed_2d(rng, L, s, a.boxes, spec.keepouts);
    for (const auto& b : a.boxes) occ.add(b);
    spec.side_max = 20;
  }
  if (info.target_fraction > 0.0) fill_random<2>(rng, L, spec, occ, a.boxes, nullptr);
  a.filled = occ.filled();
  a.total = occ.total();
  return a;
}

// ---- 3D ----

using Tri = Triangle3;

Vec3 v3(int x, int y, int z) { return Vec3(x, y, z); }

// Triangles of the quad a,b,c,d (CCW seen from outside).
void quad(std::vector<Tri>& out, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  out.push_back({a, b, c});
  out.push_back({a, c, d});
}

// Prism side walls over a CCW ring (outward when `outer`, into the ring when not).
void ring_sides(std::vector<Tri>& out, const std::array<std::array<int, 2>, 4>& ring, int z0,
                int z1, bool outer) {
  for (int k = 0; k < 4; ++k) {
    const auto& p = ring[k];
    const auto& q = ring[(k + 1) % 4];
    const Vec3 a = v3(p[0], p[1], z0), b = v3(q[0], q[1], z0), c = v3(q[0], q[1], z1),
               d = v3(p[0], p[1], z1);
    if (outer) {
      quad(out, a, b, c, d);
    } else {
      quad(out, a, d, c, b);
    }
  }
}

// Closed box, 12 triangles, outward orientation.
void box_mesh(std::vector<Tri>& out, const IBox<3>& b) {
  const std::array<std::array<int, 2>, 4> ring = {
      {{b.lo[0], b.lo[1]}, {b.hi[0], b.lo[1]}, {b.hi[0], b.hi[1]}, {b.lo[0], b.hi[1]}}};
  auto at = [&](int k, int z) { return v3(ring[k][0], ring[k][1], z); };
  quad(out, at(0, b.hi[2]), at(1, b.hi[2]), at(2, b.hi[2]), at(3, b.hi[2]));  // top, +z
  quad(out, at(0, b.lo[2]), at(3, b.lo[2]), at(2, b.lo[2]), at(1, b.lo[2]));  // bottom, -z
  ring_sides(out, ring, b.lo[2], b.hi[2], true);
}

// A slab with one rectangular opening as a single closed genus-1 mesh (32 triangles): the
// region between the outer ring O and the opening ring I on both faces, and both ring walls.
struct Slab {
  std::array<int, 2> outer_lo, outer_hi, hole_lo, hole_hi;
  int z0 = 0, z1 = 0;
};

void slab_mesh(std::vector<Tri>& out, const Slab& s) {
  const std::array<std::array<int, 2>, 4> O = {{{s.outer_lo[0], s.outer_lo[1]},
                                                {s.outer_hi[0], s.outer_lo[1]},
                                                {s.outer_hi[0], s.outer_hi[1]},
                                                {s.outer_lo[0], s.outer_hi[1]}}};
  const std::array<std::array<int, 2>, 4> I = {{{s.hole_lo[0], s.hole_lo[1]},
                                                {s.hole_hi[0], s.hole_lo[1]},
                                                {s.hole_hi[0], s.hole_hi[1]},
                                                {s.hole_lo[0], s.hole_hi[1]}}};
  for (int k = 0; k < 4; ++k) {
    const int n = (k + 1) % 4;
    auto o = [&](int i, int z) { return v3(O[i][0], O[i][1], z); };
    auto h = [&](int i, int z) { return v3(I[i][0], I[i][1], z); };
    quad(out, o(k, s.z1), o(n, s.z1), h(n, s.z1), h(k, s.z1));  // top face, +z
    quad(out, o(k, s.z0), h(k, s.z0), h(n, s.z0), o(n, s.z0));  // bottom face, -z
  }
  ring_sides(out, O, s.z0, s.z1, true);
  ring_sides(out, I, s.z0, s.z1, false);
}

std::vector<IBox<3>> slab_boxes(const Slab& s) {
  const int X0 = s.outer_lo[0], Y0 = s.outer_lo[1], X1 = s.outer_hi[0], Y1 = s.outer_hi[1];
  const int a0 = s.hole_lo[0], b0 = s.hole_lo[1], a1 = s.hole_hi[0], b1 = s.hole_hi[1];
  return {{{X0, Y0, s.z0}, {a0, Y1, s.z1}},
          {{a1, Y0, s.z0}, {X1, Y1, s.z1}},
          {{a0, Y0, s.z0}, {a1, b0, s.z1}},
          {{a0, b1, s.z0}, {a1, Y1, s.z1}}};
}

Slab window_slab(Rng& rng, const Layout<3>& L, double s) {
  Slab w;
  w.z0 = iround(30 * s) - kSlabThickness / 2;
  w.z1 = w.z0 + kSlabThickness;
  for (int k = 0; k < 2; ++k) {
    w.outer_lo[k] = L.bounds.lo[k] - 1;  // past the bounds: no way around the slab
    w.outer_hi[k] = L.bounds.hi[k] + 1;
    w.hole_lo[k] = uniform_int(rng, L.bounds.lo[k] + 15, L.bounds.hi[k] - 15 - kWindowSide);
    w.hole_hi[k] = w.hole_lo[k] + kWindowSide;
  }
  return w;
}

struct Attempt3 {
  std::vector<IBox<3>> boxes;  // union of the obstacles (slab as 4 boxes)
  std::vector<Tri> triangles;
  std::int64_t filled = 0;
  std::int64_t total = 0;
};

Attempt3 attempt3(const BuiltinInfo& info, const Layout<3>& L, double s, Rng& rng) {
  Attempt3 a;
  Occupancy<3> occ(L.bounds);
  FillSpec<3> spec;
  spec.side_min = 3;
  spec.side_max = 10;
  spec.target = info.target_fraction;
  std::set<Vertex3> vertices;
  if (info.narrow_passage) {
    const Slab w = window_slab(rng, L, s);
    slab_mesh(a.triangles, w);
    for (const auto& b : slab_boxes(w)) {
      occ.add(b);
      a.boxes.push_back(b);
      for (int c = 0; c < 8; ++c)
        vertices.insert(
            {c & 1 ? b.hi[0] : b.lo[0], c & 2 ? b.hi[1] : b.lo[1], c & 4 ? b.hi[2] : b.lo[2]});
    }
    spec.keepouts.push_back(
        {{w.hole_lo[0] - kWindowKeepout, w.hole_lo[1] - kWindowKeepout, w.z0 - 10},
         {w.hole_hi[0] + kWindowKeepout, w.hole_hi[1] + kWindowKeepout, w.z1 + 10}});
  }
  const std::size_t first_random = a.boxes.size();
  if (info.controlled_fraction && info.target_fraction > 0.0)
    fill_random<3>(rng, L, spec, occ, a.boxes, &vertices);
  for (std::size_t i = first_random; i < a.boxes.size(); ++i) box_mesh(a.triangles, a.boxes[i]);
  a.filled = occ.filled();
  a.total = occ.total();
  return a;
}

// ---- checks ----

FreeSpaceDef check_grid(int dim) {
  FreeSpaceDef def;
  def.cell = dim == 2 ? 0.25 : 0.5;
  def.max_cells = dim == 2 ? std::size_t{1} << 25 : std::size_t{1} << 26;
  return def;
}

template <int D>
bool passes(const BuiltinInfo& info, const ClearanceGrid<D>& grid, const Layout<D>& L,
            double fraction) {
  if (info.controlled_fraction && std::abs(fraction - info.target_fraction) > kFractionTolerance)
    return false;
  if (grid.surely_connected(L.start, L.goal, kRobotRadius) != Reach::Connected) return false;
  if (info.narrow_passage &&
      grid.possibly_connected(L.start, L.goal, 4 * kRobotRadius) != Reach::Disconnected)
    return false;
  return true;
}

const BuiltinInfo& lookup(const GeneratorDef& def, int dim) {
  const BuiltinInfo* info = nullptr;
  for (const auto& b : kBuiltins)
    if (b.name == def.name) info = &b;
  if (info == nullptr || (dim != 0 && info->dim != dim)) {
    std::ostringstream msg;
    msg << "unknown built-in ";
    if (dim != 0) msg << dim << "D ";
    msg << "map '" << def.name << "'; expected one of:";
    for (const auto& b : kBuiltins)
      if (dim == 0 || b.dim == dim) msg << " " << b.name;
    throw GeneratorError(GeneratorIssue::UnknownName, msg.str());
  }
  const double max_scale = info->max_scale;
  if (!(def.scale >= kMinGeneratorScale && def.scale <= max_scale)) {
    std::ostringstream os;
    os << "scale of '" << def.name << "' must be in [" << kMinGeneratorScale << ", " << max_scale
       << "], got " << def.scale;
    throw GeneratorError(GeneratorIssue::BadScale, os.str());
  }
  return *info;
}

[[noreturn]] void fail_checks(const GeneratorDef& def) {
  throw GeneratorError(GeneratorIssue::ChecksFailed, "no map passed the checks in " +
                                                         std::to_string(kMaxGeneratorAttempts) +
                                                         " attempts for " + source_name(def));
}

}  // namespace

std::span<const BuiltinInfo> builtin_maps() { return kBuiltins; }

std::optional<BuiltinInfo> find_builtin(std::string_view name) {
  for (const auto& b : kBuiltins)
    if (b.name == name) return b;
  return std::nullopt;
}

BuiltinFrame builtin_frame(const BuiltinInfo& info, double scale) {
  if (is_grid_map(info.name)) {
    GeneratorDef def;
    def.name = std::string(info.name);
    def.scale = scale;
    return grid_frame(def);
  }
  BuiltinFrame f;
  f.R = kCommRadius;
  f.r = kRobotRadius;
  if (info.dim == 2) {
    const Layout<2> L = layout2(scale);
    f.start = {L.start.x(), L.start.y()};
    f.goal = {L.goal.x(), L.goal.y()};
    f.start_clear = L.start_clear;
  } else {
    const Layout<3> L = layout3(scale);
    f.start = {L.start.x(), L.start.y(), L.start.z()};
    f.goal = {L.goal.x(), L.goal.y(), L.goal.z()};
    f.start_clear = L.start_clear;
  }
  return f;
}

BuiltinFrame builtin_frame(const GeneratorDef& def) {
  if (is_grid_map(def.name)) return grid_frame(def);
  return builtin_frame(lookup(def, 0), def.scale);
}

Generated<2> generate2(const GeneratorDef& def) {
  const BuiltinInfo& info = lookup(def, 2);
  if (is_grid_map(info.name)) return generate_grid(def);
  const Layout<2> L = layout2(def.scale);
  const Aabb2 bounds = to_aabb(L.bounds);
  const double area = (bounds.max - bounds.min).prod();
  for (int k = 0; k < kMaxGeneratorAttempts; ++k) {
    Rng rng(Rng::mix(def.seed, static_cast<std::uint64_t>(k)));
    Attempt2 a = attempt2(info, L, def.scale, rng);
    std::vector<Aabb2> boxes;
    std::vector<Polygon> polys;
    for (const auto& b : a.boxes) {
      boxes.push_back(to_aabb(b));
      polys.push_back(rect_polygon(b));
    }
    const double covered = union_measure(bounds, boxes);
    RIPSNAV_ASSERT(covered == double(a.filled), "union area disagrees with the cell count");
    const double fraction = covered / area;
    World2 world = World2::create(bounds, std::move(polys), source_name(def), fraction);
    const auto grid = ClearanceGrid2::from_world(world, check_grid(2));
    if (!passes<2>(info, grid, L, fraction)) continue;
    return Generated<2>{std::move(world), L.start,      L.goal,   kCommRadius,      kRobotRadius,
                        L.start_clear,    L.goal_clear, fraction, std::move(boxes), k + 1};
  }
  fail_checks(def);
}

Generated<3> generate3(const GeneratorDef& def) {
  const BuiltinInfo& info = lookup(def, 3);
  const Layout<3> L = layout3(def.scale);
  const Aabb3 bounds = to_aabb(L.bounds);
  const double volume = (bounds.max - bounds.min).prod();
  for (int k = 0; k < kMaxGeneratorAttempts; ++k) {
    Rng rng(Rng::mix(def.seed, static_cast<std::uint64_t>(k)));
    Attempt3 a = attempt3(info, L, def.scale, rng);
    std::vector<Aabb3> boxes;
    for (const auto& b : a.boxes) boxes.push_back(to_aabb(b));
    const double covered = union_measure(bounds, boxes);
    RIPSNAV_ASSERT(covered == double(a.filled), "union volume disagrees with the cell count");
    const double fraction = covered / volume;
    const auto grid = ClearanceGrid3::from_boxes(bounds, boxes, check_grid(3));
    if (!passes<3>(info, grid, L, fraction)) continue;
    World3 world = World3::create(bounds, std::move(a.triangles), source_name(def));
    return Generated<3>{std::move(world), L.start,      L.goal,   kCommRadius,      kRobotRadius,
                        L.start_clear,    L.goal_clear, fraction, std::move(boxes), k + 1};
  }
  fail_checks(def);
}

GeneratedMap generate(const GeneratorDef& def) {
  const BuiltinInfo& info = lookup(def, 0);
  if (info.dim == 2) return generate2(def);
  return generate3(def);
}

}  // namespace ripsnav
