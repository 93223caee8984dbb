// MovingAI grid maps (.map), as in Sturtevant's benchmark set:
//   type octile      <- optional; if present the type must be "octile"
//   height H         <- height and width in either order, each exactly once
//   width W
//   map
//   H rows of exactly W characters
// '.', 'G', 'S' are free; '@', 'O', 'T', 'W' are blocked; anything else is an error naming its
// line and column. LF or CRLF line ends, a missing final newline and trailing blank lines are
// accepted. Limits: 1 <= W, H <= kMaxGridSide (16384) and W*H <= kMaxGridCells (2^26), refused
// before allocating.
//
// World coordinates: cell (col, row), row 0 being the first map line, occupies
// [ox + col*res, ox + (col+1)*res] x [oy + (H-1-row)*res, oy + (H-row)*res]. The bounds are the
// whole map rectangle; blocked cells are merged into rectangles (maps/rect_merge.hpp).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/types.hpp"
#include "geometry/world.hpp"

namespace ripsnav {

struct MovingAiOptions {
  double resolution = 1.0;     // cell side length, > 0
  Vec2 origin = Vec2::Zero();  // world position of the map's lower-left corner
};

struct MovingAiGrid {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> blocked;  // blocked[row * width + col], row 0 = first map line
  bool is_blocked(int col, int row) const {
    return blocked[static_cast<std::size_t>(row) * width + col] != 0;
  }
};

struct MovingAiMap {
  MovingAiGrid grid;
  World2 world;
  std::size_t rectangles = 0;  // obstacles in world (merged rectangles)
  std::int64_t blocked_cells = 0;
  std::vector<std::string> warnings;
};

// Parses only the grid (no world). `file_label` names the input in InputError messages.
MovingAiGrid parse_movingai_grid(std::string_view text, const std::string& file_label);

MovingAiMap parse_movingai(std::string_view text, const std::string& file_label,
                           const MovingAiOptions& options = {});
MovingAiMap load_movingai(const std::string& path, const MovingAiOptions& options = {});

}  // namespace ripsnav
