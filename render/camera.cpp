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

Camera orbit_camera(const Scene& s, const Orbit& o, int width, int height, Fit fit) {
  Camera cam;
  cam.width = width;
  cam.height = height;
  cam.perspective = true;
  Eigen::Vector3d lo(s.bounds_min[0], s.bounds_min[1], s.bounds_min[2]);
  Eigen::Vector3d hi(s.bounds_max[0], s.bounds_max[1], s.bounds_max[2]);
  if (fit == Fit::Team) {
    const Eigen::Vector3d m = Eigen::Vector3d::Constant(s.team_margin);
    lo = Eigen::Vector3d(s.team_min[0], s.team_min[1], s.team_min[2]) - m;
    hi = Eigen::Vector3d(s.team_max[0], s.team_max[1], s.team_max[2]) + m;
  }
  const Eigen::Vector3d target = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * (hi - lo).norm(), 1e-6);
  const double aspect = double(width) / double(height);
  const double fov_y = o.fov_y_deg * kDeg;
  const double ty = std::tan(fov_y / 2), tx = ty * aspect;
  const double az = o.azimuth_deg * kDeg, el = o.elevation_deg * kDeg;
  const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  double dist = o.distance;
  if (!(dist > 0)) {
    // Nearest distance at which every corner of the box is inside the view (5% margin).
    Eigen::Matrix4d v = look_at(target + dir, target, Eigen::Vector3d(0, 0, 1));
    dist = 1e-6;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d c((k & 1) ? hi[0] : lo[0], (k & 2) ? hi[1] : lo[1],
                              (k & 4) ? hi[2] : lo[2]);
      const Eigen::Vector3d rel = c - target;
      const double xv = rel.dot(v.block<1, 3>(0, 0).transpose());
      const double yv = rel.dot(v.block<1, 3>(1, 0).transpose());
      const double zv = rel.dot(dir);  // towards the eye
      dist = std::max({dist, zv + 1.05 * std::abs(xv) / tx, zv + 1.05 * std::abs(yv) / ty});
    }
  }
  cam.view = look_at(target + dist * dir, target, Eigen::Vector3d(0, 0, 1));
  const double znear = std::max(dist - 1.5 * radius, 0.01 * dist);
  const double zfar = dist + 1.5 * radius;
  cam.proj = perspective(fov_y, aspect, znear, zfar);
  return cam;
}

}  // namespace ripsnav::render
