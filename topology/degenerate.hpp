// k-degenerate frontier candidates (thesis Def. 6, Sec. 4.4) under the project's rule:
//  * every robot (0-simplex) may propose degenerate-0 candidates, and in 3D every edge of the
//    complex may propose degenerate-1 candidates; no projection test is applied, the planner's
//    ordering and checks decide which one is used;
//  * candidate points come from geometry (degenerate_vertex_candidates /
//  degenerate_edge_candidates)
//    with the descent direction g supplied by the caller per simplex;
//  * each candidate gets the CandidateKey (key(p), kind = 1 + (D-2-k), simplex ids, side 0,
//    geometry sample index) and the result is sorted by that total order.
#pragma once
#include <functional>
#include <span>
#include <vector>

#include "geometry/types.hpp"
#include "topology/order.hpp"
#include "topology/rips.hpp"

namespace ripsnav {

template <int D>
struct DegenerateFrontierCandidate {
  CandidateKey key;
  Vec<D> p;
};

// Heuristic distance to the goal of a candidate point (smaller is better, never NaN).
template <int D>
using PointKeyFn = std::function<double(const Vec<D>&)>;
// Descent direction for a k-simplex (ids ascending, k + 1 of them), e.g. goal - p for a robot.
template <int D>
using DescentDirectionFn = std::function<Vec<D>(std::span<const int>)>;

// All degenerate-k candidates (k = 0 in 2D; k = 0 or 1 in 3D), sorted by CandidateKey.
// Simplices: every vertex for k = 0, every edge of cx for k = 1. A simplex whose direction is
// zero (or, for an edge, parallel to it) proposes nothing. OpenMP-parallel over simplices, so key
// and dir are called concurrently and must be thread-safe; the result does not depend on the
// thread count.
template <int D>
std::vector<DegenerateFrontierCandidate<D>> degenerate_candidates(const RipsComplex<D>& cx,
                                                                  std::span<const Vec<D>> pts,
                                                                  int k, double R, double delta,
                                                                  const PointKeyFn<D>& key,
                                                                  const DescentDirectionFn<D>& dir);

// The degenerate-1 candidates (3D) of the edges cx.edges()[i], i in edge_ids, keyed, with
// `sample_offset` added to their sample ids, appended to out in edge_ids order (not sorted): what
// degenerate_candidates(cx, pts, 1, ...) yields for those edges. For callers that keep the
// candidates of edges whose ends did not move. Parallel like degenerate_candidates.
void edge_degenerate_candidates(const RipsComplex<3>& cx, std::span<const Vec3> pts,
                                std::span<const int> edge_ids, double R, double delta,
                                const PointKeyFn<3>& key, const DescentDirectionFn<3>& dir,
                                int sample_offset, std::vector<DegenerateFrontierCandidate<3>>& out);

// Euclidean descent towards goal: goal - p for a vertex, goal - midpoint for an edge. Keeps a
// view of pts, which must outlive the returned function.
// The degenerate-(d-2) candidates of one vertex v at p (k = 0), keyed, in generation order, with
// `sample_offset` added to their sample ids: what degenerate_candidates(cx, pts, 0, ...) yields
// for v (before sorting) when dir({v}) == g. For callers that keep the candidates of vertices
// that did not move.
template <int D>
void vertex_degenerate_candidates(int v, const Vec<D>& p, const Vec<D>& g, double R, double delta,
                                  const PointKeyFn<D>& key, int sample_offset,
                                  std::vector<DegenerateFrontierCandidate<D>>& out);

template <int D>
DescentDirectionFn<D> euclidean_descent(std::span<const Vec<D>> pts, const Vec<D>& goal);

// Euclidean key: ||p - goal||.
template <int D>
PointKeyFn<D> euclidean_key(const Vec<D>& goal);

}  // namespace ripsnav
