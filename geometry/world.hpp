// The environment robots move in: axis-aligned bounds plus obstacles. Immutable once built; the
// factories validate and normalise their input and build the spatial indices once.
//
// World2: polygonal obstacles (outer ring CCW, holes CW), closed sets (the boundary is obstacle).
// World3: a triangle soup grouped into vertex-connected components; a component whose every
// undirected edge is shared by exactly two triangles is closed (a solid), otherwise it is an open
// thin surface (only the surface itself is obstacle).
//
// Every inside/boundary decision uses the exact predicates of geometry/predicates.hpp; the grids
// only pick candidates (conservatively) and never decide anything.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "geometry/types.hpp"

namespace ripsnav {

// Coordinates beyond this are refused (squared distances downstream must not overflow).
inline constexpr double kMaxAbsWorldCoordinate = 1e12;

template <int D>
struct Aabb {
  Vec<D> min = Vec<D>::Zero();
  Vec<D> max = Vec<D>::Zero();
  // Closed box; exact coordinate comparisons.
  bool contains(const Vec<D>& p) const {
    for (int i = 0; i < D; ++i)
      if (p[i] < min[i] || p[i] > max[i]) return false;
    return true;
  }
  bool overlaps(const Aabb& o) const {
    for (int i = 0; i < D; ++i)
      if (o.max[i] < min[i] || o.min[i] > max[i]) return false;
    return true;
  }
};
using Aabb2 = Aabb<2>;
using Aabb3 = Aabb<3>;

struct Polygon {
  std::vector<Vec2> outer;               // CCW, no repeated closing vertex
  std::vector<std::vector<Vec2>> holes;  // each CW
};

// One obstacle boundary edge. ring 0 is the outer ring, ring k >= 1 is holes[k-1]; the edge runs
// from vertex `index` to the next vertex of that ring.
struct Segment2 {
  Vec2 a;
  Vec2 b;
  std::uint32_t obstacle = 0;
  std::uint32_t ring = 0;
  std::uint32_t index = 0;
};

enum class PointLocation : std::uint8_t { Outside, Inside, Boundary };

// Why a factory refused its input. Thrown as WorldError (loaders turn it into InputError).
enum class WorldIssue : std::uint8_t {
  BadBounds,           // non-finite, too large, or min >= max on some axis
  NonFiniteVertex,     // NaN/inf or |coordinate| > kMaxAbsWorldCoordinate
  TooFewVertices,      // ring with < 3 distinct consecutive vertices
  DegenerateRing,      // ring orientation undecidable (collinear at its lowest vertex)
  DegenerateTriangle,  // three collinear vertices
  TooLarge,            // more elements than the 32-bit ids allow
};

struct WorldError : std::invalid_argument {
  WorldError(WorldIssue issue, std::size_t element, std::size_t ring, const std::string& what);
  WorldIssue issue;
  std::size_t element;  // obstacle (2D) or triangle (3D) index in the input order
  std::size_t ring;     // 2D: 0 outer, k hole k-1; 3D: 0
};

// Uniform grid over a box; each cell lists the ids of items whose bounding box overlaps it.
// Cell lookup is a monotone function of each coordinate, so any item whose box overlaps a query
// box is reported (possibly with extra candidates). Results are sorted and unique.
template <int D>
class UniformGrid {
 public:
  UniformGrid() = default;
  // target_per_cell: roughly how many items a cell should hold (sets the resolution).
  UniformGrid(const Aabb<D>& box, std::span<const Aabb<D>> items, double target_per_cell = 2.0);
  void query(const Aabb<D>& box, std::vector<std::uint32_t>& out) const;
  void query(const Vec<D>& p, std::vector<std::uint32_t>& out) const;
  // The same candidates appended to `out` cell by cell, with repeats (callers that filter
  // first sort far fewer ids).
  void query_unsorted(const Aabb<D>& box, std::vector<std::uint32_t>& out) const;
  const std::array<int, D>& cells() const { return n_; }
  const Aabb<D>& box() const { return box_; }

