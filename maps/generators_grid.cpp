#include "maps/generators_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "geometry/assert.hpp"
#include "geometry/rng.hpp"
#include "maps/free_space.hpp"

namespace ripsnav {
namespace {

constexpr double kRobotRadius = 1.0;
constexpr double kCommRadius = 10.0;
constexpr double kCheckCell = 0.125;  // a 3-cell door keeps cells of clearance > r at this size

// The deterministic part of a grid map: sizes, start and goal.
struct Frame {
  int pitch = 0, count = 0, hall = 1, width = 0, side = 0;
  Vec2 start = Vec2::Zero(), goal = Vec2::Zero();
};

bool is_rooms(const GeneratorDef& def) { return def.name == "rooms"; }

Frame frame_of(const GeneratorDef& def) {
  Frame f;
  const double span = kGridSpan * def.scale;
  if (is_rooms(def)) {
    f.pitch = def.room;
    f.width = def.door;
    f.count = std::max(2, static_cast<int>(std::lround(span / f.pitch)));
  } else {
    f.pitch = def.corridor + 1;
    f.width = def.corridor;
    f.hall = (def.hall + f.pitch - 1) / f.pitch;
    f.count = std::max(2 * f.hall + 2, static_cast<int>(std::lround(span / f.pitch)));
  }
  f.side = f.count * f.pitch - 1;
  // The free square of a hall (or room) is hall * pitch - 1 cells wide.
  const double c = 0.5 * (f.hall * f.pitch - 1);
  f.start = Vec2(c, c);
  f.goal = Vec2(f.side - c, f.side - c);
  return f;
}

std::string source_name(const GeneratorDef& def) {
  std::ostringstream os;
  os << "builtin:" << def.name << " seed=" << def.seed << " scale=" << def.scale;
  if (is_rooms(def)) {
    os << " room=" << def.room << " door=" << def.door;
  } else {
    os << " corridor=" << def.corridor << " hall=" << def.hall;
  }
  return os.str();
}

class Cells {
 public:
  explicit Cells(int side) : side_(side), v_(std::size_t(side) * side, 0) {}
  void set(const CellRect& r, std::uint8_t value) {
    for (int y = std::max(r.y0, 0); y < std::min(r.y1, side_); ++y)
      for (int x = std::max(r.x0, 0); x < std::min(r.x1, side_); ++x)
        v_[std::size_t(y) * side_ + x] = value;
  }
  std::vector<std::uint8_t>& data() { return v_; }

 private:
  int side_;
  std::vector<std::uint8_t> v_;
};

// Walls one cell thick after every pitch - 1 free cells, on both axes.
Cells wall_grid(const Frame& f) {
  Cells c(f.side);
  for (int k = 1; k < f.count; ++k) {
    const int w = k * f.pitch - 1;
    c.set({w, 0, w + 1, f.side}, 1);
    c.set({0, w, f.side, w + 1}, 1);
  }
  return c;
}

// The wall segment between cell (i, j) and its neighbour (i + 1, j) (horizontal) or (i, j + 1),
// from offset `from` along the wall, `len` cells long.
CellRect wall_piece(const Frame& f, int i, int j, bool horizontal, int from, int len) {
  if (horizontal) {
    const int x = (i + 1) * f.pitch - 1;
    return {x, j * f.pitch + from, x + 1, j * f.pitch + from + len};
  }
  const int y = (j + 1) * f.pitch - 1;
  return {i * f.pitch + from, y, i * f.pitch + from + len, y + 1};
}

void rooms_openings(const Frame& f, Rng& rng, std::vector<CellRect>& out) {
  const int slack = f.pitch - 1 - f.width;  // door offsets 0..slack along the wall
  for (const bool horizontal : {true, false})
    for (int j = 0; j < (horizontal ? f.count : f.count - 1); ++j)
      for (int i = 0; i < (horizontal ? f.count - 1 : f.count); ++i) {
        const int u = static_cast<int>(rng.below(static_cast<std::uint64_t>(slack) + 1));
        out.push_back(wall_piece(f, i, j, horizontal, u, f.width));
      }
}

// Wilson's algorithm on the maze cells with each hall contracted to one node (node 0 the start
// hall, the root; node 1 the goal hall; then the other cells row by row).
void maze_openings(const Frame& f, Rng& rng, std::vector<CellRect>& out) {
  const int n = f.count;
  auto in_hall = [&](int i, int j, int corner) {
    const int lo = corner == 0 ? 0 : n - f.hall;
    return i >= lo && i < lo + f.hall && j >= lo && j < lo + f.hall;
  };
  std::vector<int> node(std::size_t(n) * n);
  int nodes = 2;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      node[std::size_t(j) * n + i] = in_hall(i, j, 0) ? 0 : in_hall(i, j, 1) ? 1 : nodes++;
  struct Edge {
    int a, b;  // nodes
    CellRect wall;
  };
  std::vector<Edge> edges;
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(nodes));
  for (const bool horizontal : {true, false})
    for (int j = 0; j < (horizontal ? n : n - 1); ++j)
      for (int i = 0; i < (horizontal ? n - 1 : n); ++i) {
        const int a = node[std::size_t(j) * n + i];
        const int b = node[std::size_t(j + !horizontal) * n + i + horizontal];
        if (a == b) continue;  // inside a hall
        adj[std::size_t(a)].push_back(static_cast<int>(edges.size()));
        adj[std::size_t(b)].push_back(static_cast<int>(edges.size()));
        edges.push_back({a, b, wall_piece(f, i, j, horizontal, 0, f.width)});
      }
  std::vector<std::uint8_t> in_tree(static_cast<std::size_t>(nodes), 0);
  std::vector<int> next(static_cast<std::size_t>(nodes), -1);
  in_tree[0] = 1;
  auto other = [&](int e, int u) {
    const Edge& x = edges[std::size_t(e)];
    return x.a == u ? x.b : x.a;
  };
  for (int u = 1; u < nodes; ++u) {
    for (int c = u; !in_tree[std::size_t(c)]; c = other(next[std::size_t(c)], c)) {
      const auto& a = adj[std::size_t(c)];
      next[std::size_t(c)] = a[rng.below(a.size())];
    }
    for (int c = u; !in_tree[std::size_t(c)]; c = other(next[std::size_t(c)], c)) {
      in_tree[std::size_t(c)] = 1;
      out.push_back(edges[std::size_t(next[std::size_t(c)])].wall);
    }
  }
}

std::string range_text(const char* key, int lo, int hi, int got, const char* why = "") {
  return std::string(key) + ": expected an integer in [" + std::to_string(lo) + ", " +
         std::to_string(hi) + "]" + why + ", got " + std::to_string(got);
}

}  // namespace

