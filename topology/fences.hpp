// Fence simplices (thesis Def. 5) with the project's exact rule, and their virtual nodes.
//  * A (D-1)-simplex whose vertices are affinely dependent is never a fence.
//  * Otherwise the apexes of its D-cofaces are classified by side_of_fence; apexes exactly on the
//    hyperplane count on neither side.
//  * It is a fence iff no two apexes lie strictly on opposite sides. Its outer sides are those with
//    no apex; with no counted apex both sides are outer.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "geometry/virtual_node.hpp"
#include "topology/rips.hpp"

namespace ripsnav {

template <int D>
struct Fence {
  std::array<int, D> simplex;  // ascending ids
  bool outer_positive = false;
  bool outer_negative = false;
  // Virtual node per outer side; status != Ok where none exists (or the side is not outer).
  VirtualNode<D> node_positive;
  VirtualNode<D> node_negative;
};

// All fences, in the lexicographic order of their simplices. OpenMP-parallel, deterministic.
template <int D>
std::vector<Fence<D>> find_fences(const RipsComplex<D>& cx, std::span<const Vec<D>> pts, double R,
                                  double delta);

// The ridges whose fence verdict can change when the vertices flagged in `moved` move: every
// ridge of cx (the complex after the move) with a moved vertex, and every ridge all of whose
// vertices are neighbours of one moved vertex before the move (old_edges: the complex's edges
// then) or after it (cx). A ridge of unmoved vertices keeps its vertices, its edges and the
// positions of its unmoved apexes, and only a mover adjacent to all its vertices can join or
// leave its apexes. Lexicographic order, no repeats; out is reused.
template <int D>
void ridges_to_recompute(const RipsComplex<D>& cx, std::span<const std::uint8_t> moved,
                         std::span<const std::array<int, 2>> old_edges,
                         std::vector<std::array<int, D>>& out);

// The same as find_fences(cx, pts, R, delta), reusing `previous` (this function's result on the
// points before the move): a ridge with no moved vertex that is not in `recompute` (sorted, a
// superset of ridges_to_recompute's list) keeps its previous verdict, and the previous fences
// with a moved vertex are dropped. Costs the recomputed ridges plus one pass over `previous`.
template <int D>
std::vector<Fence<D>> find_fences(const RipsComplex<D>& cx, std::span<const Vec<D>> pts, double R,
                                  double delta, std::span<const std::uint8_t> moved,
                                  std::span<const std::array<int, D>> recompute,
                                  std::span<const Fence<D>> previous);

}  // namespace ripsnav
