#include "maps/rect_merge.hpp"

#include <utility>

#include "geometry/assert.hpp"

namespace ripsnav {
namespace {

struct Grid {
  int w, h;
  std::span<const std::uint8_t> cells;
  std::vector<std::uint8_t> covered;
  bool open(int x, int y) const {
    const std::size_t i = static_cast<std::size_t>(y) * w + x;
    return cells[i] != 0 && covered[i] == 0;
  }
  bool row_open(int x0, int x1, int y) const {
    for (int x = x0; x < x1; ++x)
      if (!open(x, y)) return false;
    return true;
  }
  bool col_open(int x, int y0, int y1) const {
    for (int y = y0; y < y1; ++y)
      if (!open(x, y)) return false;
    return true;
  }
};

CellRect grow_right_then_up(const Grid& g, int x, int y) {
  int x1 = x + 1;
  while (x1 < g.w && g.open(x1, y)) ++x1;
  int y1 = y + 1;
  while (y1 < g.h && g.row_open(x, x1, y1)) ++y1;
  return {x, y, x1, y1};
}

CellRect grow_up_then_right(const Grid& g, int x, int y) {
  int y1 = y + 1;
  while (y1 < g.h && g.open(x, y1)) ++y1;
  int x1 = x + 1;
  while (x1 < g.w && g.col_open(x1, y, y1)) ++x1;
  return {x, y, x1, y1};
}

}  // namespace

std::vector<CellRect> merge_cells(int width, int height, std::span<const std::uint8_t> cells) {
  RIPSNAV_ASSERT(width >= 0 && height >= 0, "negative grid size");
  RIPSNAV_ASSERT(cells.size() == static_cast<std::size_t>(width) * height, "grid size mismatch");
  Grid g{width, height, cells, std::vector<std::uint8_t>(cells.size(), 0)};
  std::vector<CellRect> out;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      if (!g.open(x, y)) continue;
      const CellRect a = grow_right_then_up(g, x, y);
      const CellRect b = grow_up_then_right(g, x, y);
      const CellRect r = b.area() > a.area() ? b : a;
      for (int yy = r.y0; yy < r.y1; ++yy)
        for (int xx = r.x0; xx < r.x1; ++xx)
          g.covered[static_cast<std::size_t>(yy) * width + xx] = 1;
      out.push_back(r);
    }
  return out;
}

std::vector<std::uint8_t> rasterize(int width, int height, std::span<const CellRect> rects) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(width) * height, 0);
  for (const CellRect& r : rects) {
    RIPSNAV_ASSERT(0 <= r.x0 && r.x0 < r.x1 && r.x1 <= width, "rectangle outside grid");
    RIPSNAV_ASSERT(0 <= r.y0 && r.y0 < r.y1 && r.y1 <= height, "rectangle outside grid");
    for (int y = r.y0; y < r.y1; ++y)
      for (int x = r.x0; x < r.x1; ++x) ++out[static_cast<std::size_t>(y) * width + x];
  }
  return out;
}

Polygon cell_rect_polygon(const CellRect& r, const Vec2& origin, double resolution) {
  auto X = [&](int x) { return origin.x() + x * resolution; };
  auto Y = [&](int y) { return origin.y() + y * resolution; };
  Polygon p;
  p.outer = {Vec2(X(r.x0), Y(r.y0)), Vec2(X(r.x1), Y(r.y0)), Vec2(X(r.x1), Y(r.y1)),
             Vec2(X(r.x0), Y(r.y1))};
  return p;
}

GridWorld grid_to_world(int width, int height, std::span<const std::uint8_t> cells,
                        const Vec2& origin, double resolution, std::string source) {
  const std::vector<CellRect> rects = merge_cells(width, height, cells);
  std::int64_t blocked = 0;
  for (const CellRect& r : rects) blocked += r.area();
  std::vector<Polygon> polys;
  polys.reserve(rects.size());
  for (const CellRect& r : rects) polys.push_back(cell_rect_polygon(r, origin, resolution));
  Aabb2 bounds;
  bounds.min = origin;
  bounds.max = Vec2(origin.x() + width * resolution, origin.y() + height * resolution);
  const double fraction =
      cells.empty() ? 0.0 : static_cast<double>(blocked) / static_cast<double>(cells.size());
  return {World2::create(bounds, std::move(polys), std::move(source), fraction), rects.size(),
          blocked};
}

}  // namespace ripsnav
