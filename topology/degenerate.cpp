#include "topology/degenerate.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/assert.hpp"
#include "geometry/virtual_node.hpp"
#include "topology/chunked_parallel.hpp"

namespace ripsnav {

namespace {

template <int D>
void append_keyed(const std::vector<DegenerateCandidate<D>>& found, std::span<const int> simplex,
                  std::int8_t kind, const PointKeyFn<D>& key,
                  std::vector<DegenerateFrontierCandidate<D>>& out) {
  for (const auto& c : found) {
    auto& o = out.emplace_back();
    o.p = c.p;
    o.key.key = key(c.p);
    RIPSNAV_ASSERT(!std::isnan(o.key.key), "candidate key must not be NaN");
    o.key.kind = kind;
    for (std::size_t m = 0; m < simplex.size(); ++m) o.key.simplex[m] = simplex[m];
    o.key.side = 0;
    o.key.sample = c.sample;
  }
}

}  // namespace

template <int D>
std::vector<DegenerateFrontierCandidate<D>> degenerate_candidates(
    const RipsComplex<D>& cx, std::span<const Vec<D>> pts, int k, double R, double delta,
    const PointKeyFn<D>& key, const DescentDirectionFn<D>& dir) {
  RIPSNAV_ASSERT(k >= 0 && k <= D - 2, "degenerate order k must be in [0, D-2]");
  RIPSNAV_ASSERT(static_cast<int>(pts.size()) == cx.num_vertices(),
                 "candidate points must be the complex's vertices");
  const auto kind = static_cast<std::int8_t>(1 + (D - 2 - k));
  const int count = k == 0 ? cx.num_vertices() : static_cast<int>(cx.edges().size());
  std::vector<DegenerateFrontierCandidate<D>> all;
  detail::collect_chunks(
      count,
      [&](int lo, int hi, std::vector<DegenerateFrontierCandidate<D>>& out) {
        for (int s = lo; s < hi; ++s) {
          if (k == 0) {
            const std::array<int, 1> simplex{s};
            const Vec<D> g = dir(simplex);
            const Vec<D> target = pts[s] + g;  // geometry's own order is replaced below
            append_keyed<D>(degenerate_vertex_candidates<D>(pts[s], g, target, R, delta), simplex,
                            kind, key, out);
          } else if constexpr (D == 3) {
            const std::array<int, 2>& e = cx.edges()[s];
            const Vec3 g = dir(e);
            const Vec3& a = pts[e[0]];
            const Vec3& b = pts[e[1]];
            const Vec3 target = 0.5 * (a + b) + g;
            append_keyed<D>(degenerate_edge_candidates(a, b, g, target, R, delta), e, kind, key,
                            out);
          }
        }
      },
      all);
  std::sort(all.begin(), all.end(), [](const auto& x, const auto& y) { return x.key < y.key; });
  return all;
}

void edge_degenerate_candidates(const RipsComplex<3>& cx, std::span<const Vec3> pts,
                                std::span<const int> edge_ids, double R, double delta,
                                const PointKeyFn<3>& key, const DescentDirectionFn<3>& dir,
                                int sample_offset, std::vector<DegenerateFrontierCandidate<3>>& out) {
  static thread_local std::vector<DegenerateFrontierCandidate<3>> part;
  detail::collect_chunks(
      static_cast<int>(edge_ids.size()),
      [&](int lo, int hi, std::vector<DegenerateFrontierCandidate<3>>& o) {
        for (int i = lo; i < hi; ++i) {
          const std::array<int, 2>& e = cx.edges()[static_cast<std::size_t>(edge_ids[static_cast<std::size_t>(i)])];
          const Vec3 g = dir(e);
          const Vec3& a = pts[static_cast<std::size_t>(e[0])];
          const Vec3& b = pts[static_cast<std::size_t>(e[1])];
          const std::size_t first = o.size();
          append_keyed<3>(degenerate_edge_candidates(a, b, g, Vec3(0.5 * (a + b) + g), R, delta), e,
                          static_cast<std::int8_t>(1 + (3 - 2 - 1)), key, o);
          for (std::size_t j = first; j < o.size(); ++j) o[j].key.sample += sample_offset;
        }
      },
      part);
  out.insert(out.end(), part.begin(), part.end());
}

template <int D>
void vertex_degenerate_candidates(int v, const Vec<D>& p, const Vec<D>& g, double R, double delta,
                                  const PointKeyFn<D>& key, int sample_offset,
                                  std::vector<DegenerateFrontierCandidate<D>>& out) {
  const std::size_t first = out.size();
  const std::array<int, 1> simplex{v};
  append_keyed<D>(degenerate_vertex_candidates<D>(p, g, Vec<D>(p + g), R, delta), simplex,
                  static_cast<std::int8_t>(D - 1), key, out);
  for (std::size_t i = first; i < out.size(); ++i) out[i].key.sample += sample_offset;
}

template <int D>
DescentDirectionFn<D> euclidean_descent(std::span<const Vec<D>> pts, const Vec<D>& goal) {
  return [pts, goal](std::span<const int> s) -> Vec<D> {
    if (s.size() == 1) return goal - pts[s[0]];
    RIPSNAV_ASSERT(s.size() == 2, "euclidean_descent handles vertices and edges");
    return goal - 0.5 * (pts[s[0]] + pts[s[1]]);
  };
}

template <int D>
PointKeyFn<D> euclidean_key(const Vec<D>& goal) {
  return [goal](const Vec<D>& p) { return (p - goal).norm(); };
}

template std::vector<DegenerateFrontierCandidate<2>> degenerate_candidates<2>(
    const RipsComplex<2>&, std::span<const Vec<2>>, int, double, double, const PointKeyFn<2>&,
    const DescentDirectionFn<2>&);
template std::vector<DegenerateFrontierCandidate<3>> degenerate_candidates<3>(
    const RipsComplex<3>&, std::span<const Vec<3>>, int, double, double, const PointKeyFn<3>&,
    const DescentDirectionFn<3>&);
template void vertex_degenerate_candidates<2>(int, const Vec<2>&, const Vec<2>&, double, double,
                                              const PointKeyFn<2>&, int,
                                              std::vector<DegenerateFrontierCandidate<2>>&);
template void vertex_degenerate_candidates<3>(int, const Vec<3>&, const Vec<3>&, double, double,
                                              const PointKeyFn<3>&, int,
                                              std::vector<DegenerateFrontierCandidate<3>>&);
template DescentDirectionFn<2> euclidean_descent<2>(std::span<const Vec<2>>, const Vec<2>&);
template DescentDirectionFn<3> euclidean_descent<3>(std::span<const Vec<3>>, const Vec<3>&);
template PointKeyFn<2> euclidean_key<2>(const Vec<2>&);
template PointKeyFn<3> euclidean_key<3>(const Vec<3>&);

}  // namespace ripsnav
