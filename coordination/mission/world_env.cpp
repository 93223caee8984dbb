#include "coordination/mission/world_env.hpp"

#include <algorithm>
#include <cmath>

namespace ripsnav {
namespace {

double point_segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double L = ab.squaredNorm();
  const double t = L > 0 ? std::clamp((p - a).dot(ab) / L, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

// Closest point on a triangle (Voronoi-region walk), doubles: reporting only.
double point_triangle_distance(const Vec3& p, const Triangle3& t) {
  const Vec3 &a = t[0], &b = t[1], &c = t[2];
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double den = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * den) + ac * (vc * den))).norm();
}

double nearest_obstacle(const World2& w, const Vec2& p, double cap, std::vector<std::uint32_t>& ids) {
  if (w.in_obstacle(p)) return 0.0;
  w.segments_near(Aabb2{p - Vec2::Constant(cap), p + Vec2::Constant(cap)}, ids);
  double best = cap;
  for (const auto id : ids) {
    const Segment2& s = w.segments()[id];
    best = std::min(best, point_segment_distance(p, s.a, s.b));
  }
  return best;
}

double nearest_obstacle(const World3& w, const Vec3& p, double cap, std::vector<std::uint32_t>& ids) {
  if (w.in_obstacle(p)) return 0.0;
  w.triangles_near(Aabb3{p - Vec3::Constant(cap), p + Vec3::Constant(cap)}, ids);
  double best = cap;
  for (const auto id : ids) best = std::min(best, point_triangle_distance(p, w.triangles()[id]));
  return best;
}

}  // namespace

template <int D>
WorldEnvironment<D>::WorldEnvironment(const WorldOf<D>& world, double robot_radius, double R)
    : world_(world), r_(robot_radius), R_(R), scene_(world, robot_radius, SensingDef{.range = R}) {}

template <int D>
bool WorldEnvironment<D>::body_fits(const Vec<D>& p) const {
  return inside_shrunk_bounds<D>(world_.bounds(), p, r_) && point_clear_of_obstacles(world_, p, r_);
}

template <int D>
bool WorldEnvironment<D>::swept_clear(const Vec<D>& a, const Vec<D>& b) const {
  return ripsnav::swept_clear(world_, a, b, r_);
}

template <int D>
bool WorldEnvironment<D>::sight_clear(const Vec<D>& a, const Vec<D>& b) const {
  return !segment_touches_obstacle(world_, a, b);
}

template <int D>
void WorldEnvironment<D>::sensing(std::span<const Vec<D>> pos,
                                  std::span<const std::array<int, 2>> edges,
                                  std::vector<std::uint8_t>& los) {
  scene_.update_robots(pos);
  const std::vector<Edge> kept = scene_.sensing_edges(edges);
  // sensing_edges keeps the input order, so one merge pass marks the kept ones.
  los.assign(edges.size(), 0);
  std::size_t k = 0;
  for (std::size_t e = 0; e < edges.size() && k < kept.size(); ++e) {
    if (edges[e] == kept[k]) {
      los[e] = 1;
      ++k;
    }
  }
}

template <int D>
double WorldEnvironment<D>::clearance(const Vec<D>& p) const {
  const auto& b = world_.bounds();
  double best = 2 * R_;
  for (int d = 0; d < D; ++d) best = std::min({best, p[d] - b.min[d], b.max[d] - p[d]});
  thread_local std::vector<std::uint32_t> ids;
  return std::min(best, nearest_obstacle(world_, p, 2 * R_, ids));
}

template class WorldEnvironment<2>;
template class WorldEnvironment<3>;

}  // namespace ripsnav
