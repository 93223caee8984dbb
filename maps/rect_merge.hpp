// Merging the blocked cells of an occupancy grid into few axis-aligned rectangles, so that a
// 256x257 map becomes hundreds of obstacles rather than tens of thousands of squares.
//
// Cell convention: cells[y * width + x], x to the right, y UP (row 0 is the bottom row). The
// rectangles are disjoint and their union is exactly the set of nonzero cells.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "geometry/types.hpp"
#include "geometry/world.hpp"

namespace ripsnav {

// Limits for grid inputs (MovingAI, ROS maps): refused before any allocation.
inline constexpr int kMaxGridSide = 1 << 14;
inline constexpr std::int64_t kMaxGridCells = std::int64_t{1} << 26;

// Half-open cell range [x0, x1) x [y0, y1).
struct CellRect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  std::int64_t area() const { return std::int64_t{x1 - x0} * (y1 - y0); }
  bool operator==(const CellRect&) const = default;
};

// Greedy, deterministic: scan cells bottom-up, left to right; at each nonzero cell not yet
// covered grow two candidates (right-then-up and up-then-right, each as far as possible over
// uncovered nonzero cells) and keep the larger (right-then-up on ties).
std::vector<CellRect> merge_cells(int width, int height, std::span<const std::uint8_t> cells);

// Inverse of merge_cells for checking: 1 in every covered cell (a cell covered twice gets 2).
std::vector<std::uint8_t> rasterize(int width, int height, std::span<const CellRect> rects);

// The rectangle as a CCW polygon in world coordinates: cell (x, y) spans
// [origin.x + x*res, origin.x + (x+1)*res] x [origin.y + y*res, origin.y + (y+1)*res]. Shared
// edges of neighbouring rectangles get bit-identical coordinates.
Polygon cell_rect_polygon(const CellRect& r, const Vec2& origin, double resolution);

struct GridWorld {
  World2 world;
  std::size_t rectangles = 0;
  std::int64_t blocked_cells = 0;
};

// Bounds = the whole grid rectangle; obstacles = merged nonzero cells; occupied_fraction =
// blocked cells / all cells.
GridWorld grid_to_world(int width, int height, std::span<const std::uint8_t> cells,
                        const Vec2& origin, double resolution, std::string source);

}  // namespace ripsnav
