// Cameras: an orthographic top-down view fitted to a rectangle (2D) and a perspective orbit camera
// (3D). A Camera maps world points to pixels; the tests use project() to find where things land.
#pragma once
#include <Eigen/Core>
#include <array>

#include "render/scene.hpp"

namespace ripsnav::render {

struct Camera {
  int width = 0, height = 0;  // output pixels
  bool perspective = false;
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d proj = Eigen::Matrix4d::Identity();
  double px_per_unit = 1;  // orthographic only: pixels per world unit

  Eigen::Matrix4d view_proj() const { return proj * view; }
  // Image coordinates of a world point: x to the right, y down, pixel (i, j) covers
  // [i, i+1) x [j, j+1). Points behind a perspective camera return NaN.
  std::array<double, 2> project(const P3& p) const;
};

// Top-down orthographic camera showing at least [min, max] (x, y), centred, aspect kept.
struct Rect2 {
  double xmin = 0, ymin = 0, xmax = 1, ymax = 1;
};
// [zmin, zmax]: the depth range kept (3D scenes seen from above).
Camera ortho_camera(const Rect2& r, int width, int height, double zmin = -1, double zmax = 1);

// The scene's bounds (world) or its team box grown by the team margin (team), with a small
// relative margin so that nothing touches the image border.
enum class Fit : std::uint8_t { World, Team };
Rect2 fit_rect(const Scene& s, Fit fit);

struct Orbit {
  double azimuth_deg = -60;   // around +z, from +x
  double elevation_deg = 30;  // above the xy plane
  double distance = 0;        // from the target; <= 0: the nearest that shows the whole box
  double fov_y_deg = 40;
};
// Looks at the centre of the world's bounds (Fit::World) or of the team's box grown by the team
// margin (Fit::Team); +z is up.
Camera orbit_camera(const Scene& s, const Orbit& o, int width, int height, Fit fit = Fit::World);

}  // namespace ripsnav::render
