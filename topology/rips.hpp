// Vietoris–Rips d-skeleton (thesis Def. 4) of a point set: every simplex of dimension <= D whose
// vertices are pairwise within R (inclusive, decided exactly).
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "geometry/types.hpp"

namespace ripsnav {

template <int D>
class RipsComplex {
 public:
  // Builds the complex; OpenMP-parallel, result independent of the thread count. O(N * degree)
  // neighbour search (NeighborGrid) plus output-sensitive simplex enumeration. Scratch (the grid,
  // per-thread chunk buffers) is kept thread-local between calls, so repeated builds touch no
  // fresh memory for it.
  static RipsComplex build(std::span<const Vec<D>> pts, double R);
  // The same, into this object's storage (no allocation once it has grown to size).
  void rebuild(std::span<const Vec<D>> pts, double R);
  // The complex of `pts` when only the vertices flagged in `moved` differ from the points this
  // complex was built on (same count, same R): simplices among unmoved vertices are kept, those
  // with a moved vertex recomputed. Equal to rebuild(pts, radius()); O(E + T) plus the moved
  // vertices' neighbourhoods, sequential.
  void update(std::span<const Vec<D>> pts, std::span<const std::uint8_t> moved);
  // Whether later builds and updates list the triangles and tetrahedra (default on). Off,
  // triangles(), tetrahedra() and in 3D ridges() are empty: the planner needs only the edges and the
  // adjacency (find_fences enumerates ridges from it), and at 10,000 robots in 3D merging half a
  // million triangles was most of update().
  void set_triangles(bool on) {
    tris_ = on;
    if (!on) {
      triangles_.clear();
      tetrahedra_.clear();
    }
  }

  int num_vertices() const { return static_cast<int>(adj_start_.size()) - 1; }
  double radius() const { return R_; }
  // Neighbours of i in the communication graph, ascending ids.
  std::span<const int> neighbors(int i) const {
    return {adj_.data() + adj_start_[i], adj_.data() + adj_start_[i + 1]};
  }
  // All simplices with ascending vertex ids, each list sorted lexicographically.
  const std::vector<std::array<int, 2>>& edges() const { return edges_; }
  // Index in edges() of the first edge (i, j > i): i's k-th higher neighbour is the edge
  // first_edge(i) + k.
  int first_edge(int i) const { return edge_start_[static_cast<std::size_t>(i)]; }
  const std::vector<std::array<int, 3>>& triangles() const { return triangles_; }
  const std::vector<std::array<int, 4>>& tetrahedra() const { return tetrahedra_; }  // 3D only

  // Apexes of the D-dimensional cofaces of a (D-1)-simplex (ascending ids): the common neighbours
  // of all its vertices. Appends into out (cleared first). O(sum of degrees).
  void coface_apexes(std::span<const int> simplex, std::vector<int>& out) const;

  // The (D-1)-simplices: edges in 2D, triangles in 3D.
  std::span<const std::array<int, D>> ridges() const;

 private:
  double R_ = 0.0;
  bool tris_ = true;
  std::vector<int> adj_start_{0};
  std::vector<int> adj_;
  std::vector<int> edge_start_{0};
  std::vector<std::array<int, 2>> edges_;
  std::vector<std::array<int, 3>> triangles_;
  std::vector<std::array<int, 4>> tetrahedra_;
};

}  // namespace ripsnav