  // Cell addressing for walks over cells (World3's solid index). cell_of is monotone in x and
  // clamps to the grid, so every item whose box contains a point is listed in that point's cell.
  int cell_of(int axis, double x) const;
  std::size_t flat(const std::array<int, D>& c) const {
    std::size_t idx = 0;
    for (int i = D - 1; i >= 0; --i) idx = idx * static_cast<std::size_t>(n_[i]) + c[i];
    return idx;
  }
  std::size_t cell_count() const { return offsets_.empty() ? 0 : offsets_.size() - 1; }
  bool cell_empty(std::size_t flat_index) const {
    return offsets_[flat_index] == offsets_[flat_index + 1];
  }
  // The ids listed in one cell (each once).
  std::span<const std::uint32_t> items(std::size_t flat_index) const {
    return {ids_.data() + offsets_[flat_index], ids_.data() + offsets_[flat_index + 1]};
  }
  // A coordinate whose cell along `axis` is i (its middle; checked by the caller).
  double cell_middle(int axis, int i) const {
    return box_.min[axis] + (i + 0.5) / inv_size_[axis];
  }

 private:
  Aabb<D> box_;
  std::array<int, D> n_{};
  Vec<D> inv_size_ = Vec<D>::Zero();
  std::vector<std::uint32_t> offsets_;  // CSR: items of cell c are ids_[offsets_[c]..offsets_[c+1])
  std::vector<std::uint32_t> ids_;
};

class World2 {
 public:
  // Validates and normalises: drops repeated consecutive vertices (also a closing vertex equal to
  // the first), makes outer rings CCW and holes CW. Rings are assumed simple and holes inside
  // their outer ring (not checked). Obstacles may extend beyond the bounds. Throws WorldError.
  static World2 create(const Aabb2& bounds, std::vector<Polygon> obstacles, std::string source,
                       std::optional<double> occupied_fraction = std::nullopt);

  const Aabb2& bounds() const { return bounds_; }
  const std::vector<Polygon>& obstacles() const { return obstacles_; }
  const std::string& source() const { return source_; }
  // Fraction of the bounds covered by obstacles as measured by the loader (grid maps), if known.
  std::optional<double> occupied_fraction() const { return occupied_fraction_; }

  // Every obstacle boundary edge, obstacle by obstacle, outer ring first, in vertex order.
  const std::vector<Segment2>& segments() const { return segments_; }
  // The four edges of the bounds rectangle, CCW from min.
  std::array<std::array<Vec2, 2>, 4> bounds_segments() const;
  const std::vector<Aabb2>& obstacle_boxes() const { return obstacle_boxes_; }

  // Location of p relative to the union of the obstacles (Boundary: on some obstacle's boundary
  // and not inside another one). Crossing rule on a ray towards +x, decided by orientation().
  PointLocation locate(const Vec2& p) const;
  // Obstacles are closed: boundary points are in the obstacle.
  bool in_obstacle(const Vec2& p) const { return locate(p) != PointLocation::Outside; }
  // Inside the closed bounds and not in any obstacle.
  bool in_free_space(const Vec2& p) const { return bounds_.contains(p) && !in_obstacle(p); }

  // Candidate ids (indices into segments() / obstacles()) whose bounding box may meet `box`.
  void segments_near(const Aabb2& box, std::vector<std::uint32_t>& out) const;
  void obstacles_near(const Aabb2& box, std::vector<std::uint32_t>& out) const;

 private:
  World2() = default;
  Aabb2 bounds_;
  std::vector<Polygon> obstacles_;
  std::string source_;
  std::optional<double> occupied_fraction_;
  std::vector<Segment2> segments_;
  std::vector<Aabb2> obstacle_boxes_;
  UniformGrid<2> segment_grid_;
  UniformGrid<2> obstacle_grid_;
};

// Location of p relative to one polygon (with holes), exact.
PointLocation locate_in_polygon(const Polygon& poly, const Vec2& p);

using Triangle3 = std::array<Vec3, 3>;

// True when the three vertices are collinear (zero area), decided exactly.
bool is_degenerate(const Triangle3& t);

// Triangles [first, first + count) of World3::triangles() form one vertex-connected component.
struct MeshComponent {
  std::uint32_t first = 0;
  std::uint32_t count = 0;
  bool closed = false;                  // every edge shared by exactly two triangles
  std::uint32_t boundary_edges = 0;     // edges of exactly one triangle
  std::uint32_t nonmanifold_edges = 0;  // edges of three or more triangles
  Aabb3 box;
};

class World3 {
 public:
  // Validates (finite, non-degenerate triangles), merges bit-identical vertices, groups the
  // triangles into vertex-connected components (ordered by their first triangle; triangles keep
  // their relative order, so create() on an already grouped soup keeps it unchanged) and decides
  // closedness per component. Throws WorldError.
  static World3 create(const Aabb3& bounds, std::vector<Triangle3> triangles, std::string source);

