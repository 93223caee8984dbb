// Grid checks of the free space eroded by a body radius: can a disk (2D) or ball (3D) of radius r
// move from a to b? Used by the map generators to certify their maps; it is a map-building tool,
// not a planner decision, so it works in doubles with explicit, conservative margins.
//
// The grid has cubic cells of side h over the world bounds. Two blocked sets are rasterised:
//  * strict: cells whose centre lies in an obstacle;
//  * conservative: every cell that contains an obstacle point.
// With the squared Euclidean distance transform (EDT) between cell centres, for any point p of
// a cell C:  EDT_conservative(C) - h*sqrt(D) <= clearance(p) and, for a p with clearance >= r,
// EDT_strict(C) >= r - h*sqrt(D)/2. Hence
//  * surely_connected == Connected proves a path of clearance > r (face-adjacent cells, each
//    wholly at clearance > r) -- a sound under-approximation;
//  * possibly_connected == Disconnected proves that no path of clearance >= r exists (cells
//    sharing at least a corner, each possibly at clearance >= r) -- a sound over-approximation.
//    It can prove a cut only for r > h*sqrt(D)/2 (smaller bodies may fit in any cell).
// Clearance also counts the distance to the outside of the bounds. Up to rounding of the double
// computations (far below the margins). Distances are kept as capped 16-bit squared cell counts:
// a query radius must stay below ~250 cells (checked).
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "geometry/types.hpp"
#include "geometry/world.hpp"

namespace ripsnav {

struct FreeSpaceDef {
  double cell = 0.25;                            // requested cell side h (> 0)
  std::size_t max_cells = std::size_t{1} << 25;  // h grows until the grid fits
};

enum class Reach : std::uint8_t {
  Connected,
  Disconnected,
  StartBlocked,  // the start cell does not pass the clearance test (or lies outside the grid)
  GoalBlocked,
};

const char* to_string(Reach r);

template <int D>
class ClearanceGrid {
 public:
  // Any world of polygons with holes (overlapping obstacles allowed).
  static ClearanceGrid from_world(const World2& world,
                                  const FreeSpaceDef& def = {}) requires(D == 2);
  // Union of closed axis-aligned boxes (the generators' obstacles); boxes may leave the bounds.
  static ClearanceGrid from_boxes(const Aabb<D>& bounds, std::span<const Aabb<D>> boxes,
                                  const FreeSpaceDef& def = {});

  double cell() const { return h_; }
  const std::array<int, D>& dims() const { return n_; }

  Reach surely_connected(const Vec<D>& a, const Vec<D>& b, double r) const;
  Reach possibly_connected(const Vec<D>& a, const Vec<D>& b, double r) const;

  // Every point of p's cell has clearance > r (sound). False outside the grid.
  bool surely_clear(const Vec<D>& p, double r) const;

 private:
  ClearanceGrid() = default;
  void init(const Aabb<D>& bounds, const FreeSpaceDef& def);
  void finish(std::vector<std::uint8_t>& strict, std::vector<std::uint8_t>& conservative);
  std::size_t index(const std::array<int, D>& c) const;
  bool cell_of(const Vec<D>& p, std::array<int, D>& c) const;
  double bounds_distance(std::size_t i) const;
  std::size_t padded_index(const std::array<int, D>& c) const;
  template <class F>
  std::vector<std::uint8_t> padded_mask(F&& free) const;
  std::vector<std::uint8_t> sure_mask(double r) const;
  std::vector<std::uint8_t> possible_mask(double r) const;
  Reach search(const Vec<D>& a, const Vec<D>& b, std::vector<std::uint8_t> open,
               bool corner_adjacency) const;

  Aabb<D> bounds_;
  double h_ = 0.0;
  std::array<int, D> n_{};
  std::size_t size_ = 0;
  std::vector<std::uint16_t> edt_strict_;  // squared centre distance in cells^2, capped
  std::vector<std::uint16_t> edt_conservative_;
};

using ClearanceGrid2 = ClearanceGrid<2>;
using ClearanceGrid3 = ClearanceGrid<3>;

// Exact area (2D) or volume (3D) of the union of boxes clipped to `clip`, by coordinate
// compression and a sweep. Exact when all coordinates are small integers (as the generators'
// are); otherwise correct up to rounding.
double union_measure(const Aabb2& clip, std::span<const Aabb2> boxes);
double union_measure(const Aabb3& clip, std::span<const Aabb3> boxes);

}  // namespace ripsnav
