// The static half of a SensingScene (geometry/sensing.cpp): the obstacles' Embree scene, padded,
// with the exact re-check filters and the mesh index they use. It is a function of the world and
// the scale and padding m alone, so the scenes of one world with the same m (the planner's and the
// certificate's two) share one, built once: a world of a million triangles took 1.5 s per build.
// Sharing a read-only acceleration of the immutable world keeps the certificate's decisions its
// own: every hit is still re-checked exactly, and a "clear" answer still comes from its own
// exact fallbacks. Internal to geometry/sensing*.cpp.
#pragma once
#include <embree3/rtcore.h>

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "geometry/types.hpp"
#include "geometry/world.hpp"

namespace ripsnav::sensing_detail {

// One device per process with its error callback registered once.
RTCDevice embree_device();
// The smallest float >= x.
float round_up(double x);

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

template <int D>
const QueryData<D>& query_of(const RTCFilterFunctionNArguments* args) {
  const auto* qc = reinterpret_cast<const QueryContext*>(args->context);
  return *static_cast<const QueryData<D>*>(qc->data);
}

// Largest |coordinate| of the world's bounds and obstacles, at least 1.
double world_scale(const World2& w);
double world_scale(const World3& w);

// CSR adjacency lists.
struct Csr {
  std::vector<std::uint32_t> offsets{0};
  std::vector<std::uint32_t> items;
  std::span<const std::uint32_t> operator[](std::uint32_t k) const {
    return {items.data() + offsets[k], items.data() + offsets[k + 1]};
  }
};

template <int D>
struct SensingStatics {
  // The one for (world, scale, m): shared with every live scene that asked for the same, else
  // built. Thread-safe. `world` must outlive every scene holding the result.
  static std::shared_ptr<const SensingStatics> shared(const WorldOf<D>& world, double scale,
                                                      double m);

  SensingStatics(const WorldOf<D>& w, double world_scale, double margin);
  ~SensingStatics();
  SensingStatics(const SensingStatics&) = delete;
  SensingStatics& operator=(const SensingStatics&) = delete;

  const WorldOf<D>* world = nullptr;
  double scale = 1, m = 0;
  RTCScene scene = nullptr;
  std::vector<std::uint32_t> prev_segment;  // 2D: the segment ending where segment s starts
  // 3D padding primitives -> the triangles they stand for.
  std::vector<Vec3> vertices3;
  std::vector<std::array<std::uint32_t, 2>> edges3;
  Csr vertex_tris, edge_tris;

 private:
  void attach(RTCGeometry g, RTCFilterFunctionN filter);
  void build(const World2& w);
  void build(const World3& w);
  void index_mesh(const std::vector<Triangle3>& tris);
  static void filter_segment(const RTCFilterFunctionNArguments* args);
  template <int Kind>
  static void filter_triangle(const RTCFilterFunctionNArguments* args);
};

}  // namespace ripsnav::sensing_detail