bool is_grid_map(std::string_view name) { return name == "rooms" || name == "maze"; }

std::optional<std::string> grid_def_problem(const GeneratorDef& def) {
  if (def.name == "rooms") {
    if (def.room < kMinDoor + 1 || def.room > kMaxRoom)
      return range_text("room", kMinDoor + 1, kMaxRoom, def.room);
    if (def.door < kMinDoor || def.door > def.room - 1)
      return range_text("door", kMinDoor, def.room - 1, def.door, " (room - 1 at most)");
  } else if (def.name == "maze") {
    if (def.corridor < kMinDoor || def.corridor > kMaxCorridor)
      return range_text("corridor", kMinDoor, kMaxCorridor, def.corridor);
    if (def.hall < 1 || def.hall > kMaxHall) return range_text("hall", 1, kMaxHall, def.hall);
  }
  return std::nullopt;
}

GridLayout grid_layout(const GeneratorDef& def) {
  RIPSNAV_ASSERT(is_grid_map(def.name), "grid_layout of a map that is not rooms or maze");
  if (const auto problem = grid_def_problem(def))
    throw GeneratorError(GeneratorIssue::BadOption, "map '" + def.name + "': " + *problem);
  const Frame f = frame_of(def);
  GridLayout g;
  g.side = f.side;
  g.pitch = f.pitch;
  g.count = f.count;
  g.hall = f.hall;
  g.width = f.width;
  g.start = f.start;
  g.goal = f.goal;
  Rng rng(Rng::mix(def.seed, 0));
  Cells cells = wall_grid(f);
  if (is_rooms(def)) {
    rooms_openings(f, rng, g.openings);
  } else {
    const int h = f.hall * f.pitch - 1;
    const int far = f.side - h;
    cells.set({0, 0, h, h}, 0);
    cells.set({far, far, f.side, f.side}, 0);
    maze_openings(f, rng, g.openings);
  }
  for (const CellRect& r : g.openings) cells.set(r, 0);
  g.cells = std::move(cells.data());
  return g;
}

BuiltinFrame grid_frame(const GeneratorDef& def) {
  const Frame f = frame_of(def);
  // The start is the centre of a free square from the bounds' corner.
  return {
      {f.start.x(), f.start.y()}, {f.goal.x(), f.goal.y()}, kCommRadius, kRobotRadius, f.start.x()};
}

Generated<2> generate_grid(const GeneratorDef& def) {
  const GridLayout g = grid_layout(def);
  const std::vector<CellRect> rects = merge_cells(g.side, g.side, g.cells);
  std::vector<Aabb2> boxes;
  std::vector<Polygon> polys;
  for (const CellRect& r : rects) {
    boxes.push_back(Aabb2{Vec2(r.x0, r.y0), Vec2(r.x1, r.y1)});
    polys.push_back(cell_rect_polygon(r, Vec2::Zero(), 1.0));
  }
  const Aabb2 bounds{Vec2::Zero(), Vec2(g.side, g.side)};
  std::int64_t walls = 0;
  for (const auto c : g.cells) walls += c != 0;
  const double area = double(g.side) * g.side;
  const double covered = union_measure(bounds, boxes);
  RIPSNAV_ASSERT(covered == double(walls), "union area disagrees with the wall cells");
  const double fraction = covered / area;
  // Distance from a point to the nearest wall box: the clear disks around start and goal.
  auto clear = [&](const Vec2& p) {
    double best = std::numeric_limits<double>::infinity();
    for (const Aabb2& b : boxes) {
      const Vec2 q = p.cwiseMax(b.min).cwiseMin(b.max);
      best = std::min(best, (q - p).norm());
    }
    return best;
  };
  FreeSpaceDef check;
  check.cell = kCheckCell;
  check.max_cells = std::size_t{1} << 25;
  const auto grid = ClearanceGrid2::from_boxes(bounds, boxes, check);
  if (grid.surely_connected(g.start, g.goal, kRobotRadius) != Reach::Connected)
    throw GeneratorError(GeneratorIssue::ChecksFailed,
                         "start and goal are not connected for a body of radius 1 in " +
                             source_name(def) + " (check grid cell " + std::to_string(grid.cell()) +
                             ")");
  World2 world = World2::create(bounds, std::move(polys), source_name(def), fraction);
  return Generated<2>{std::move(world), g.start,       g.goal,   kCommRadius,      kRobotRadius,
                      clear(g.start),   clear(g.goal), fraction, std::move(boxes), 1};
}

}  // namespace ripsnav
