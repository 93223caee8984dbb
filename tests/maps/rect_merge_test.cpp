#include "maps/rect_merge.hpp"

#include <gtest/gtest.h>

#include <random>

namespace ripsnav {
namespace {

// Rows listed top to bottom as they read, converted to the y-up cell layout.
std::vector<std::uint8_t> grid_from_rows(const std::vector<std::string>& rows) {
  const int h = static_cast<int>(rows.size());
  const int w = static_cast<int>(rows[0].size());
  std::vector<std::uint8_t> cells(static_cast<std::size_t>(w) * h);
  for (int r = 0; r < h; ++r)
    for (int x = 0; x < w; ++x)
      cells[static_cast<std::size_t>(h - 1 - r) * w + x] = rows[r][x] == '#';
  return cells;
}

TEST(RectMerge, HandBuiltLShapeAndTies) {
  // y2: #..#   y1: ##..   y0: ###.
  const auto cells = grid_from_rows({"#..#", "##..", "###."});
  const auto rects = merge_cells(4, 3, cells);
  const std::vector<CellRect> expected = {{0, 0, 3, 1}, {0, 1, 2, 2}, {0, 2, 1, 3}, {3, 2, 4, 3}};
  EXPECT_EQ(rects, expected);
}

TEST(RectMerge, PrefersTheLargerCandidate) {
  // A tall column next to a short row: up-then-right gives 2x3 = 6 > right-then-up 3x1 = 3.
  const auto cells = grid_from_rows({"##.", "##.", "###"});
  const auto rects = merge_cells(3, 3, cells);
  const std::vector<CellRect> expected = {{0, 0, 2, 3}, {2, 0, 3, 1}};
  EXPECT_EQ(rects, expected);
}

TEST(RectMerge, EmptyAndFull) {
  EXPECT_TRUE(merge_cells(5, 4, std::vector<std::uint8_t>(20, 0)).empty());
  const auto full = merge_cells(5, 4, std::vector<std::uint8_t>(20, 1));
  ASSERT_EQ(full.size(), 1u);
  EXPECT_EQ(full[0], (CellRect{0, 0, 5, 4}));
  EXPECT_TRUE(merge_cells(0, 0, {}).empty());
}

TEST(RectMerge, RandomGridsAreCoveredExactlyOnce) {
  std::mt19937 rng(20240611);
  for (int trial = 0; trial < 300; ++trial) {
    const int w = 1 + static_cast<int>(rng() % 40), h = 1 + static_cast<int>(rng() % 30);
    const double density = (rng() % 100) / 100.0;
    std::bernoulli_distribution bit(density);
    std::vector<std::uint8_t> cells(static_cast<std::size_t>(w) * h);
    std::int64_t blocked = 0;
    for (auto& c : cells) blocked += (c = bit(rng));
    const auto rects = merge_cells(w, h, cells);
    EXPECT_EQ(rasterize(w, h, rects), cells) << "trial " << trial;
    std::int64_t area = 0;
    for (const auto& r : rects) area += r.area();
    EXPECT_EQ(area, blocked);
    EXPECT_LE(static_cast<std::int64_t>(rects.size()), blocked);
    EXPECT_EQ(merge_cells(w, h, cells), rects);  // deterministic
  }
}

TEST(RectMerge, PolygonCoordinatesAreCcwAndShared) {
  const Polygon p = cell_rect_polygon({1, 2, 3, 5}, Vec2(10, -4), 0.5);
  ASSERT_EQ(p.outer.size(), 4u);
  EXPECT_EQ(p.outer[0], Vec2(10.5, -3));
  EXPECT_EQ(p.outer[1], Vec2(11.5, -3));
  EXPECT_EQ(p.outer[2], Vec2(11.5, -1.5));
  EXPECT_EQ(p.outer[3], Vec2(10.5, -1.5));
  // The neighbour to the right starts exactly where this one ends, even with inexact res.
  const Polygon a = cell_rect_polygon({0, 0, 3, 1}, Vec2(0.3, 0.7), 0.1);
  const Polygon b = cell_rect_polygon({3, 0, 4, 1}, Vec2(0.3, 0.7), 0.1);
  EXPECT_EQ(a.outer[1], b.outer[0]);
  EXPECT_EQ(a.outer[2], b.outer[3]);
}

TEST(RectMerge, GridToWorld) {
  const auto cells = grid_from_rows({"#..#", "##..", "###."});
  const GridWorld gw = grid_to_world(4, 3, cells, Vec2(1, 2), 0.5, "test");
  EXPECT_EQ(gw.rectangles, 4u);
  EXPECT_EQ(gw.blocked_cells, 7);
  EXPECT_EQ(gw.world.obstacles().size(), 4u);
  EXPECT_EQ(gw.world.bounds().min, Vec2(1, 2));
  EXPECT_EQ(gw.world.bounds().max, Vec2(3, 3.5));
  ASSERT_TRUE(gw.world.occupied_fraction().has_value());
  EXPECT_EQ(*gw.world.occupied_fraction(), 7.0 / 12.0);
  EXPECT_EQ(gw.world.source(), "test");
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x) {
      const Vec2 centre(1 + 0.5 * x + 0.25, 2 + 0.5 * y + 0.25);
      EXPECT_EQ(gw.world.locate(centre) == PointLocation::Inside, cells[y * 4 + x] != 0)
          << x << "," << y;
    }
  // A point on the shared edge of two merged rectangles is on their boundaries.
  EXPECT_EQ(gw.world.locate(Vec2(1.25, 2.5)), PointLocation::Boundary);
}

}  // namespace
}  // namespace ripsnav
