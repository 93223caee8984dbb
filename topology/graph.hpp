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
  // This graph = g without the edges `removed` (each an edge of g, once), the same as assign()
  // from g's other edges: block copies of g's lists, in about the time of copying g when few
  // are removed.
  void assign_without(const CsrGraph& g, std::span<const std::array<int, 2>> removed);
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
  std::vector<int> order;             // reached vertices in BFS order (also scratch)
  std::vector<std::uint8_t> has_child;  // scratch
  // Vertices the last build wrote to: the next build on a graph of the same size resets only
  // those, so a BFS that stops early costs what it visits, not the whole team.
  std::vector<int> touched;
};
void bfs_hop_tree(const CsrGraph& g, std::span<const int> root_links, std::span<const double> key,
                  HopTree& out);

// The same tree, grown only as far as the `wanted` vertices (wanted[v] != 0, num_wanted of them)
// need: once all are reached, at depth <= L (L >= 1), the BFS completes level L + 1 and stops
// (when some wanted vertex is unreachable, the whole tree is built). Guaranteed equal to
// bfs_hop_tree's: depth for every vertex of depth <= L + 1 (deeper ones read -1), is_leaf for
// every wanted vertex, and parent along the path from every wanted leaf to the root. With few
// wanted vertices (num_wanted * 16 < vertices reached) other parents read -1 and other is_leaf
// 0; otherwise parent and is_leaf are exact up to depth L + 1 and L. The planner's tails must be
// wanted (non-cut, farther from the goal than the node): often few, and near the node.
void bfs_hop_tree_until(const CsrGraph& g, std::span<const int> root_links,
                        std::span<const double> key, std::span<const std::uint8_t> wanted,
                        int num_wanted, HopTree& out);

// is_cut[v] = 1 iff removing v increases the number of connected components; returns that
// number (of the whole graph).
int articulation_points(const CsrGraph& g, std::vector<std::uint8_t>& is_cut);

}  // namespace ripsnav
