// Graph utilities on undirected graphs in CSR form: components, deterministic BFS hop trees,
// articulation points. All O(N + E), no recursion.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace ripsnav {

// Undirected graph in CSR form; neighbours of v are adj[start[v] .. start[v+1]).
struct CsrGraph {
  std::vector<int> start{0};
  std::vector<int> adj;
  int num_vertices() const { return static_cast<int>(start.size()) - 1; }
  std::span<const int> neighbors(int v) const {
    return {adj.data() + start[v], adj.data() + start[v + 1]};
  }
  // Builds from an edge list (each edge once, any order); neighbour lists come out ascending.
  static CsrGraph from_edges(int n, std::span<const std::array<int, 2>> edges);
  // The same into this graph's storage (no allocation once grown).
  void assign(int n, std::span<const std::array<int, 2>> edges);
};

// Number of connected components of the graph on n vertices with these edges (union-find;
// scratch is reused storage).
int count_components(int n, std::span<const std::array<int, 2>> edges, std::vector<int>& scratch);

// Component label per vertex (labels 0.. in order of the smallest vertex id); returns the count.
int connected_components(const CsrGraph& g, std::vector<int>& label);

// BFS hop tree from a virtual root linked to `root_links` (the root is not a vertex of g).
// depth[v] = hops from the root (root's neighbours have depth 1), -1 if unreachable.
// parent[v] = the tree parent, -1 for the root's children and unreachable vertices.
// Tie-break, independent of visiting order: among neighbours u with depth[u] == depth[v] - 1
// (or the root, for depth 1) the parent is the one with the smallest (key[u], u).
struct HopTree {
  std::vector<int> depth;
  std::vector<int> parent;
  std::vector<std::uint8_t> is_leaf;  // reachable and no child
};
void bfs_hop_tree(const CsrGraph& g, std::span<const int> root_links, std::span<const double> key,
                  HopTree& out);

// is_cut[v] = 1 iff removing v increases the number of connected components.
void articulation_points(const CsrGraph& g, std::vector<std::uint8_t>& is_cut);

}  // namespace ripsnav
