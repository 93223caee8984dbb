#include "geometry/sensing_static.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <tuple>

#include "geometry/assert.hpp"
#include "geometry/clearance.hpp"
#include "geometry/predicates.hpp"

namespace ripsnav::sensing_detail {
namespace {

void on_embree_error(void*, RTCError code, const char* what) {
  std::fprintf(stderr, "ripsnav: internal error: Embree error %d: %s\n", static_cast<int>(code),
               what ? what : "");
  std::abort();
}

}  // namespace

// Never released, because scenes may outlive any owner we could give it.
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

namespace {

// id[i] from `order` (indices sorted by key, ascending index among equal keys; same_as_prev(k):
// order[k] has the key of order[k - 1]): equal keys share an id, ids ranked by the first index
// of their key.
template <class Same>
std::vector<std::uint32_t> first_occurrence_ids(const std::vector<std::uint32_t>& order,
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
Csr group_by(const std::vector<std::uint32_t>& id, std::uint32_t count) {
  Csr c;
  c.offsets.assign(count + 1, 0);
  for (std::uint32_t k : id) ++c.offsets[k + 1];
  for (std::uint32_t k = 0; k < count; ++k) c.offsets[k + 1] += c.offsets[k];
  c.items.resize(id.size());
  std::vector<std::uint32_t> next(c.offsets.begin(), c.offsets.end() - 1);
  for (std::size_t i = 0; i < id.size(); ++i) c.items[next[id[i]]++] = static_cast<std::uint32_t>(i / 3);
  return c;
}

}  // namespace

template <int D>
std::shared_ptr<const SensingStatics<D>> SensingStatics<D>::shared(const WorldOf<D>& world,
                                                                   double scale, double m) {
  // Live entries only: an expired one's world may be gone, and its address reused.
  static std::mutex mu;
  using Entry = std::tuple<const WorldOf<D>*, double, double, std::weak_ptr<const SensingStatics>>;
  static std::vector<Entry> cache;
  const std::lock_guard<std::mutex> lock(mu);
  std::erase_if(cache, [](const Entry& e) { return std::get<3>(e).expired(); });
  for (const auto& [w, sc, margin, weak] : cache)
    if (w == &world && sc == scale && margin == m)
      if (auto s = weak.lock()) return s;
  auto s = std::make_shared<const SensingStatics>(world, scale, m);
  cache.emplace_back(&world, scale, m, s);
  return s;
}

template <int D>
SensingStatics<D>::SensingStatics(const WorldOf<D>& w, double world_scale, double margin)
    : world(&w), scale(world_scale), m(margin) {
  scene = rtcNewScene(embree_device());
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
  build(w);
  rtcCommitScene(scene);
}

template <int D>
SensingStatics<D>::~SensingStatics() {
  if (scene) rtcReleaseScene(scene);
}

template <int D>
void SensingStatics<D>::attach(RTCGeometry g, RTCFilterFunctionN filter) {
  rtcSetGeometryUserData(g, this);
  rtcSetGeometryOccludedFilterFunction(g, filter);
  rtcCommitGeometry(g);
  rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
}

template <int D>
void SensingStatics<D>::build(const World2& w) {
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

template <int D>
void SensingStatics<D>::build(const World3& w) {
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
template <int D>
void SensingStatics<D>::index_mesh(const std::vector<Triangle3>& tris) {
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

// Edge quad s, or a padding quad at the vertex shared by segment s and its predecessor.
template <int D>
void SensingStatics<D>::filter_segment(const RTCFilterFunctionNArguments* args) {
  if constexpr (D == 2) {
    const auto& self = *static_cast<const SensingStatics*>(args->geometryUserPtr);
    const QueryData<D>& q = query_of<D>(args);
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
template <int D>
template <int Kind>
void SensingStatics<D>::filter_triangle(const RTCFilterFunctionNArguments* args) {
  if constexpr (D == 3) {
    const auto& self = *static_cast<const SensingStatics*>(args->geometryUserPtr);
    const QueryData<D>& q = query_of<D>(args);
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

template struct SensingStatics<2>;
template struct SensingStatics<3>;

}  // namespace ripsnav::sensing_detail
