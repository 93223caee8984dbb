// World3 point location. A solid index over the triangle grid answers points in cells that list
// no triangle; elsewhere axis rays visit only the cells along them, up to the first cell known to
// be outside every closed component. The generic ray sequence over whole components is the last
// resort when all six axis rays are degenerate. Every answer is exact.
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"
#include "geometry/world.hpp"

namespace ripsnav {
namespace {

// Direction k of the ray sequence: leading axis and sign cycle, the other two components follow
// two irrational rotations in [-1, 1), so no two directions are parallel.
Vec3 ray_direction(int k) {
  const double g1 = 0.6180339887498949, g2 = 0.7548776662466927;
  const double u = std::fmod(0.2331 + k * g1, 1.0) * 2.0 - 1.0;
  const double v = std::fmod(0.4127 + k * g2, 1.0) * 2.0 - 1.0;
  const int axis = k % 3;
  const double s = (k / 3) % 2 == 0 ? 1.0 : -1.0;
  Vec3 d;
  d[axis] = s;
  d[(axis + 1) % 3] = u;
  d[(axis + 2) % 3] = v;
  return d;
}

enum class Crossing : std::uint8_t { None, Proper, OnTriangle, Degenerate };

// Segment pq (q outside the triangle's box) against triangle t.
Crossing cross(const Triangle3& t, const Vec3& p, const Vec3& q) {
  const Sign sp = orientation(t[0], t[1], t[2], p);
  const Sign sq = orientation(t[0], t[1], t[2], q);
  if (sp == Sign::Zero) {
    if (on_triangle(t, p)) return Crossing::OnTriangle;
    return sq == Sign::Zero ? Crossing::Degenerate : Crossing::None;
  }
  if (sq == Sign::Zero || sp == sq) return Crossing::None;  // q is outside the triangle
  const Sign e1 = orientation(p, q, t[0], t[1]);
  const Sign e2 = orientation(p, q, t[1], t[2]);
  const Sign e3 = orientation(p, q, t[2], t[0]);
  const bool has_pos = e1 == Sign::Positive || e2 == Sign::Positive || e3 == Sign::Positive;
  const bool has_neg = e1 == Sign::Negative || e2 == Sign::Negative || e3 == Sign::Negative;
  if (has_pos && has_neg) return Crossing::None;
  if (e1 == Sign::Zero || e2 == Sign::Zero || e3 == Sign::Zero) return Crossing::Degenerate;
  return Crossing::Proper;
}

// A point outside `box` along direction d from p (checked by exact coordinate comparison).
Vec3 far_point(const Aabb3& box, const Vec3& p, const Vec3& d) {
  double len = (box.max - box.min).sum() + (p - box.min).cwiseAbs().sum() + 1.0;
  for (int attempt = 0; attempt < 64; ++attempt, len *= 2) {
    const Vec3 q = p + len * d;
    if (!box.contains(q)) return q;
  }
  RIPSNAV_ASSERT(false, "could not leave the component box");
  return p;
}

// The ids occurring an odd number of times, ascending (sorts `ids`).
void odd_ids(std::vector<std::uint32_t>& ids, std::vector<std::uint32_t>& out) {
  std::sort(ids.begin(), ids.end());
  out.clear();
  for (std::size_t i = 0; i < ids.size();) {
    std::size_t j = i;
    while (j < ids.size() && ids[j] == ids[i]) ++j;
    if ((j - i) % 2 == 1) out.push_back(ids[i]);
    i = j;
  }
}

std::array<int, 3> cell_of_point(const UniformGrid<3>& g, const Vec3& p) {
  return {g.cell_of(0, p[0]), g.cell_of(1, p[1]), g.cell_of(2, p[2])};
}

}  // namespace

World3::Ray World3::segment_parity(const Vec3& p, const Vec3& q, std::uint32_t q_owner,
                                   std::span<const std::uint32_t> candidates,
                                   std::vector<std::uint32_t>& inside) const {
  thread_local std::vector<std::uint32_t> crossed;
  const Aabb3 seg{p.cwiseMin(q), p.cwiseMax(q)};
  crossed.clear();
  for (std::uint32_t t : candidates) {
    const std::uint32_t k = component_of_[t];
    const MeshComponent& comp = components_[k];
    // Outside a component's box is outside the component: then p and q (outside every
    // component but its owner) are both outside it and cross it an even number of times.
    if (!comp.closed || (k != q_owner && !comp.box.contains(p)) || !triangle_boxes_[t].overlaps(seg))
      continue;
    switch (cross(triangles_[t], p, q)) {
      case Crossing::Proper:
        crossed.push_back(k);
        break;
      case Crossing::Degenerate:
        return Ray::Degenerate;
      case Crossing::OnTriangle:
        return Ray::Boundary;
      case Crossing::None:
        break;
    }
  }
  // p is in a component iff q is in it xor [p, q] crosses it an odd number of times.
  if (q_owner < kNoReference) crossed.push_back(q_owner);
  odd_ids(crossed, inside);
  return inside.empty() ? Ray::Outside : Ray::Inside;
}

World3::Ray World3::axis_ray(const Vec3& p, int axis, int s, bool use_cells,
                             std::vector<std::uint32_t>& inside) const {
  const UniformGrid<3>& g = triangle_grid_;
  Vec3 q = p;
  bool found = false;
  std::uint32_t owner = kNoOwner;
  if (use_cells) {
    std::array<int, 3> cc = cell_of_point(g, p);
    for (int i = cc[axis] + s; i >= 0 && i < g.cells()[axis]; i += s) {
      cc[axis] = i;
      const std::size_t f = g.flat(cc);
      if (!g.cell_empty(f) || !known_owner(cell_owner_[f])) continue;
      q[axis] = g.cell_middle(axis, i);
      found = g.cell_of(axis, q[axis]) == i;  // then q lies in that empty cell
      owner = cell_owner_[f];
      break;
    }
  }
  if (!found) {  // beyond the grid box, which holds every triangle
    const Aabb3& box = g.box();
    const double span = box.max[axis] - box.min[axis] + 1.0;
    q[axis] = s > 0 ? box.max[axis] + span : box.min[axis] - span;
    RIPSNAV_ASSERT(q[axis] > box.max[axis] || q[axis] < box.min[axis], "ray end inside the grid");
    owner = kNoOwner;
  }
  // Every triangle meeting [p, q] is listed in a cell of the row between p's cell and q's.
  thread_local std::vector<std::uint32_t> ids;
  g.query(Aabb3{p.cwiseMin(q), p.cwiseMax(q)}, ids);
  return segment_parity(p, q, owner, ids, inside);
}

PointLocation World3::locate_generic(const Vec3& p) const {
  for (const MeshComponent& c : components_) {
    if (!c.closed || !c.box.contains(p)) continue;
    constexpr int kMaxDirections = 64;
    int k = 0;
    for (; k < kMaxDirections; ++k) {
      const Vec3 q = far_point(c.box, p, ray_direction(k));
      const Aabb3 seg{p.cwiseMin(q), p.cwiseMax(q)};
      bool odd = false, degenerate = false;
      for (std::uint32_t t = c.first; t < c.first + c.count && !degenerate; ++t) {
        if (!triangle_boxes_[t].overlaps(seg)) continue;
        switch (cross(triangles_[t], p, q)) {
          case Crossing::Proper:
            odd = !odd;
            break;
          case Crossing::Degenerate:
            degenerate = true;
            break;
          case Crossing::OnTriangle:
            return PointLocation::Boundary;
          case Crossing::None:
            break;
        }
      }
      if (degenerate) continue;
      if (odd) return PointLocation::Inside;
      break;
    }
    RIPSNAV_ASSERT(k < kMaxDirections, "no non-degenerate ray direction found");
  }
  return PointLocation::Outside;
}

// A ray's verdict as a location; a degenerate ray decides nothing.
std::optional<PointLocation> World3::decided(Ray r) {
  switch (r) {
    case Ray::Inside:
      return PointLocation::Inside;
    case Ray::Outside:
      return PointLocation::Outside;
    case Ray::Boundary:
      return PointLocation::Boundary;
    case Ray::Degenerate:
      break;
  }
  return std::nullopt;
}

PointLocation World3::locate_exact(const Vec3& p, bool use_cells) const {
  thread_local std::vector<std::uint32_t> ids;
  triangle_grid_.query(p, ids);
  for (std::uint32_t t : ids)
    if (triangle_boxes_[t].contains(p) && on_triangle(triangles_[t], p))
      return PointLocation::Boundary;
  if (!any_closed_) return PointLocation::Outside;
  thread_local std::vector<std::uint32_t> inside;
  for (int k = 0; k < 6; ++k) {
    if (const auto l = decided(axis_ray(p, k % 3, k < 3 ? 1 : -1, use_cells, inside))) return *l;
  }
  return locate_generic(p);
}

PointLocation World3::locate(const Vec3& p) const {
  const UniformGrid<3>& g = triangle_grid_;
  if (!g.box().contains(p)) return PointLocation::Outside;
  const std::array<int, 3> c = cell_of_point(g, p);
  const std::size_t f = g.flat(c);
  const std::uint32_t owner = cell_owner_[f];
  if (g.cell_empty(f)) return owner == kNoOwner ? PointLocation::Outside : PointLocation::Inside;
  for (std::uint32_t t : g.items(f))
    if (triangle_boxes_[t].contains(p) && on_triangle(triangles_[t], p))
      return PointLocation::Boundary;
  if (!any_closed_) return PointLocation::Outside;
  if (known_owner(owner)) {
    thread_local std::vector<std::uint32_t> inside;
    const Vec3 m(g.cell_middle(0, c[0]), g.cell_middle(1, c[1]), g.cell_middle(2, c[2]));
    if (const auto l = decided(segment_parity(p, m, owner, g.items(f), inside))) return *l;
  }
  return locate_exact(p, true);
}

std::uint32_t World3::locate_middle(std::size_t f, const Vec3& m, std::uint32_t prev) const {
  const UniformGrid<3>& g = triangle_grid_;
  for (std::uint32_t t : g.items(f))
    if (triangle_boxes_[t].contains(m) && on_triangle(triangles_[t], m)) return kNoReference;
  thread_local std::vector<std::uint32_t> ids, inside;
  Ray r = Ray::Degenerate;
  if (known_owner(prev)) {
    // The previous middle of the x row shares y and z: [m, m_prev] meets only the two cells.
    if (g.cell_empty(f) && g.cell_empty(f - 1)) return prev;
    Vec3 mp = m;
    mp[0] = g.cell_middle(0, g.cell_of(0, m[0]) - 1);
    g.query(Aabb3{mp.cwiseMin(m), mp.cwiseMax(m)}, ids);
    r = segment_parity(m, mp, prev, ids, inside);
  }
  for (int k = 0; k < 6 && r == Ray::Degenerate; ++k)
    r = axis_ray(m, k % 3, k < 3 ? 1 : -1, false, inside);
  if (r == Ray::Degenerate)  // every axis ray degenerate: in or out without the component list
    return locate_generic(m) == PointLocation::Inside ? kManyOwners : kNoOwner;
  RIPSNAV_ASSERT(r != Ray::Boundary, "a cell middle on a triangle");
  return inside.empty() ? kNoOwner : inside.size() == 1 ? inside[0] : kManyOwners;
}

void World3::build_solid_index() {
  component_of_.resize(triangles_.size());
  for (std::uint32_t k = 0; k < components_.size(); ++k) {
    const MeshComponent& c = components_[k];
    std::fill(component_of_.begin() + c.first, component_of_.begin() + c.first + c.count, k);
    any_closed_ |= c.closed;
  }
  const UniformGrid<3>& g = triangle_grid_;
  const std::array<int, 3> dims = g.cells();
  cell_owner_.assign(g.cell_count(), kNoOwner);
  if (!any_closed_) return;
  // Rows along x are independent: each middle is located from the previous one of its row.
  const std::int64_t rows = std::int64_t{dims[1]} * dims[2];
#pragma omp parallel for schedule(dynamic, 8)
  for (std::int64_t row = 0; row < rows; ++row) {
    const int y = static_cast<int>(row % dims[1]), z = static_cast<int>(row / dims[1]);
    Vec3 m(0.0, g.cell_middle(1, y), g.cell_middle(2, z));
    RIPSNAV_ASSERT(g.cell_of(1, m[1]) == y && g.cell_of(2, m[2]) == z, "middle outside its cell");
    for (int x = 0; x < dims[0]; ++x) {
      m[0] = g.cell_middle(0, x);
      RIPSNAV_ASSERT(g.cell_of(0, m[0]) == x, "middle outside its cell");
      const std::size_t f = g.flat({x, y, z});
      cell_owner_[f] = locate_middle(f, m, x > 0 ? cell_owner_[f - 1] : kNoReference);
    }
  }
}

}  // namespace ripsnav