  const Aabb3& bounds() const { return bounds_; }
  const std::vector<Triangle3>& triangles() const { return triangles_; }
  const std::vector<MeshComponent>& components() const { return components_; }
  const std::string& source() const { return source_; }
  const std::vector<Aabb3>& triangle_boxes() const { return triangle_boxes_; }
  bool all_closed() const;

  // Inside: inside some closed component (ray parity per component, so a cavity modelled as a
  // nested closed surface counts as solid). Boundary: on any triangle (closed or open).
  // Rays run from p to a point outside the component's box along a fixed sequence of
  // directions; a direction whose segment meets an edge, a vertex or lies in a triangle's plane
  // is discarded for the next one, so every counted crossing is decided exactly and is proper.
  PointLocation locate(const Vec3& p) const;
  bool in_obstacle(const Vec3& p) const { return locate(p) != PointLocation::Outside; }
  bool in_free_space(const Vec3& p) const { return bounds_.contains(p) && !in_obstacle(p); }

  void triangles_near(const Aabb3& box, std::vector<std::uint32_t>& out) const;
  // The same, appended to `out` with repeats and unsorted.
  void triangles_near_unsorted(const Aabb3& box, std::vector<std::uint32_t>& out) const {
    triangle_grid_.query_unsorted(box, out);
  }

 private:
  World3() = default;
  // Solid index: the middle of every triangle-grid cell is located once (the closed components
  // containing it). The points of a cell form a box, so a segment from p to its cell's middle
  // meets only triangles listed in that cell: parity against one cell's triangles locates p.
  // Cells listing no triangle hold no surface point and are wholly in or out.
  enum class Ray : std::uint8_t { Outside, Inside, Boundary, Degenerate };
  static std::optional<PointLocation> decided(Ray r);
  static constexpr std::uint32_t kNoOwner = 0xffffffffu;     // outside every closed component
  static constexpr std::uint32_t kManyOwners = 0xfffffffeu;  // inside two or more
  static constexpr std::uint32_t kNoReference = 0xfffffffdu;  // middle on a triangle or unknown
  // The closed components containing the point are known: none, or exactly one.
  static bool known_owner(std::uint32_t o) { return o < kNoReference || o == kNoOwner; }
  void build_solid_index();
  // Parity of [p, q] against the closed components; q lies on no triangle and in no closed
  // component but q_owner. `candidates` must hold every triangle meeting [p, q]. `inside`
  // receives the closed components containing p (ascending) unless Degenerate (the segment
  // meets an edge or lies in a triangle's plane).
  Ray segment_parity(const Vec3& p, const Vec3& q, std::uint32_t q_owner,
                     std::span<const std::uint32_t> candidates,
                     std::vector<std::uint32_t>& inside) const;
  // The ray from p along the axis (sign s) to beyond the grid, or with use_cells to the first
  // empty cell whose components are known.
  Ray axis_ray(const Vec3& p, int axis, int s, bool use_cells,
               std::vector<std::uint32_t>& inside) const;
  PointLocation locate_exact(const Vec3& p, bool use_cells) const;
  PointLocation locate_generic(const Vec3& p) const;
  std::uint32_t locate_middle(std::size_t cell, const Vec3& m, std::uint32_t prev_owner) const;

  Aabb3 bounds_;
  std::vector<Triangle3> triangles_;
  std::vector<MeshComponent> components_;
  std::string source_;
  std::vector<Aabb3> triangle_boxes_;
  std::vector<std::uint32_t> component_of_;  // [triangle]
  UniformGrid<3> triangle_grid_;
  std::vector<std::uint32_t> cell_owner_;  // [triangle grid cell] components of its middle
  bool any_closed_ = false;
};

// The world type of a dimension: World2 or World3.
template <int D>
using WorldOf = std::conditional_t<D == 2, World2, World3>;

// Whether p lies on the closed triangle t (exact).
bool on_triangle(const Triangle3& t, const Vec3& p);

}  // namespace ripsnav
