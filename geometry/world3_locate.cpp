// World3 point location. A solid index over the triangle grid answers points in cells that list
// no triangle; elsewhere axis rays visit only the cells along them, up to the first cell known to
// be outside every closed component. The generic ray sequence over whole components is the last
// resort when all six axis rays are degenerate. Every answer is exact.
#include <algorithm>
#include <array>
#include <cmath>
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

// Some component id occurs an odd number of times (sorts `ids`).
bool some_odd(std::vector<std::uint32_t>& ids) {
  std::sort(ids.begin(), ids.end());
  for (std::size_t i = 0; i < ids.size();) {
    std::size_t j = i;
    while (j < ids.size() && ids[j] == ids[i]) ++j;
    if ((j - i) % 2 == 1) return true;
    i = j;
  }
  return false;
}

std::array<int, 3> cell_of_point(const UniformGrid<3>& g, const Vec3& p) {
  return {g.cell_of(0, p[0]), g.cell_of(1, p[1]), g.cell_of(2, p[2])};
}

}  // namespace

World3::Ray World3::axis_ray(const Vec3& p, int axis, int s, bool stop_at_outside) const {
  const UniformGrid<3>& g = triangle_grid_;
  const std::array<int, 3> c = cell_of_point(g, p);
  Vec3 q = p;
  bool found = false;
  if (stop_at_outside) {
    std::array<int, 3> cc = c;
    for (int i = c[axis] + s; i >= 0 && i < g.cells()[axis]; i += s) {
      cc[axis] = i;
      if (cell_state_[g.flat(cc)] != CellState::Outside) continue;
      q[axis] = g.cell_middle(axis, i);
      found = g.cell_of(axis, q[axis]) == i;  // then q lies in that cell: outside, on no triangle
      break;
    }
  }
  if (!found) {  // beyond the grid box, which holds every triangle
    const Aabb3& box = g.box();
    const double span = box.max[axis] - box.min[axis] + 1.0;
    q[axis] = s > 0 ? box.max[axis] + span : box.min[axis] - span;
    RIPSNAV_ASSERT(q[axis] > box.max[axis] || q[axis] < box.min[axis], "ray end inside the grid");
  }
  // Every triangle meeting [p, q] is listed in a cell of the row between p's cell and q's.
  thread_local std::vector<std::uint32_t> ids, crossed;
  const Aabb3 seg{p.cwiseMin(q), p.cwiseMax(q)};
  g.query(seg, ids);
  crossed.clear();
  for (std::uint32_t t : ids) {
    const std::uint32_t k = component_of_[t];
    const MeshComponent& comp = components_[k];
    // p outside a component's box is outside the component.
    if (!comp.closed || !comp.box.contains(p) || !triangle_boxes_[t].overlaps(seg)) continue;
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
  // q is outside every closed component, so an odd count means p is inside that component.
  return some_odd(crossed) ? Ray::Inside : Ray::Outside;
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

PointLocation World3::locate_exact(const Vec3& p, bool use_cells) const {
  thread_local std::vector<std::uint32_t> ids;
  triangle_grid_.query(p, ids);
  for (std::uint32_t t : ids)
    if (triangle_boxes_[t].contains(p) && on_triangle(triangles_[t], p))
      return PointLocation::Boundary;
  if (!any_closed_) return PointLocation::Outside;
  for (int k = 0; k < 6; ++k) {
    switch (axis_ray(p, k % 3, k < 3 ? 1 : -1, use_cells)) {
      case Ray::Inside:
        return PointLocation::Inside;
      case Ray::Outside:
        return PointLocation::Outside;
      case Ray::Boundary:
        return PointLocation::Boundary;
      case Ray::Degenerate:
        break;
    }
  }
  return locate_generic(p);
}

PointLocation World3::locate(const Vec3& p) const {
  if (!triangle_grid_.box().contains(p)) return PointLocation::Outside;
  switch (cell_state_[triangle_grid_.flat(cell_of_point(triangle_grid_, p))]) {
    case CellState::Outside:
      return PointLocation::Outside;
    case CellState::Inside:
      return PointLocation::Inside;
    case CellState::Surface:
      break;
  }
  return locate_exact(p, true);
}

void World3::build_solid_index() {
  component_of_.resize(triangles_.size());
  for (std::uint32_t k = 0; k < components_.size(); ++k) {
    const MeshComponent& c = components_[k];
    std::fill(component_of_.begin() + c.first, component_of_.begin() + c.first + c.count, k);
    any_closed_ |= c.closed;
  }
  const UniformGrid<3>& g = triangle_grid_;
  const std::size_t n = g.cell_count();
  const std::array<int, 3> dims = g.cells();
  cell_state_.assign(n, CellState::Surface);
  // Regions of face-adjacent empty cells, found in cell order; one exact location each. The
  // first cell of a region comes after every other cell of its x row below it, so a -x ray
  // stops at the first cell already known to be outside.
  std::vector<std::uint8_t> seen(n, 0);
  std::vector<std::size_t> stack;
  for (std::size_t start = 0; start < n; ++start) {
    if (seen[start] || !g.cell_empty(start)) continue;
    std::array<int, 3> c{};
    std::size_t rem = start;
    for (int a = 0; a < 3; ++a) c[a] = static_cast<int>(rem % dims[a]), rem /= dims[a];
    Vec3 r;
    for (int a = 0; a < 3; ++a) {
      r[a] = g.cell_middle(a, c[a]);
      RIPSNAV_ASSERT(g.cell_of(a, r[a]) == c[a], "cell middle outside its cell");
    }
    CellState state = CellState::Outside;
    if (any_closed_) {
      Ray ray = axis_ray(r, 0, -1, true);
      if (ray == Ray::Degenerate)
        ray = locate_exact(r, false) == PointLocation::Inside ? Ray::Inside : Ray::Outside;
      RIPSNAV_ASSERT(ray != Ray::Boundary, "an empty cell meets a triangle");
      state = ray == Ray::Inside ? CellState::Inside : CellState::Outside;
    }
    seen[start] = 1;
    stack.assign(1, start);
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      cell_state_[i] = state;
      std::size_t stride = 1;
      rem = i;
      for (int a = 0; a < 3; ++a) {
        const int ca = static_cast<int>(rem % dims[a]);
        rem /= dims[a];
        if (ca > 0 && !seen[i - stride] && g.cell_empty(i - stride))
          seen[i - stride] = 1, stack.push_back(i - stride);
        if (ca + 1 < dims[a] && !seen[i + stride] && g.cell_empty(i + stride))
          seen[i + stride] = 1, stack.push_back(i + stride);
        stride *= static_cast<std::size_t>(dims[a]);
      }
    }
  }
}

}  // namespace ripsnav
