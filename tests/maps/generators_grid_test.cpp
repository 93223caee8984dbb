#include "maps/generators_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "maps/free_space.hpp"
#include "maps/generators.hpp"

namespace ripsnav {
namespace {

GeneratorDef rooms(std::uint64_t seed = 1, int room = 40, int door = 3, double scale = 1.0) {
  GeneratorDef d;
  d.name = "rooms";
  d.seed = seed;
  d.scale = scale;
  d.room = room;
  d.door = door;
  return d;
}

GeneratorDef maze(std::uint64_t seed = 1, int corridor = 3, int hall = 40, double scale = 1.0) {
  GeneratorDef d;
  d.name = "maze";
  d.seed = seed;
  d.scale = scale;
  d.corridor = corridor;
  d.hall = hall;
  return d;
}

bool wall(const GridLayout& g, int x, int y) { return g.cells[std::size_t(y) * g.side + x] != 0; }

std::int64_t wall_cells(const GridLayout& g) {
  return std::accumulate(g.cells.begin(), g.cells.end(), std::int64_t{0});
}

FreeSpaceDef fine() {
  FreeSpaceDef d;
  d.cell = 0.125;
  d.max_cells = std::size_t{1} << 25;
  return d;
}

// ---- rooms ----

// Two 99-cell rooms per side with 99-cell doors: every wall is one door, so the only wall cell
// left is the crossing (99, 99).
TEST(RoomsMap, FullWidthDoorsLeaveOnlyTheCrossing) {
  const GridLayout g = grid_layout(rooms(1, 100, 99));
  EXPECT_EQ(g.count, 2);
  EXPECT_EQ(g.side, 199);
  EXPECT_EQ(wall_cells(g), 1);
  EXPECT_TRUE(wall(g, 99, 99));
  const std::vector<CellRect> doors{
      {99, 0, 100, 99}, {99, 100, 100, 199}, {0, 99, 99, 100}, {100, 99, 199, 100}};
  EXPECT_EQ(g.openings, doors);
  const Generated<2> m = generate2(rooms(1, 100, 99));
  ASSERT_EQ(m.boxes.size(), 1u);
  EXPECT_EQ(m.boxes[0].min, Vec2(99, 99));
  EXPECT_EQ(m.boxes[0].max, Vec2(100, 100));
  EXPECT_EQ(m.occupied_fraction, 1.0 / (199.0 * 199.0));
  EXPECT_EQ(m.start, Vec2(49.5, 49.5));
  EXPECT_EQ(m.goal, Vec2(149.5, 149.5));
}

// 2 x 2 rooms with 3-cell doors: the walls are column 99 and row 99 minus one door per wall
// segment, each door 3 cells along its segment.
TEST(RoomsMap, TwoByTwoWallsAreTheLinesMinusOneDoorPerSegment) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const GridLayout g = grid_layout(rooms(seed, 100, 3));
    ASSERT_EQ(g.side, 199);
    ASSERT_EQ(g.openings.size(), 4u);
    // Segment k: vertical wall below/above the crossing, then horizontal left/right.
    const CellRect segments[4] = {
        {99, 0, 100, 99}, {99, 100, 100, 199}, {0, 99, 99, 100}, {100, 99, 199, 100}};
    std::vector<std::uint8_t> expected(std::size_t(199) * 199, 0);
    for (int k = 0; k < 199; ++k) expected[std::size_t(k) * 199 + 99] = expected[99 * 199 + k] = 1;
    for (int k = 0; k < 4; ++k) {
      const CellRect& d = g.openings[std::size_t(k)];
      const CellRect& s = segments[k];
      EXPECT_TRUE(d.x0 >= s.x0 && d.x1 <= s.x1 && d.y0 >= s.y0 && d.y1 <= s.y1) << k;
      EXPECT_EQ(d.area(), 3) << k;
      EXPECT_EQ(k < 2 ? d.y1 - d.y0 : d.x1 - d.x0, 3) << k;
      for (int y = d.y0; y < d.y1; ++y)
        for (int x = d.x0; x < d.x1; ++x) expected[std::size_t(y) * 199 + x] = 0;
    }
    EXPECT_EQ(g.cells, expected) << "seed " << seed;
    const Generated<2> m = generate2(rooms(seed, 100, 3));
    EXPECT_EQ(m.occupied_fraction, double(4 * 99 + 1 - 12) / (199.0 * 199.0));
  }
}

