// Virtual nodes (thesis Sec. 4.1) and degenerate virtual-node candidates (Sec. 4.4).
// Constructions are in doubles; every result is verified with exact predicates before it is
// returned, so a returned point is never wrong, only sometimes absent.
#pragma once
#include <span>
#include <vector>

#include "geometry/types.hpp"

namespace ripsnav {

enum class VirtualNodeStatus : std::uint8_t {
  Ok,
  TooWide,          // fence circumradius exceeds R - delta: no point at distance R - delta
  Degenerate,       // fence vertices affinely dependent
  VerifyFailed,     // the double construction failed exact verification
};

template <int D>
struct VirtualNode {
  VirtualNodeStatus status = VirtualNodeStatus::Degenerate;
  Vec<D> p = Vec<D>::Zero();  // meaningful only when status == Ok
  bool ok() const { return status == VirtualNodeStatus::Ok; }
};

// The point on the given side of the fence (D vertices, passed in ascending robot-id order so that
// every robot computing it gets the same bits) at distance R - delta from every vertex.
// Verified: side_of_fence(fence, p) == side exactly and within(p, v, R) for every vertex.
template <int D>
VirtualNode<D> virtual_node(std::span<const Vec<D>> fence, Side side, double R, double delta);

// A degenerate candidate: a point at distance R - delta from a 0-simplex (vertex) or, in 3D, a
// 1-simplex (both edge endpoints). `sample` is the index of the sampling direction (documented
// below) and is part of the project's total order.
template <int D>
struct DegenerateCandidate {
  Vec<D> p;
  int sample;
};

// Sampling, documented for reproducibility:
//  * 2D vertex: directions at angles 0, +15, -15, +30, -30, ..., +75, -75 degrees from g
//    (sample index = position in that list, 0..10).
//  * 3D vertex: polar angle theta in {0, 15, ..., 75} degrees from g; theta = 0 gives one
//    direction, every other theta gives 8 azimuths at 45 degree steps (sample = running index).
//  * 3D edge: the circle of points at distance R - delta from both endpoints, at angles 0, +15,
//    -15, ..., +75, -75 degrees from w (the component of g orthogonal to the edge) around the edge.
// Only points strictly in the open half-space ahead along g (vertex) or w (edge) are kept, decided
// by ahead_of_point / ahead_of_edge, and each is verified within(p, v, R) exactly.
// The result is sorted from nearest to farthest from `target` (ties by sample index).
// g is the descent direction (e.g. target - v); an empty result when g is zero or parallel to the
// edge.
template <int D>
std::vector<DegenerateCandidate<D>> degenerate_vertex_candidates(const Vec<D>& v, const Vec<D>& g,
                                                                 const Vec<D>& target, double R,
                                                                 double delta);
std::vector<DegenerateCandidate<3>> degenerate_edge_candidates(const Vec3& a, const Vec3& b,
                                                               const Vec3& g, const Vec3& target,
                                                               double R, double delta);

}  // namespace ripsnav
