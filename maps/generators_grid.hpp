// The grid built-ins `rooms` and `maze` (issue 18): square worlds of one-unit cells with walls one
// cell thick, R = 10, r = 1 as the thesis maps, obstacles the walls merged into integer boxes
// (maps/rect_merge.hpp). Every length below is in cells = world units.
//
//   rooms  count x count square rooms of pitch `room` (room - 1 free cells + one wall; default
//          40, so the 39 x 39 start room holds 100 robots), count = max(2, round(160 s / room)).
//          Every wall between two neighbouring rooms has one door `door` cells wide (default 3 =
//          3r: a body passes with r/2 to spare on each side) at a uniform random offset along
//          the wall. The room grid is in the style of the MovingAI room maps (64 x 64 cells,
//          8 x 8-cell rooms with one-cell doors), scaled so that doors and rooms fit R and r.
//   maze   a perfect maze of count x count cells of pitch corridor + 1 (corridors `corridor`
//          wide, default 3 = 3r), count = max(2 h + 2, round(160 s / pitch)), with a start hall
//          in the lower-left and a goal hall in the upper-right corner: blocks of h x h maze
//          cells without inner walls, h = ceil(hall / pitch) (`hall` default 40: a 39 x 39 free
//          square at the default corridor). With each hall contracted to one node, the cells and
//          the open wall segments form a uniform spanning tree (Wilson's algorithm).
// Bounds [0, count * pitch - 1]^2; start at the centre of the lower-left room (hall), goal at
// the centre of the upper-right one. Randomness from Rng(Rng::mix(seed, 0)) in a fixed order
// (rooms: the doors of the vertical walls row by row, then of the horizontal walls; maze:
// Wilson's walks from node 0 up); the result is the same on every platform. The map is checked
// like the others: start and goal surely connected for a body of radius r (maps/free_space.hpp).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/types.hpp"
#include "maps/generators.hpp"
#include "maps/rect_merge.hpp"

namespace ripsnav {

inline constexpr double kMaxGridScale = 4.0;  // keeps the connectivity check grid in 2^25 cells
inline constexpr int kGridSpan = 160;         // world side at scale 1 (rounded to whole rooms)
inline constexpr int kMinDoor = 3;            // > 2r with integer corners
inline constexpr int kMaxRoom = 200;
inline constexpr int kMaxCorridor = 100;
inline constexpr int kMaxHall = 200;

bool is_grid_map(std::string_view name);

struct GridLayout {
  int side = 0;                     // the bounds are [0, side]^2, one cell per unit
  std::vector<std::uint8_t> cells;  // 1 = wall; cells[y * side + x], y up
  int pitch = 0;                    // room (rooms) or maze cell (maze): free cells + one wall
  int count = 0;                    // rooms or maze cells per side
  int hall = 1;                     // maze: hall side in maze cells; rooms: 1
  int width = 0;                    // door (rooms) or corridor (maze) width
  std::vector<CellRect> openings;   // rooms: the doors; maze: the opened wall segments
  Vec2 start = Vec2::Zero();
  Vec2 goal = Vec2::Zero();
};

// Why the grid options of `def` are invalid (door, room, corridor, hall ranges), or nullopt.
std::optional<std::string> grid_def_problem(const GeneratorDef& def);

// The cells of a rooms / maze map (def.name selects). Throws GeneratorError on bad options.
GridLayout grid_layout(const GeneratorDef& def);

// What generate2() returns for a grid map.
Generated<2> generate_grid(const GeneratorDef& def);

// The start/goal of a grid map (no generation: the layout without its random parts).
BuiltinFrame grid_frame(const GeneratorDef& def);

}  // namespace ripsnav