TEST(RoomsMap, DefaultsAtScaleOneAreFourByFourRoomsWithTwentyFourDoors) {
  const GridLayout g = grid_layout(rooms());
  EXPECT_EQ(g.count, 4);
  EXPECT_EQ(g.pitch, 40);
  EXPECT_EQ(g.side, 159);
  EXPECT_EQ(g.openings.size(), 24u);
  for (const CellRect& d : g.openings) EXPECT_EQ(d.area(), 3);
  EXPECT_EQ(g.start, Vec2(19.5, 19.5));
  EXPECT_EQ(g.goal, Vec2(139.5, 139.5));
  // The start room's free square [0, 39]^2 has no wall cell.
  for (int y = 0; y < 39; ++y)
    for (int x = 0; x < 39; ++x) ASSERT_FALSE(wall(g, x, y));
  EXPECT_EQ(grid_layout(rooms(1, 40, 3, 2.0)).count, 8);
  EXPECT_EQ(grid_layout(rooms(1, 40, 3, 0.5)).count, 2);
}

// A body of radius 1 passes the 3-cell doors; one of radius 1.6 (diameter 3.2) cannot.
TEST(RoomsMap, DoorsPassABodyOfRadiusROnly) {
  for (std::uint64_t seed : {1u, 7u}) {
    const Generated<2> m = generate2(rooms(seed));
    const auto grid = ClearanceGrid2::from_boxes(m.world.bounds(), m.boxes, fine());
    EXPECT_EQ(grid.surely_connected(m.start, m.goal, 1.0), Reach::Connected);
    EXPECT_EQ(grid.possibly_connected(m.start, m.goal, 1.6), Reach::Disconnected);
    EXPECT_EQ(m.start_clear_radius, 19.5);
  }
}

// ---- maze ----

// From the cells alone: the maze cells with each hall contracted to one node and the open wall
// segments between them form a spanning tree; the walls are one cell thick and the posts stand.
void expect_perfect_maze(const GridLayout& g) {
  const int n = g.count, p = g.pitch, w = g.width, h = g.hall;
  ASSERT_EQ(p, w + 1);
  auto hall_of = [&](int i, int j) {
    if (i < h && j < h) return 0;
    if (i >= n - h && j >= n - h) return 1;
    return -1;
  };
  std::vector<int> node(std::size_t(n) * n);
  int nodes = 2;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int hall = hall_of(i, j);
      node[std::size_t(j) * n + i] = hall >= 0 ? hall : nodes++;
    }
  std::vector<int> parent(static_cast<std::size_t>(nodes));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[std::size_t(a)] != a) a = parent[std::size_t(a)];
    return a;
  };
  int edges = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      for (const bool right : {true, false}) {
        if ((right && i + 1 == n) || (!right && j + 1 == n)) continue;
        int open = 0;
        for (int k = 0; k < w; ++k)
          open += right ? !wall(g, i * p + w, j * p + k) : !wall(g, i * p + k, j * p + w);
        ASSERT_TRUE(open == 0 || open == w) << "partly open wall at cell " << i << "," << j;
        const int a = node[std::size_t(j) * n + i];
        const int b = node[std::size_t(j + !right) * n + i + right];
        if (a == b) {
          EXPECT_EQ(open, w) << "wall inside a hall at " << i << "," << j;
          continue;
        }
        if (open == 0) continue;
        ++edges;
        EXPECT_NE(find(a), find(b)) << "cycle through " << i << "," << j;
        parent[std::size_t(find(a))] = find(b);
      }
      // The post at the upper-right corner of the cell stands unless inside a hall.
      const bool in_one_hall = hall_of(i, j) >= 0 && hall_of(i, j) == hall_of(i + 1, j + 1);
      if (i + 1 < n && j + 1 < n && !in_one_hall) {
        EXPECT_TRUE(wall(g, i * p + w, j * p + w)) << i << "," << j;
      }
    }
  EXPECT_EQ(edges, nodes - 1);
  for (int k = 0; k < nodes; ++k) EXPECT_EQ(find(k), find(0));
}

TEST(MazeMap, IsAPerfectMazeWithHalls) {
  for (std::uint64_t seed : {1u, 2u, 3u, 30u}) expect_perfect_maze(grid_layout(maze(seed)));
  expect_perfect_maze(grid_layout(maze(5, 5, 1)));  // no hall: single cells
  expect_perfect_maze(grid_layout(maze(6, 4, 12, 0.5)));
}

TEST(MazeMap, DefaultsAtScaleOne) {
  const GridLayout g = grid_layout(maze());
  EXPECT_EQ(g.pitch, 4);
  EXPECT_EQ(g.hall, 10);
  EXPECT_EQ(g.count, 40);
  EXPECT_EQ(g.side, 159);
  EXPECT_EQ(g.start, Vec2(19.5, 19.5));
  EXPECT_EQ(g.goal, Vec2(139.5, 139.5));
  // 1600 cells, two halls of 100: 1402 nodes, 1401 open wall segments of 3 cells.
  EXPECT_EQ(g.openings.size(), 1401u);
  for (const CellRect& o : g.openings) EXPECT_EQ(o.area(), 3);
  for (int y = 0; y < 39; ++y)
    for (int x = 0; x < 39; ++x) {
      ASSERT_FALSE(wall(g, x, y));
      ASSERT_FALSE(wall(g, 120 + x, 120 + y));
    }
  // One-cell hall: the start is the centre of the lower-left corridor cell.
  const GridLayout c = grid_layout(maze(1, 5, 1));
  EXPECT_EQ(c.hall, 1);
  EXPECT_EQ(c.count, 27);  // round(160 / 6)
  EXPECT_EQ(c.start, Vec2(2.5, 2.5));
  // The halls need two hall widths and two cells: scale 0.5 would give 20 cells.
  EXPECT_EQ(grid_layout(maze(1, 3, 40, 0.5)).count, 22);
}

