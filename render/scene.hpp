// A backend-neutral description of one frame: what to draw, in world coordinates, already styled.
// scene_builder.hpp fills it from a run folder; gl_renderer.hpp draws it (the split of MuJoCo's
// mjv_updateScene / mjr_render). Nothing here knows about OpenGL or about the planner.
//
// 2D scenes live in the plane z = 0. Draw order is fixed by the renderer (obstacles, goal,
// simplices, lines, arrows, balls, markers, text), so the order inside each list only matters
// between translucent items of the same list.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace ripsnav::render {

// sRGB bytes; a is the opacity (255 = opaque).
struct Color {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
  friend bool operator==(const Color&, const Color&) = default;
};

using P2 = std::array<float, 2>;
using P3 = std::array<float, 3>;

enum class RobotRole : std::uint8_t { Idle, OnPath, Head, Tail, Failed };
inline constexpr int kNumRoles = 5;
const char* to_string(RobotRole r);

struct Palette {
  Color background{250, 250, 250, 255};
  Color obstacle{78, 84, 96, 255};
  Color obstacle_mesh{168, 174, 186, 255};  // 3D obstacles (shaded, so lighter)
  Color obstacle_edge{40, 44, 52, 255};
  Color goal_fill{46, 160, 67, 56};
  Color goal_edge{30, 120, 50, 255};
  Color comm_edge{150, 160, 175, 110};      // communication only (line of sight blocked)
  Color sensing_edge{90, 100, 120, 200};    // communication and line of sight
  Color simplex{70, 130, 220, 40};          // 2-simplices (2D), tetrahedra faces (3D)
  Color fence{240, 140, 20, 255};           // fence simplices
  Color fence_face{240, 140, 20, 48};       // 3D fence triangles
  Color frontier_fence{220, 30, 120, 255};  // the fence the frontier node was built on
  Color frontier{220, 30, 120, 255};
  Color frontier_outline{255, 255, 255, 255};
  Color arrow{200, 60, 20, 230};
  std::array<Color, kNumRoles> robot{{
      {31, 119, 180, 255},   // idle
      {255, 150, 30, 255},   // on path
      {214, 39, 40, 255},    // head
      {148, 103, 189, 255},  // tail
      {140, 140, 140, 255},  // failed
  }};
  Color robot_outline{30, 30, 36, 255};
  Color grid{200, 204, 212, 255};
  Color text{20, 20, 24, 255};
  Color text_box{255, 255, 255, 200};
};

// A robot body: a disk in 2D views, a shaded sphere in 3D views.
struct Ball {
  P3 c{};
  float radius = 0;  // world units (the renderer enforces a minimum size in pixels)
  Color fill;
  Color outline;         // 2D only
  bool crossed = false;  // drawn with an X (failed robots)
};

// A line of constant width in pixels (edges, fences, obstacle outlines, grid).
struct Line {
  P3 a{}, b{};
  Color color;
  float width_px = 1;
};

struct Triangle {
  std::array<P3, 3> v{};
  Color color;
};

// Screen-space arrow from `from` to `to` (a robot's move), head size in pixels.
struct Arrow {
  P3 from{}, to{};
  Color color;
  float width_px = 2;
  float head_px = 9;
};

enum class MarkerShape : std::uint8_t { Diamond, Ring };

// A marker of constant pixel size, drawn on top of everything (frontier node).
struct Marker {
  P3 c{};
  MarkerShape shape = MarkerShape::Diamond;
  float size_px = 9;  // half-diagonal of the diamond / radius of the ring
  Color fill;
  Color outline;
};

// A region of world radius (goal): a translucent disk in 2D, a translucent sphere in 3D.
struct Region {
  P3 c{};
  float radius = 0;
  Color fill;
  Color edge;  // 2D outline
};

struct Scene {
  int dim = 2;  // of the world: 2 draws polygon obstacles, 3 draws meshes
  P3 bounds_min{}, bounds_max{};
  P3 team_min{}, team_max{};  // bounding box of the active robots' centres
  float team_margin = 0;      // world units to keep around the team when fitting to it
  Color background;

  // 2D obstacles: rings (outer CCW, holes CW) filled with the non-zero winding rule, so the
  // union of overlapping polygons and their holes come out right without triangulation.
  std::vector<std::vector<P2>> obstacle_rings;
  Color obstacle_fill;  // 2D fill and 3D mesh colour
  Color obstacle_edge;
  float obstacle_edge_px = 1;  // 2D outline width, 0 for none
  // 3D obstacles: a triangle soup, shaded (flat normals, lit from both sides).
  std::vector<Triangle> obstacle_triangles;

  std::vector<Region> regions;
  std::vector<Triangle> triangles;  // translucent simplices
  std::vector<Line> lines;
  std::vector<Arrow> arrows;
  std::vector<Ball> balls;
  std::vector<Marker> markers;
  std::vector<std::string> overlay;  // text lines at the top left
  Color text;
  Color text_box;
};

}  // namespace ripsnav::render
