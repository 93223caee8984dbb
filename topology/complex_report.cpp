#include "topology/complex_report.hpp"

#include <algorithm>
#include <cmath>

#include "topology/fences.hpp"
#include "topology/order.hpp"

namespace ripsnav {
namespace {

// Euclidean distance, summed in coordinate order so that it is reproducible bit for bit.
template <int D>
double distance(const Vec<D>& a, const Vec<D>& b) {
  double s = 0.0;
  for (int k = 0; k < D; ++k) {
    const double d = a[k] - b[k];
    s += d * d;
  }
  return std::sqrt(s);
}

template <int D>
CandidateKey fence_key(const Fence<D>& f, Side side, const Vec<D>& node, const Vec<D>& goal) {
  CandidateKey k;
  k.key = distance<D>(node, goal);
  k.kind = 0;
  for (int i = 0; i < D; ++i) k.simplex[i] = f.simplex[i];
  k.side = static_cast<std::int8_t>(to_int(side));
  return k;
}

}  // namespace

template <int D>
ComplexReport<D> complex_report(std::span<const Vec<D>> pts, double R, double delta,
                                const std::optional<Vec<D>>& goal, const WorldOf<D>* world,
                                double body_radius) {
  const RipsComplex<D> cx = RipsComplex<D>::build(pts, R);
  ComplexReport<D> out;
  out.vertices = cx.num_vertices();
  out.edges = cx.edges();
  out.triangles = cx.triangles();
  if constexpr (D == 3) out.tetrahedra = cx.tetrahedra();
  std::optional<CandidateKey> best;
  for (const Fence<D>& f : find_fences<D>(cx, pts, R, delta)) {
    typename ComplexReport<D>::FenceNodes fn{f.simplex, {}};
    const std::pair<Side, const VirtualNode<D>*> sides[] = {
        {Side::Positive, f.outer_positive ? &f.node_positive : nullptr},
        {Side::Negative, f.outer_negative ? &f.node_negative : nullptr}};
    for (const auto& [side, vn] : sides) {
      if (vn == nullptr || !vn->ok()) continue;
      fn.nodes.push_back(vn->p);
      if (!goal) continue;
      const CandidateKey k = fence_key<D>(f, side, vn->p, *goal);
      if (!best || k < *best) {
        best = k;
        out.frontier = typename ComplexReport<D>::Frontier{f.simplex, vn->p};
      }
    }
    out.fences.push_back(std::move(fn));
  }
  if (world != nullptr) {
    // Rips edges are exactly the pairs within R (exact `within`), i < j, lexicographic.
    SensingScene<D> scene(*world, body_radius);
    scene.update_robots(pts);
    out.sensing_edges = scene.sensing_edges(out.edges);
    std::sort(out.sensing_edges.begin(), out.sensing_edges.end());
  }
  return out;
}

template ComplexReport<2> complex_report<2>(std::span<const Vec<2>>, double, double,
                                            const std::optional<Vec<2>>&, const WorldOf<2>*, double);
template ComplexReport<3> complex_report<3>(std::span<const Vec<3>>, double, double,
                                            const std::optional<Vec<3>>&, const WorldOf<3>*, double);

}  // namespace ripsnav
