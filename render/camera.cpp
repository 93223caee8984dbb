#include "render/camera.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace ripsnav::render {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                        const Eigen::Vector3d& up) {
  const Eigen::Vector3d f = (target - eye).normalized();
  Eigen::Vector3d s = f.cross(up);
  if (s.norm() < 1e-12) s = f.cross(Eigen::Vector3d(0, 1, 0));  // looking straight down
  s.normalize();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4d perspective(double fov_y, double aspect, double znear, double zfar) {
  const double t = 1.0 / std::tan(fov_y / 2);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (zfar + znear) / (znear - zfar);
  m(2, 3) = 2 * zfar * znear / (znear - zfar);
  m(3, 2) = -1;
  return m;
}

}  // namespace

std::array<double, 2> Camera::project(const P3& p) const {
  const Eigen::Vector4d c = view_proj() * Eigen::Vector4d(p[0], p[1], p[2], 1.0);
  if (!(c[3] > 0)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan};
  }
  const double nx = c[0] / c[3], ny = c[1] / c[3];
  return {(nx + 1) * 0.5 * width, (1 - ny) * 0.5 * height};
}

Camera ortho_camera(const Rect2& r, int width, int height, double zmin, double zmax) {
  Camera cam;
  cam.width = width;
  cam.height = height;
  const double w = std::max(r.xmax - r.xmin, 1e-9), h = std::max(r.ymax - r.ymin, 1e-9);
  cam.px_per_unit = std::min(width / w, height / h);
  const double half_w = 0.5 * width / cam.px_per_unit, half_h = 0.5 * height / cam.px_per_unit;
  const double cx = 0.5 * (r.xmin + r.xmax), cy = 0.5 * (r.ymin + r.ymax);
  // view = identity, looking down -z: proj maps [cx +- half_w] x [cy +- half_h] to NDC and the
  // z range (padded) to depth, higher z nearer.
  const double zc = 0.5 * (zmin + zmax), zh = std::max(0.55 * (zmax - zmin), 1e-6) + 1.0;
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = 1 / half_w;
  m(0, 3) = -cx / half_w;
  m(1, 1) = 1 / half_h;
  m(1, 3) = -cy / half_h;
  m(2, 2) = -1 / zh;
  m(2, 3) = zc / zh;
  cam.proj = m;
  return cam;
}

Rect2 fit_rect(const Scene& s, Fit fit) {
  Rect2 r;
  if (fit == Fit::Team) {
    r = {s.team_min[0] - s.team_margin, s.team_min[1] - s.team_margin,
         s.team_max[0] + s.team_margin, s.team_max[1] + s.team_margin};
  } else {
    r = {s.bounds_min[0], s.bounds_min[1], s.bounds_max[0], s.bounds_max[1]};
  }
  const double pad = 0.03 * std::max(r.xmax - r.xmin, r.ymax - r.ymin);
  return {r.xmin - pad, r.ymin - pad, r.xmax + pad, r.ymax + pad};
}

Camera orbit_camera(const Scene& s, const Orbit& o, int width, int height) {
  Camera cam;
  cam.width = width;
  cam.height = height;
  cam.perspective = true;
  const Eigen::Vector3d lo(s.bounds_min[0], s.bounds_min[1], s.bounds_min[2]);
  const Eigen::Vector3d hi(s.bounds_max[0], s.bounds_max[1], s.bounds_max[2]);
  const Eigen::Vector3d target = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * (hi - lo).norm(), 1e-6);
  const double aspect = double(width) / double(height);
  const double fov_y = o.fov_y_deg * kDeg;
  const double half_fov = std::min(fov_y / 2, std::atan(std::tan(fov_y / 2) * aspect));
  const double dist = o.distance > 0 ? o.distance : 1.02 * radius / std::sin(half_fov);
  const double az = o.azimuth_deg * kDeg, el = o.elevation_deg * kDeg;
  const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  cam.view = look_at(target + dist * dir, target, Eigen::Vector3d(0, 0, 1));
  const double znear = std::max(dist - 1.5 * radius, 0.01 * dist);
  const double zfar = dist + 1.5 * radius;
  cam.proj = perspective(fov_y, aspect, znear, zfar);
  return cam;
}

}  // namespace ripsnav::render
