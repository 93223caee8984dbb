// Embree-backed line of sight. Why it is exact although Embree is single precision:
//
//  * Scenes. The static scene holds the obstacles: in 2D every boundary edge becomes a vertical
//    quad spanning z in [-Z, Z] (Z = world scale, so the z-extent never drowns in round-off) and
//    rays run in z = 0; in 3D the obstacle triangles. The robot scene (a second scene, rebuilt
//    alone by update_robots; RTC_BUILD_QUALITY_MEDIUM measured faster overall than LOW/DYNAMIC
//    for 10k robots) holds one SPHERE_POINT of radius r + m per robot. A query traces the static
//    scene (RTC_BUILD_QUALITY_HIGH) first, then the robot scene; both are RTC_SCENE_FLAG_ROBUST.
//  * No false "blocked". Every hit goes through a filter function that re-checks it exactly
//    (segments_intersect / segment_meets_triangle / compare_point_segment_distance <= r) and
//    rejects it otherwise, so traversal continues; robots excluded by id (the endpoints) are
//    rejected too (tnear alone would not skip the sphere the ray starts in).
//  * No false "clear". Float round-off (~ulp of the world scale) can make Embree miss a touching
//    primitive only when the segment passes within that round-off of a primitive's boundary.
//    Those places are padded by m >> round-off: in 2D a cross of two vertical quads (half-length
//    1.5 m, same geometry as the edges, so still one BVH) at every vertex, in 3D round curves of
//    radius m along triangle edges plus spheres at vertices; robot spheres get radius r + m; the
//    ray is extended by 4m at both ends. A hit on padding is re-checked exactly against the real
//    primitives it stands for. What padding cannot cover is a segment endpoint within a few m of
//    a primitive (the crossing then sits at the very end of the ray, or the whole ray lies in a
//    padded sphere). Such endpoints are flagged exactly (obstacle within 4m, other robot centre
//    within r + 6m, or outside the box |x_i| <= scale that m is relative to) and their "clear"
//    answers are confirmed by the exact grid tests of clearance.hpp and PointGrid. A "blocked"
//    answer never needs confirmation.
#include "geometry/sensing.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"
#include "geometry/sensing_static.hpp"

namespace ripsnav {
namespace {

using sensing_detail::embree_device;
using sensing_detail::Mode;
using sensing_detail::QueryContext;
using sensing_detail::QueryData;
using sensing_detail::round_up;


bool excluded(std::span<const int> exclude, int id) {
  return std::find(exclude.begin(), exclude.end(), id) != exclude.end();
}

Vec3 lift(const Vec2& p) { return {p[0], p[1], 0.0}; }
Vec3 lift(const Vec3& p) { return p; }

enum Flag : std::uint8_t { kNearObstacle = 1, kNearBody = 2 };

}  // namespace

template <int D>
struct SensingScene<D>::Impl {
  const WorldOf<D>* world = nullptr;
  double r = 0, m = 0;
  double body_cell = 0;  // SensingDef::range's cell, or 0: PointGrid's bounding-box cell
  bool rebuild_every = false;
  // Largest |coordinate| of the world (and r): float round-off is ~ulp(2 scale) for anything a
  // segment between points within the scale box can touch.
  double scale = 1;
  std::shared_ptr<const sensing_detail::SensingStatics<D>> statics;  // shared per (world, m)
  RTCScene robots = nullptr;
  RTCGeometry robot_geom = nullptr;
  std::size_t robot_capacity = 0;
  // The robot scene is not rebuilt after an update that moved few robots: the queries that
  // follow are few (the edges near the movers), and each decides the bodies with the exact grid
  // test that the robot scene only accelerates (same answers). Rebuilt when many moved, or on
  // demand (ensure_robot_scene).
  bool robots_stale = false;
  std::vector<Vec<D>> centres;
  PointGrid<D> bodies;  // over `centres`
  std::vector<std::uint8_t> flags;
  std::vector<Vec<D>> changed;           // update(): old and new centres of the movers
  std::vector<std::uint8_t> refresh;     // update(): endpoints whose flags are recomputed
  std::vector<std::uint32_t> near;

