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

namespace ripsnav {
namespace {

void on_embree_error(void*, RTCError code, const char* what) {
  std::fprintf(stderr, "ripsnav: internal error: Embree error %d: %s\n", static_cast<int>(code),
               what ? what : "");
  std::abort();
}

// One device per process with its error callback registered once; never released, because
// scenes may outlive any owner we could give it.
RTCDevice embree_device() {
  static const RTCDevice device = [] {
    RTCDevice d = rtcNewDevice(nullptr);
    RIPSNAV_ASSERT(d != nullptr, "rtcNewDevice failed");
    rtcSetDeviceErrorFunction(d, on_embree_error, nullptr);
    for (RTCDeviceProperty p : {RTC_DEVICE_PROPERTY_FILTER_FUNCTION_SUPPORTED,
                                RTC_DEVICE_PROPERTY_QUAD_GEOMETRY_SUPPORTED,
                                RTC_DEVICE_PROPERTY_TRIANGLE_GEOMETRY_SUPPORTED,
                                RTC_DEVICE_PROPERTY_POINT_GEOMETRY_SUPPORTED,
                                RTC_DEVICE_PROPERTY_CURVE_GEOMETRY_SUPPORTED})
      RIPSNAV_ASSERT(rtcGetDeviceProperty(d, p) != 0, "Embree lacks a required feature");
    return d;
  }();
  return device;
}

float round_up(double x) {
  float f = static_cast<float>(x);
  if (static_cast<double>(f) < x) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

enum class Mode : std::uint8_t { Exact, Baseline };

template <int D>
struct QueryData {
  Vec<D> a, b;
  std::span<const int> exclude;
  Mode mode = Mode::Exact;
};

// Embree hands the filters a pointer to `ctx`; being the first member of a standard-layout
// struct, it converts back to the enclosing QueryContext.
struct QueryContext {
  RTCIntersectContext ctx;
  const void* data;
};

bool excluded(std::span<const int> exclude, int id) {
  return std::find(exclude.begin(), exclude.end(), id) != exclude.end();
}

Vec3 lift(const Vec2& p) { return {p[0], p[1], 0.0}; }
Vec3 lift(const Vec3& p) { return p; }

double world_scale(const World2& w) {
  double s = std::max(w.bounds().min.cwiseAbs().maxCoeff(), w.bounds().max.cwiseAbs().maxCoeff());
  for (const Segment2& seg : w.segments())
    s = std::max({s, seg.a.cwiseAbs().maxCoeff(), seg.b.cwiseAbs().maxCoeff()});
  return std::max(1.0, s);
}
double world_scale(const World3& w) {
  double s = std::max(w.bounds().min.cwiseAbs().maxCoeff(), w.bounds().max.cwiseAbs().maxCoeff());
  for (const Triangle3& t : w.triangles())
    for (const Vec3& v : t) s = std::max(s, v.cwiseAbs().maxCoeff());
  return std::max(1.0, s);
}

// CSR adjacency lists.
struct Csr {
  std::vector<std::uint32_t> offsets{0};
  std::vector<std::uint32_t> items;
  std::span<const std::uint32_t> operator[](std::uint32_t k) const {
    return {items.data() + offsets[k], items.data() + offsets[k + 1]};
  }
};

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
  RTCScene statics = nullptr;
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
  std::vector<std::uint32_t> prev_segment;  // 2D: the segment ending where segment s starts
  // 3D padding primitives -> the triangles they stand for.
  std::vector<Vec3> vertices3;
  std::vector<std::array<std::uint32_t, 2>> edges3;
  Csr vertex_tris, edge_tris;

  Impl(const WorldOf<D>& w, double radius, const SensingDef& def) : world(&w), r(radius) {
    RIPSNAV_ASSERT(std::isfinite(radius) && radius >= 0, "robot radius must be finite and >= 0");
    RIPSNAV_ASSERT(def.margin_rel >= 1e-6 && def.margin_rel <= 1e-2, "margin_rel out of range");
    RIPSNAV_ASSERT(std::isfinite(def.range) && def.range >= 0, "range must be finite and >= 0");
    body_cell = def.range > 0 ? std::max(4 * radius, def.range / 4) : 0;
    rebuild_every = def.rebuild_every_update;
    scale = std::max(world_scale(w), radius);
    m = def.margin_rel * scale;
    RTCDevice dev = embree_device();
    statics = rtcNewScene(dev);
    rtcSetSceneFlags(statics, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(statics, RTC_BUILD_QUALITY_HIGH);
    build_static(w);
    rtcCommitScene(statics);
    robots = rtcNewScene(dev);
    rtcSetSceneFlags(robots, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(robots, RTC_BUILD_QUALITY_MEDIUM);
    rtcCommitScene(robots);
  }
  ~Impl() {
    if (robot_geom) rtcReleaseGeometry(robot_geom);
    if (robots) rtcReleaseScene(robots);
    if (statics) rtcReleaseScene(statics);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void attach(RTCGeometry g, RTCFilterFunctionN filter) {
    rtcSetGeometryUserData(g, this);
    rtcSetGeometryOccludedFilterFunction(g, filter);
    rtcCommitGeometry(g);
    rtcAttachGeometry(statics, g);
    rtcReleaseGeometry(g);
  }

  // ---- static scene ----

  // 2D: one quad geometry (one BVH): quads [0, S) are the edges, quads S + 2s and S + 2s + 1 a
  // cross of two vertical quads (arms of half-length 1.5 m along x and y) at the first vertex
  // of segment s. A ray passing within m of a vertex meets one arm at an angle >= 45 degrees.
  void build_static(const World2& w) {
    const auto& segs = w.segments();
    if (segs.empty()) return;
    const float z = static_cast<float>(scale);
    const double arm = 1.5 * m;
    const std::size_t n = segs.size();
    prev_segment.resize(n);
    for (std::size_t s = 0; s < n; ++s) {
      const Polygon& poly = w.obstacles()[segs[s].obstacle];
      const std::size_t ring =
          segs[s].ring == 0 ? poly.outer.size() : poly.holes[segs[s].ring - 1].size();
      prev_segment[s] = static_cast<std::uint32_t>(segs[s].index == 0 ? s + ring - 1 : s - 1);
    }
    RTCGeometry quads = rtcNewGeometry(embree_device(), RTC_GEOMETRY_TYPE_QUAD);
    auto* qv = static_cast<float*>(
        rtcSetNewGeometryBuffer(quads, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, 12 * n));
    auto* qi = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(quads, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, 16, 3 * n));
    auto put = [&](std::size_t q, const Vec2& p0, const Vec2& p1) {
      const float x0 = static_cast<float>(p0[0]), y0 = static_cast<float>(p0[1]);
      const float x1 = static_cast<float>(p1[0]), y1 = static_cast<float>(p1[1]);
      const float quad[12] = {x0, y0, -z, x1, y1, -z, x1, y1, z, x0, y0, z};
      std::copy(quad, quad + 12, qv + 12 * q);
      for (int k = 0; k < 4; ++k) qi[4 * q + k] = static_cast<unsigned>(4 * q + k);
    };
    for (std::size_t s = 0; s < n; ++s) {
      const Vec2& v = segs[s].a;
      put(s, v, segs[s].b);
      put(n + 2 * s, v - Vec2(arm, 0), v + Vec2(arm, 0));
      put(n + 2 * s + 1, v - Vec2(0, arm), v + Vec2(0, arm));
    }
    attach(quads, &filter_segment);
  }

  void build_static(const World3& w) {
    const auto& tris = w.triangles();
    if (tris.empty()) return;
    const float pad = round_up(m);
    RTCDevice dev = embree_device();
    index_mesh(tris);

    RTCGeometry mesh = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* tv = static_cast<float*>(rtcSetNewGeometryBuffer(mesh, RTC_BUFFER_TYPE_VERTEX, 0,
                                                           RTC_FORMAT_FLOAT3, 12, 3 * tris.size()));
    auto* ti = static_cast<unsigned*>(
        rtcSetNewGeometryBuffer(mesh, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, tris.size()));
    for (std::size_t t = 0; t < tris.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        for (int i = 0; i < 3; ++i) tv[9 * t + 3 * k + i] = static_cast<float>(tris[t][k][i]);
        ti[3 * t + k] = static_cast<unsigned>(3 * t + k);
      }

    RTCGeometry curves = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_ROUND_LINEAR_CURVE);
    auto* ev = static_cast<float*>(rtcSetNewGeometryBuffer(
        curves, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 16, 2 * edges3.size()));
    auto* ei = static_cast<unsigned*>(rtcSetNewGeometryBuffer(curves, RTC_BUFFER_TYPE_INDEX, 0,
                                                              RTC_FORMAT_UINT, 4, edges3.size()));
    for (std::size_t e = 0; e < edges3.size(); ++e) {
      for (int k = 0; k < 2; ++k) {
        const Vec3& v = vertices3[edges3[e][k]];
        float* out = ev + 8 * e + 4 * k;
        for (int i = 0; i < 3; ++i) out[i] = static_cast<float>(v[i]);
        out[3] = pad;
      }
      ei[e] = static_cast<unsigned>(2 * e);
    }

    RTCGeometry corners = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    auto* cv = static_cast<float*>(rtcSetNewGeometryBuffer(
        corners, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 16, vertices3.size()));
    for (std::size_t v = 0; v < vertices3.size(); ++v) {
      for (int i = 0; i < 3; ++i) cv[4 * v + i] = static_cast<float>(vertices3[v][i]);
      cv[4 * v + 3] = pad;
    }
    attach(mesh, &filter_triangle<1>);
    attach(curves, &filter_triangle<2>);
    attach(corners, &filter_triangle<3>);
  }

  // Distinct vertices (equal coordinates) and undirected edges, with their triangles; both
  // numbered in order of first occurrence. Sorting, not maps: a million triangles in a second.
  void index_mesh(const std::vector<Triangle3>& tris) {
    const std::size_t n = 3 * tris.size();
    auto at = [&](std::size_t i) -> const Vec3& { return tris[i / 3][i % 3]; };
    // Sorting values (not indices into the soup) keeps the sort in cache.
    struct VertexKey {
      double x, y, z;
      std::uint32_t i;
    };
    std::vector<VertexKey> vk(n);
    for (std::size_t i = 0; i < n; ++i)
      vk[i] = {at(i).x(), at(i).y(), at(i).z(), static_cast<std::uint32_t>(i)};
    std::sort(vk.begin(), vk.end(), [](const VertexKey& a, const VertexKey& b) {
      if (a.x != b.x) return a.x < b.x;
      if (a.y != b.y) return a.y < b.y;
      if (a.z != b.z) return a.z < b.z;
      return a.i < b.i;
    });
    std::vector<std::uint32_t> order(n);
    for (std::size_t k = 0; k < n; ++k) order[k] = vk[k].i;
    const std::vector<std::uint32_t> vid = first_occurrence_ids(order, [&](std::size_t k) {
      return vk[k].x == vk[k - 1].x && vk[k].y == vk[k - 1].y && vk[k].z == vk[k - 1].z;
    });
    std::vector<std::array<std::uint32_t, 2>> keys(n);
    std::vector<std::pair<std::uint64_t, std::uint32_t>> ek(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t a = vid[i], b = vid[i - i % 3 + (i % 3 + 1) % 3];
      keys[i] = {std::min(a, b), std::max(a, b)};
      ek[i] = {std::uint64_t{keys[i][0]} << 32 | keys[i][1], static_cast<std::uint32_t>(i)};
    }
    std::sort(ek.begin(), ek.end());
    for (std::size_t k = 0; k < n; ++k) order[k] = ek[k].second;
    const std::vector<std::uint32_t> eid =
        first_occurrence_ids(order, [&](std::size_t k) { return ek[k].first == ek[k - 1].first; });
    const std::uint32_t nv = n == 0 ? 0 : *std::max_element(vid.begin(), vid.end()) + 1;
    const std::uint32_t ne = n == 0 ? 0 : *std::max_element(eid.begin(), eid.end()) + 1;
    vertices3.assign(nv, Vec3::Zero());
    edges3.assign(ne, {0, 0});
    for (std::size_t i = n; i-- > 0;) vertices3[vid[i]] = at(i), edges3[eid[i]] = keys[i];
    vertex_tris = group_by(vid, nv);
    edge_tris = group_by(eid, ne);
  }

  // id[i] from `order` (indices sorted by key, ascending index among equal keys; same_as_prev(k):
  // order[k] has the key of order[k - 1]): equal keys share an id, ids ranked by the first index
  // of their key.
  template <class Same>
  static std::vector<std::uint32_t> first_occurrence_ids(const std::vector<std::uint32_t>& order,
                                                         Same same_as_prev) {
    const std::size_t n = order.size();
    std::vector<std::uint32_t> first;  // [group] its smallest index (the first of the run)
    std::vector<std::uint32_t> group(n);
    for (std::size_t k = 0; k < n; ++k) {
      if (k == 0 || !same_as_prev(k)) first.push_back(order[k]);
      group[order[k]] = static_cast<std::uint32_t>(first.size() - 1);
    }
    std::vector<std::uint32_t> by_first(first.size()), rank(first.size());
    for (std::size_t g = 0; g < first.size(); ++g) by_first[g] = static_cast<std::uint32_t>(g);
    std::sort(by_first.begin(), by_first.end(),
              [&](std::uint32_t a, std::uint32_t b) { return first[a] < first[b]; });
    for (std::size_t r = 0; r < by_first.size(); ++r)
      rank[by_first[r]] = static_cast<std::uint32_t>(r);
    for (std::uint32_t& g : group) g = rank[g];
    return group;
  }

  // Lists of triangles (index i / 3, ascending) per id.
  static Csr group_by(const std::vector<std::uint32_t>& id, std::uint32_t count) {
    Csr c;
    c.offsets.assign(count + 1, 0);
    for (std::uint32_t k : id) ++c.offsets[k + 1];
    for (std::uint32_t k = 0; k < count; ++k) c.offsets[k + 1] += c.offsets[k];
    c.items.resize(id.size());
    std::vector<std::uint32_t> next(c.offsets.begin(), c.offsets.end() - 1);
    for (std::size_t i = 0; i < id.size(); ++i) c.items[next[id[i]]++] = static_cast<std::uint32_t>(i / 3);
    return c;
  }

  // ---- filters ----

  static const QueryData<D>& query_of(const RTCFilterFunctionNArguments* args) {
    const auto* qc = reinterpret_cast<const QueryContext*>(args->context);
    return *static_cast<const QueryData<D>*>(qc->data);
  }

  // Edge quad s, or a padding quad at the vertex shared by segment s and its predecessor.
  static void filter_segment(const RTCFilterFunctionNArguments* args) {
    if constexpr (D == 2) {
      const auto& self = *static_cast<const Impl*>(args->geometryUserPtr);
      const QueryData<D>& q = query_of(args);
      const auto& segs = self.world->segments();
      const std::size_t n = segs.size();
      auto touches = [&](std::size_t s) {
        return segments_intersect(q.a, q.b, segs[s].a, segs[s].b);
      };
      for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] == 0 || q.mode == Mode::Baseline) continue;
        const std::size_t prim = RTCHitN_primID(args->hit, args->N, i);
        const std::size_t s = prim < n ? prim : (prim - n) / 2;
        const bool hit = touches(s) || (prim >= n && touches(self.prev_segment[s]));
        if (!hit) args->valid[i] = 0;
      }
    }
  }

  // Kind 1: triangle; kind 2: edge curve; kind 3: vertex sphere.
  template <int Kind>
  static void filter_triangle(const RTCFilterFunctionNArguments* args) {
    if constexpr (D == 3) {
      const auto& self = *static_cast<const Impl*>(args->geometryUserPtr);
      const QueryData<D>& q = query_of(args);
      const auto& tris = self.world->triangles();
      for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] == 0 || q.mode == Mode::Baseline) continue;
        const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
        bool touches = false;
        if (Kind == 1) {
          touches = segment_meets_triangle(q.a, q.b, tris[prim]);
        } else {
          for (std::uint32_t t : Kind == 2 ? self.edge_tris[prim] : self.vertex_tris[prim])
            if ((touches = segment_meets_triangle(q.a, q.b, tris[t]))) break;
        }
        if (!touches) args->valid[i] = 0;
      }
    }
  }

  static void filter_robot(const RTCFilterFunctionNArguments* args) {
    const auto& self = *static_cast<const Impl*>(args->geometryUserPtr);
    const QueryData<D>& q = query_of(args);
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
    if (occluded(statics, ray, q)) return false;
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
    return occluded(statics, ray, q) || occluded(robots, ray, q);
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
