#include "maps/movingai.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "maps/input_error.hpp"
#include "maps/rect_merge.hpp"
#include "test_util.hpp"

namespace ripsnav {
namespace {

using test::expect_error;

const std::string kDir = std::string(RIPSNAV_TEST_DATA) + "/movingai/";

// The obstacles must be rectangles on cell corners; rasterize them back into map-row order.
std::vector<std::uint8_t> rasterize_world(const MovingAiMap& m, const Vec2& origin, double res) {
  std::vector<CellRect> rects;
  for (const Polygon& p : m.world.obstacles()) {
    EXPECT_TRUE(p.holes.empty());
    EXPECT_EQ(p.outer.size(), 4u);
    Vec2 lo = p.outer[0], hi = p.outer[0];
    for (const Vec2& v : p.outer) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    const Vec2 a = (lo - origin) / res, b = (hi - origin) / res;
    EXPECT_EQ(a, a.array().round().matrix());
    EXPECT_EQ(b, b.array().round().matrix());
    rects.push_back({static_cast<int>(a.x()), static_cast<int>(a.y()), static_cast<int>(b.x()),
                     static_cast<int>(b.y())});
  }
  const int w = m.grid.width, h = m.grid.height;
  const auto up = rasterize(w, h, rects);
  std::vector<std::uint8_t> rows(up.size());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      rows[static_cast<std::size_t>(h - 1 - y) * w + x] = up[static_cast<std::size_t>(y) * w + x];
  return rows;
}

double polygon_area(const Polygon& p) {
  double a = 0;
  for (std::size_t i = 0; i < p.outer.size(); ++i) {
    const Vec2& u = p.outer[i];
    const Vec2& v = p.outer[(i + 1) % p.outer.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return a / 2;
}

TEST(MovingAi, Den520dIsNotSquare) {
  const Vec2 origin(10, -4);
  const double res = 0.5;
  const MovingAiMap m = load_movingai(kDir + "den520d.map", {res, origin});
  EXPECT_EQ(m.grid.width, 256);
  EXPECT_EQ(m.grid.height, 257);
  // Cells checked against the file by hand: row 10 starts "@@@...@TTT", its first '.' is at
  // column 124; row 200 reads "@@TTTT.....".
  EXPECT_TRUE(m.grid.is_blocked(0, 0));      // '@'
  EXPECT_TRUE(m.grid.is_blocked(128, 128));  // 'T'
  EXPECT_TRUE(m.grid.is_blocked(24, 10));    // 'T'
  EXPECT_TRUE(m.grid.is_blocked(123, 10));
  EXPECT_FALSE(m.grid.is_blocked(124, 10));  // '.'
  EXPECT_TRUE(m.grid.is_blocked(5, 200));    // 'T'
  EXPECT_FALSE(m.grid.is_blocked(6, 200));   // '.'
  EXPECT_TRUE(m.grid.is_blocked(255, 256));

  // 29707 'T' + 7907 '@'.
  constexpr std::int64_t kBlocked = 29707 + 7907;
  EXPECT_EQ(m.blocked_cells, kBlocked);
  std::int64_t count = 0;
  for (auto b : m.grid.blocked) count += b;
  EXPECT_EQ(count, kBlocked);
  double area = 0;
  for (const Polygon& p : m.world.obstacles()) area += polygon_area(p);
  EXPECT_EQ(area, kBlocked * res * res);
  EXPECT_EQ(rasterize_world(m, origin, res), m.grid.blocked);

  EXPECT_EQ(m.rectangles, m.world.obstacles().size());
  EXPECT_LT(m.rectangles, 2000u);  // merged: far fewer than 37614 cells
  EXPECT_EQ(m.world.bounds().min, origin);
  EXPECT_EQ(m.world.bounds().max, Vec2(10 + 128, -4 + 128.5));
  EXPECT_EQ(*m.world.occupied_fraction(), static_cast<double>(kBlocked) / (256.0 * 257.0));

  // Cell (col, row) centre in world coordinates.
  auto centre = [&](int col, int row) {
    return Vec2(origin.x() + (col + 0.5) * res, origin.y() + (256 - row + 0.5) * res);
  };
  EXPECT_EQ(m.world.locate(centre(124, 10)), PointLocation::Outside);
  EXPECT_EQ(m.world.locate(centre(123, 10)), PointLocation::Inside);
  EXPECT_EQ(m.world.locate(centre(6, 200)), PointLocation::Outside);
  EXPECT_EQ(m.world.locate(centre(5, 200)), PointLocation::Inside);
  for (int row = 0; row < 257; row += 7)
    for (int col = 0; col < 256; col += 5)
      EXPECT_EQ(m.world.in_obstacle(centre(col, row)), m.grid.is_blocked(col, row));
}

TEST(MovingAi, TunnelHasNoTypeLineAndNoFinalNewline) {
  const MovingAiMap m = load_movingai(kDir + "tunnel.map");
  EXPECT_EQ(m.grid.width, 4);
  EXPECT_EQ(m.grid.height, 6);
  const char* rows[] = {".TTT", "....", ".TTT", ".TTT", ".TTT", ".TTT"};
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(m.grid.is_blocked(c, r), rows[r][c] == 'T');
  EXPECT_EQ(m.blocked_cells, 15);
  EXPECT_EQ(m.world.bounds().max, Vec2(4, 6));
  EXPECT_EQ(m.world.locate(Vec2(1.5, 5.5)), PointLocation::Inside);   // row 0, col 1
  EXPECT_EQ(m.world.locate(Vec2(1.5, 4.5)), PointLocation::Outside);  // row 1
  EXPECT_EQ(m.world.locate(Vec2(0.5, 0.5)), PointLocation::Outside);  // row 5, col 0
  // Three T columns over rows 2..5 and row 0: the merge needs exactly two rectangles.
  EXPECT_EQ(m.rectangles, 2u);
  EXPECT_EQ(rasterize_world(m, Vec2::Zero(), 1.0), m.grid.blocked);
}

TEST(MovingAi, Random32) {
  const MovingAiMap m = load_movingai(kDir + "random-32-32-10.map");
  EXPECT_EQ(m.grid.width, 32);
  EXPECT_EQ(m.grid.height, 32);
  EXPECT_EQ(m.blocked_cells, 102);
  // Row 0: ".......@.........@@.......@.....", row 1: ".....................@...@.....@"
  EXPECT_FALSE(m.grid.is_blocked(0, 0));
  EXPECT_TRUE(m.grid.is_blocked(7, 0));
  EXPECT_TRUE(m.grid.is_blocked(17, 0));
  EXPECT_TRUE(m.grid.is_blocked(18, 0));
  EXPECT_FALSE(m.grid.is_blocked(19, 0));
  EXPECT_TRUE(m.grid.is_blocked(21, 1));
  EXPECT_TRUE(m.grid.is_blocked(31, 1));
  EXPECT_EQ(rasterize_world(m, Vec2::Zero(), 1.0), m.grid.blocked);
  double area = 0;
  for (const Polygon& p : m.world.obstacles()) area += polygon_area(p);
  EXPECT_EQ(area, 102.0);
}

TEST(MovingAi, AllCellCharactersAndCrlf) {
  const MovingAiMap m =
      parse_movingai("type octile\r\nwidth 7\r\nheight 1\r\nmap\r\n.GS@OTW\r\n\r\n", "crlf.map");
  const bool expected[] = {false, false, false, true, true, true, true};
  for (int c = 0; c < 7; ++c) EXPECT_EQ(m.grid.is_blocked(c, 0), expected[c]) << c;
  EXPECT_EQ(m.rectangles, 1u);
}

TEST(MovingAi, Errors) {
  auto err = [](const char* text) { return expect_error([&] { parse_movingai(text, "t.map"); }); };
  InputError e = err("type octile\nheight 3\nwidth 2\nmap\n..\n..\n");
  EXPECT_EQ(e.line, 7);
  EXPECT_NE(e.message.find("truncated"), std::string::npos) << e.what();

  e = err("type octile\nheight x\nwidth 2\nmap\n..\n");
  EXPECT_EQ(e.line, 2);
  EXPECT_EQ(e.col, 8);

  e = err("type tile\nheight 1\nwidth 2\nmap\n..\n");
  EXPECT_EQ(e.line, 1);
  EXPECT_NE(e.message.find("octile"), std::string::npos);

  e = err("height 1\nmap\n..\n");
  EXPECT_EQ(e.line, 2);
  EXPECT_NE(e.message.find("width"), std::string::npos);

  e = err("height 1\nwidth 2\nlegend x\nmap\n..\n");
  EXPECT_EQ(e.line, 3);

  e = err("height 2\nwidth 3\nmap\n...\n..\n");
  EXPECT_EQ(e.line, 5);
  EXPECT_EQ(e.col, 3);
  EXPECT_NE(e.message.find("3 cells"), std::string::npos);

  e = err("height 2\nwidth 3\nmap\n...\n....\n");
  EXPECT_EQ(e.line, 5);
  EXPECT_EQ(e.col, 4);

  e = err("height 2\nwidth 3\nmap\n...\n...\n...\n");  // one row too many
  EXPECT_EQ(e.line, 6);
  EXPECT_NE(e.message.find("more"), std::string::npos);

  e = err("height 2\nwidth 3\nmap\n...\n.x.\n");
  EXPECT_EQ(e.line, 5);
  EXPECT_EQ(e.col, 2);
  EXPECT_NE(e.message.find("'x'"), std::string::npos);

  e = err("height 20000\nwidth 3\nmap\n");
  EXPECT_EQ(e.line, 1);
  EXPECT_NE(e.message.find("16384"), std::string::npos);

  e = err("height 16384\nwidth 16384\nmap\n");  // each side fine, too many cells
  EXPECT_EQ(e.line, 1);
  EXPECT_NE(e.message.find("limit"), std::string::npos);

  e = err("height 0\nwidth 3\nmap\n");
  EXPECT_EQ(e.line, 1);

  e = err("height 1\nheight 1\n");
  EXPECT_EQ(e.line, 2);

  e = err("");
  EXPECT_EQ(e.line, 1);
  EXPECT_NE(e.message.find("empty"), std::string::npos);

  e = err("height 1\nwidth 1\n");
  EXPECT_EQ(e.line, 3);
  EXPECT_EQ(std::string(e.what()), "t.map:3: file ends before the 'map' line");

  e = expect_error([] { load_movingai(kDir + "does-not-exist.map"); });
  EXPECT_EQ(e.line, 0);
  EXPECT_EQ(e.file, kDir + "does-not-exist.map");

  e = expect_error([] {
    parse_movingai("height 1\nwidth 1\nmap\n.\n", "r.map", {0.0, Vec2::Zero()});
  });
  EXPECT_NE(e.message.find("resolution"), std::string::npos);
}

}  // namespace
}  // namespace ripsnav