  Impl(const WorldOf<D>& w, double radius, const SensingDef& def) : world(&w), r(radius) {
    RIPSNAV_ASSERT(std::isfinite(radius) && radius >= 0, "robot radius must be finite and >= 0");
    RIPSNAV_ASSERT(def.margin_rel >= 1e-6 && def.margin_rel <= 1e-2, "margin_rel out of range");
    RIPSNAV_ASSERT(std::isfinite(def.range) && def.range >= 0, "range must be finite and >= 0");
    body_cell = def.range > 0 ? std::max(4 * radius, def.range / 4) : 0;
    rebuild_every = def.rebuild_every_update;
    scale = std::max(sensing_detail::world_scale(w), radius);
    m = def.margin_rel * scale;
    statics = sensing_detail::SensingStatics<D>::shared(w, scale, m);
    robots = rtcNewScene(embree_device());
    rtcSetSceneFlags(robots, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(robots, RTC_BUILD_QUALITY_MEDIUM);
    rtcCommitScene(robots);
  }
  ~Impl() {
    if (robot_geom) rtcReleaseGeometry(robot_geom);
    if (robots) rtcReleaseScene(robots);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;


  // ---- filters ----

  static void filter_robot(const RTCFilterFunctionNArguments* args) {
    const auto& self = *static_cast<const Impl*>(args->geometryUserPtr);
    const QueryData<D>& q = sensing_detail::query_of<D>(args);
    for (unsigned i = 0; i < args->N; ++i) {
      if (args->valid[i] == 0) continue;
      const int k = static_cast<int>(RTCHitN_primID(args->hit, args->N, i));
      if (excluded(q.exclude, k)) {
        args->valid[i] = 0;
      } else if (q.mode == Mode::Exact &&
                 compare_point_segment_distance<D>(self.centres[k], q.a, q.b, self.r) ==
                     Sign::Positive) {
        args->valid[i] = 0;
      }
    }
  }

  // ---- robots ----

  // Endpoint flags depend on the obstacles and on the bodies within r + 6m, so after a step that
  // moved few robots only the movers and the robots near a mover's old or new centre are
  // re-flagged (PointGrid::candidates is a superset, so nothing that changed is missed).
  void update(std::span<const Vec<D>> positions) {
    for (const Vec<D>& p : positions) RIPSNAV_ASSERT(p.allFinite(), "non-finite robot position");
    const std::size_t n = positions.size();
    const bool incremental = n == centres.size() && flags.size() == n;
    changed.clear();
    if (incremental) {
      for (std::size_t k = 0; k < n; ++k) {
        if (positions[k] == centres[k]) continue;
        changed.push_back(centres[k]);
        changed.push_back(positions[k]);
      }
    }
    centres.assign(positions.begin(), positions.end());
    if (body_cell > 0) bodies.build(centres, body_cell);
    else bodies.build(centres);
    const bool few = !rebuild_every && incremental && changed.size() * 4 < n;
    if (few) robots_stale = true;
    else ensure_robot_scene(true);
    refresh.assign(n, few ? 0 : 1);
    if (!refresh.empty() && refresh[0] == 0) {
      for (const Vec<D>& q : changed) {
        bodies.candidates(q, q, r + 6 * m, near);
        for (const std::uint32_t k : near) refresh[k] = 1;
      }
    } else {
      flags.assign(n, 0);
    }
    const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(dynamic, 256) if (count > 2048)
    for (std::ptrdiff_t i = 0; i < count; ++i) {
      if (!refresh[static_cast<std::size_t>(i)]) continue;
      const int self_id[1] = {static_cast<int>(i)};
      flags[i] = endpoint_flags(centres[i], self_id);
    }
  }

  std::uint8_t endpoint_flags(const Vec<D>& p, std::span<const int> exclude) const {
    // Beyond the scale box round-off can exceed m: decide such segments exactly.
    if (p.cwiseAbs().maxCoeff() > scale) return kNearObstacle | kNearBody;
    std::uint8_t f = 0;
    if (!point_clear_of_obstacles(*world, p, 4 * m)) f |= kNearObstacle;
    if (!bodies.segment_clear(p, p, exclude, r + 6 * m)) f |= kNearBody;
    return f;
  }

  void ensure_robot_scene(bool force) {
    if (!force && !robots_stale) return;
    update_robot_scene();
    robots_stale = false;
  }

  void update_robot_scene() {
    const std::size_t n = centres.size();
    if (n == 0) {
      if (robot_geom) {
        rtcDetachGeometry(robots, 0);
        rtcReleaseGeometry(robot_geom);
        robot_geom = nullptr;
        robot_capacity = 0;
      }
      rtcCommitScene(robots);
      return;
    }
    if (!robot_geom) {
      robot_geom = rtcNewGeometry(embree_device(), RTC_GEOMETRY_TYPE_SPHERE_POINT);
      rtcSetGeometryUserData(robot_geom, this);
      rtcSetGeometryOccludedFilterFunction(robot_geom, &filter_robot);
      rtcAttachGeometryByID(robots, robot_geom, 0);
    }
    float* v = nullptr;
    if (n != robot_capacity) {
      v = static_cast<float*>(
          rtcSetNewGeometryBuffer(robot_geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 16, n));
      robot_capacity = n;
    } else {
      v = static_cast<float*>(rtcGetGeometryBufferData(robot_geom, RTC_BUFFER_TYPE_VERTEX, 0));
    }
    const float radius = round_up(r + m);
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 p = lift(centres[k]);
      for (int i = 0; i < 3; ++i) v[4 * k + i] = static_cast<float>(p[i]);
      v[4 * k + 3] = radius;
    }
    rtcUpdateGeometryBuffer(robot_geom, RTC_BUFFER_TYPE_VERTEX, 0);
    rtcCommitGeometry(robot_geom);
    rtcCommitScene(robots);
  }

  // ---- queries ----

  // The segment extended by 4m at both ends (covers hits on padding next to an end); the
  // origin moves back because Embree wants tnear >= 0.
  RTCRay make_ray(const Vec<D>& a, const Vec<D>& b) const {
    const Vec<D> d = b - a;
    const double ext = 4 * m / d.norm();
    const Vec3 o = lift(Vec<D>(a - ext * d));
    const Vec3 dir = lift(d);
    RTCRay ray;
    ray.org_x = static_cast<float>(o[0]);
    ray.org_y = static_cast<float>(o[1]);
    ray.org_z = static_cast<float>(o[2]);
    ray.dir_x = static_cast<float>(dir[0]);
    ray.dir_y = static_cast<float>(dir[1]);
    ray.dir_z = static_cast<float>(dir[2]);
    ray.tnear = 0.0f;
    ray.tfar = round_up(1.0 + 2.0 * ext);
    ray.time = 0.0f;
    ray.mask = ~0u;
    ray.id = 0;
    ray.flags = 0;
    return ray;
  }

  static bool occluded(RTCScene scene, RTCRay ray, const QueryData<D>& q) {
    QueryContext qc;
    rtcInitIntersectContext(&qc.ctx);
    qc.data = &q;
    rtcOccluded1(scene, &qc.ctx, &ray);
    return ray.tfar < 0.0f;  // Embree sets tfar = -inf on occlusion
  }

  bool visible(const Vec<D>& a, const Vec<D>& b, std::span<const int> exclude,
               std::uint8_t endpoint_flag_bits) const {
    // A segment shorter than the padding is cheap to decide exactly (and its float direction
    // could underflow).
    if (!((b - a).norm() > m))
      return !segment_touches_obstacle(*world, a, b) && !bodies.segment_touches(a, b, exclude, r);
    const QueryData<D> q{a, b, exclude, Mode::Exact};
    const RTCRay ray = make_ray(a, b);
    if (occluded(statics->scene, ray, q)) return false;
    if ((endpoint_flag_bits & kNearObstacle) && segment_touches_obstacle(*world, a, b))
      return false;
    if (centres.empty()) return true;
    if (robots_stale) return !bodies.segment_touches(a, b, exclude, r);
    if (occluded(robots, ray, q)) return false;
    if ((endpoint_flag_bits & kNearBody) && bodies.segment_touches(a, b, exclude, r)) return false;
    return true;
  }

  bool line_of_sight(int i, int j) const {
    const int n = static_cast<int>(centres.size());
    RIPSNAV_ASSERT(i >= 0 && j >= 0 && i < n && j < n && i != j, "bad robot pair");
    const int lo = std::min(i, j), hi = std::max(i, j);
    const int ex[2] = {lo, hi};
    return visible(centres[lo], centres[hi], ex, flags[lo] | flags[hi]);
  }

  bool baseline_occluded(int i, int j) const {
    const int lo = std::min(i, j), hi = std::max(i, j);
    const int ex[2] = {lo, hi};
    const QueryData<D> q{centres[lo], centres[hi], ex, Mode::Baseline};
    if (!((q.b - q.a).norm() > m)) return true;
    const RTCRay ray = make_ray(q.a, q.b);
    return occluded(statics->scene, ray, q) || occluded(robots, ray, q);
  }
};

template <int D>
SensingScene<D>::SensingScene(const WorldOf<D>& world, double robot_radius, const SensingDef& def)
    : impl_(std::make_unique<Impl>(world, robot_radius, def)) {}
template <int D>
SensingScene<D>::~SensingScene() = default;
template <int D>
SensingScene<D>::SensingScene(SensingScene&&) noexcept = default;
template <int D>
SensingScene<D>& SensingScene<D>::operator=(SensingScene&&) noexcept = default;

template <int D>
void SensingScene<D>::update_robots(std::span<const Vec<D>> positions) {
  impl_->update(positions);
}
template <int D>
int SensingScene<D>::robot_count() const {
  return static_cast<int>(impl_->centres.size());
}
template <int D>
double SensingScene<D>::robot_radius() const {
  return impl_->r;
}
template <int D>
double SensingScene<D>::margin() const {
  return impl_->m;
}
template <int D>
const WorldOf<D>& SensingScene<D>::world() const {
  return *impl_->world;
}
template <int D>
std::span<const std::uint8_t> SensingScene<D>::endpoint_flags() const {
  return impl_->flags;
}
template <int D>
const PointGrid<D>& SensingScene<D>::bodies() const {
  return impl_->bodies;
}

template <int D>
bool SensingScene<D>::line_of_sight(int i, int j) const {
  return impl_->line_of_sight(i, j);
}

template <int D>
bool SensingScene<D>::visible(const Vec<D>& a, const Vec<D>& b,
                              std::span<const int> exclude) const {
  RIPSNAV_ASSERT(a.allFinite() && b.allFinite(), "non-finite query point");
  const std::uint8_t f = impl_->endpoint_flags(a, exclude) | impl_->endpoint_flags(b, exclude);
  return impl_->visible(a, b, exclude, f);
}

namespace {
// Decides every edge into its own slot (no shared writes, so any thread count gives the same).
template <class Keep>
void decide_edges(std::span<const Edge> edges, int n, const Keep& keep,
                  std::vector<std::uint8_t>& slot) {
  const std::ptrdiff_t count = static_cast<std::ptrdiff_t>(edges.size());
  for (const Edge& e : edges)
    RIPSNAV_ASSERT(e[0] >= 0 && e[1] >= 0 && e[0] < n && e[1] < n && e[0] != e[1], "bad edge");
  slot.assign(edges.size(), 0);
#pragma omp parallel for schedule(dynamic, 64) if (count > 256)
  for (std::ptrdiff_t k = 0; k < count; ++k) slot[k] = keep(edges[k]) ? 1 : 0;
}

std::vector<Edge> kept(std::span<const Edge> edges, const std::vector<std::uint8_t>& slot) {
  std::vector<Edge> out;
  for (std::size_t k = 0; k < edges.size(); ++k)
    if (slot[k]) out.push_back(edges[k]);
  return out;
}
}  // namespace

template <int D>
void SensingScene<D>::sensing_flags(std::span<const Edge> edges,
                                    std::vector<std::uint8_t>& los) const {
  const Impl& s = *impl_;
  decide_edges(
      edges, robot_count(), [&](const Edge& e) { return s.line_of_sight(e[0], e[1]); }, los);
}

template <int D>
std::vector<Edge> SensingScene<D>::sensing_edges(std::span<const Edge> comm_edges) const {
  std::vector<std::uint8_t> slot;
  sensing_flags(comm_edges, slot);
  return kept(comm_edges, slot);
}

template <int D>
void SensingScene<D>::motion_clear_flags(std::span<const Edge> edges,
                                         std::vector<std::uint8_t>& clear) const {
  const Impl& s = *impl_;
  decide_edges(
      edges, robot_count(),
      [&](const Edge& e) {
        const int lo = std::min(e[0], e[1]), hi = std::max(e[0], e[1]);
        return swept_clear(*s.world, s.centres[lo], s.centres[hi], s.r);
      },
      clear);
}

template <int D>
std::vector<Edge> SensingScene<D>::motion_clear_edges(std::span<const Edge> edges) const {
  std::vector<std::uint8_t> slot;
  motion_clear_flags(edges, slot);
  return kept(edges, slot);
}

template <int D>
std::size_t SensingScene<D>::baseline_occluded_count(std::span<const Edge> edges) const {
  impl_->ensure_robot_scene(false);  // the baseline traces robots in Embree only
  const Impl& s = *impl_;
  std::vector<std::uint8_t> slot;
  decide_edges(
      edges, robot_count(), [&](const Edge& e) { return s.baseline_occluded(e[0], e[1]); }, slot);
  return static_cast<std::size_t>(std::count(slot.begin(), slot.end(), 1));
}

template class SensingScene<2>;
template class SensingScene<3>;

}  // namespace ripsnav
