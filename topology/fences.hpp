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

// The same, reusing `previous` (this function's result on the points before some moved): a ridge
// none of whose vertices is flagged `dirty` keeps its previous verdict. Sound when dirty covers
// every moved vertex and every vertex adjacent to one before or after the move: then the ridge,
// its coface apexes and their positions are all unchanged. Empty dirty = compute everything.
template <int D>
std::vector<Fence<D>> find_fences(const RipsComplex<D>& cx, std::span<const Vec<D>> pts, double R,
                                  double delta, std::span<const std::uint8_t> dirty,
                                  std::span<const Fence<D>> previous);

}  // namespace ripsnav