TEST(MazeMap, CorridorsPassABodyOfRadiusROnly) {
  for (std::uint64_t seed : {1u, 4u}) {
    const Generated<2> m = generate2(maze(seed));
    const auto grid = ClearanceGrid2::from_boxes(m.world.bounds(), m.boxes, fine());
    EXPECT_EQ(grid.surely_connected(m.start, m.goal, 1.0), Reach::Connected);
    EXPECT_EQ(grid.possibly_connected(m.start, m.goal, 1.6), Reach::Disconnected);
  }
}

// ---- both ----

TEST(GridMaps, SeededAndDeterministic) {
  for (const GeneratorDef& d : {rooms(5), maze(5)}) {
    const GridLayout a = grid_layout(d), b = grid_layout(d);
    EXPECT_EQ(a.cells, b.cells);
    EXPECT_EQ(a.openings, b.openings);
    GeneratorDef other = d;
    other.seed = 6;
    EXPECT_NE(grid_layout(other).cells, a.cells) << d.name;
    const Generated<2> g = generate2(d);
    const Generated<2> again = generate2(d);
    ASSERT_EQ(g.boxes.size(), again.boxes.size());
    for (std::size_t k = 0; k < g.boxes.size(); ++k) {
      EXPECT_EQ(g.boxes[k].min, again.boxes[k].min);
      EXPECT_EQ(g.boxes[k].max, again.boxes[k].max);
    }
    EXPECT_EQ(g.world.obstacles().size(), g.boxes.size());
    std::int64_t walls = 0;
    for (const auto c : a.cells) walls += c;
    EXPECT_EQ(g.occupied_fraction, double(walls) / (double(a.side) * a.side));
    // Integer corners, inside the bounds.
    for (const Aabb2& box : g.boxes)
      for (int k = 0; k < 2; ++k) {
        EXPECT_EQ(box.min[k], std::floor(box.min[k]));
        EXPECT_EQ(box.max[k], std::floor(box.max[k]));
        EXPECT_GE(box.min[k], 0.0);
        EXPECT_LE(box.max[k], double(a.side));
      }
  }
}

TEST(GridMaps, FrameMatchesTheGeneratedMap) {
  for (const GeneratorDef& d : {rooms(2, 30, 5, 1.5), maze(2, 4, 20, 1.2)}) {
    const Generated<2> g = generate2(d);
    const BuiltinFrame f = builtin_frame(d);
    EXPECT_EQ(f.start, (std::vector<double>{g.start.x(), g.start.y()}));
    EXPECT_EQ(f.goal, (std::vector<double>{g.goal.x(), g.goal.y()}));
    EXPECT_EQ(f.R, 10.0);
    EXPECT_EQ(f.r, 1.0);
    EXPECT_EQ(f.start_clear, g.start.x());
  }
  const BuiltinFrame byname = builtin_frame(*find_builtin("maze"), 1.0);
  EXPECT_EQ(byname.start, (std::vector<double>{19.5, 19.5}));
  EXPECT_EQ(byname.start_clear, 19.5);
}

TEST(GridMaps, BadOptionsAreGeneratorErrors) {
  auto issue = [](const GeneratorDef& d) {
    try {
      generate(d);
    } catch (const GeneratorError& e) {
      return e.issue;
    }
    return GeneratorIssue::ChecksFailed;  // not thrown: never expected below
  };
  EXPECT_EQ(issue(rooms(1, 40, 2)), GeneratorIssue::BadOption);
  EXPECT_EQ(issue(rooms(1, 40, 40)), GeneratorIssue::BadOption);
  EXPECT_EQ(issue(rooms(1, 3, 3)), GeneratorIssue::BadOption);
  EXPECT_EQ(issue(maze(1, 2)), GeneratorIssue::BadOption);
  EXPECT_EQ(issue(maze(1, 3, 0)), GeneratorIssue::BadOption);
  EXPECT_EQ(issue(maze(1, 3, 40, 4.5)), GeneratorIssue::BadScale);
  EXPECT_EQ(grid_def_problem(rooms(1, 40, 40)).value(),
            "door: expected an integer in [3, 39] (room - 1 at most), got 40");
  EXPECT_FALSE(grid_def_problem(rooms()).has_value());
}

}  // namespace
}  // namespace ripsnav
