// The certificate's own graph tools (no planner data): communication edges of a team, the
// connectivity test with its report, and the local re-check of connectivity after edges were
// removed, which the incremental certificate uses instead of a pass over every edge.
#pragma once
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "coordination/mission/certificate.hpp"
#include "geometry/point_grid.hpp"
#include "geometry/sensing.hpp"

namespace ripsnav::cert {

inline bool is_active(const TeamFlags& team, int i) {
  return team.active.empty() || team.active[static_cast<std::size_t>(i)] != 0;
}
inline int group_of(const TeamFlags& team, int i) {
  return team.partition.empty() ? 0 : team.partition[static_cast<std::size_t>(i)];
}

// Sorted edges compare as one 64-bit key (i < j, both >= 0).
inline std::uint64_t edge_key(const Edge& e) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(e[0])) << 32) |
         static_cast<std::uint32_t>(e[1]);
}
inline bool edge_less(const Edge& a, const Edge& b) { return edge_key(a) < edge_key(b); }

struct UnionFind {
  void reset(int n);
  int find(int x);
  void unite(int a, int b);
  std::vector<int> parent;
};

// Communication edges (i < j, both active, within R exactly), sorted lexicographically, into
// `out`. `grid` is the caller's, rebuilt over `pos` with cell R/2 and left for the caller.
template <int D>
void comm_edges(std::span<const Vec<D>> pos, double R, const TeamFlags& team, PointGrid<D>& grid,
                std::vector<Edge>& out);

// Edges of mover i (active) within R of an active robot, as sorted pairs (appended to out).
// `grid` indexes `pos` (any cell). The same pairs comm_edges finds for i.
template <int D>
void mover_edges(std::span<const Vec<D>> pos, double R, const TeamFlags& team,
                 const PointGrid<D>& grid, int i, std::vector<Edge>& out);

struct Disconnection {
  int a = -1, b = -1;  // a: smallest member of the group, b: smallest member not reached from a
  int group = 0;
  int components = 0;  // within that group
};

// Connectivity of the active robots (per declared group) under `edges` (only the edges k with
// keep[k] != 0 when keep is not empty).
std::optional<Disconnection> find_disconnection(int n, std::span<const Edge> edges,
                                                std::span<const std::uint8_t> keep,
                                                const TeamFlags& team);
std::string disconnection_detail(const Disconnection& d, const char* graph, bool grouped);

// Local connectivity re-check. A graph G0 whose every group was connected loses the edges
// `removed` and gains others, giving G1 on the same vertices: every group of G1 is connected
// exactly when the two end points of every removed edge are connected in G1 (a path of G0 maps
// to a walk of G1). Each pair is decided by a bidirectional breadth-first search in G1 that
// expands the smaller frontier; it gives up after `budget` visited robots in all.
template <int D>
class LocalReach {
 public:
  // G1: `edges` (sorted, i < j; only those with keep[k] != 0 if keep is not empty) within the
  // groups of `team`; `first` is the CSR of edges by first end point (size n + 1), `grid` indexes
  // `pos` and proposes every robot within R of a robot. True: every removed edge's end points
  // are connected in G1 (so is every group). False: disconnected, or the budget ran out.
  bool reconnected(std::span<const Vec<D>> pos, double R, const TeamFlags& team,
                   const PointGrid<D>& grid, std::span<const Edge> edges,
                   std::span<const int> first, std::span<const std::uint8_t> keep,
                   std::span<const Edge> removed, int budget);

 private:
  bool search(int u, int v, int& budget);
  template <class F>
  void neighbours(int x, F&& f) const;

  // The graph of the current call.
  std::span<const Vec<D>> pos_;
  double R_ = 0;
  const TeamFlags* team_ = nullptr;
  const PointGrid<D>* grid_ = nullptr;
  std::span<const Edge> edges_;
  std::span<const int> first_;
  std::span<const std::uint8_t> keep_;
  // Search state, reused: mark_[x] = 2 gen + side for the robots a search reached.
  std::vector<std::uint32_t> mark_;
  std::uint32_t gen_ = 0;
  std::vector<int> queue_[2];
  UnionFind proven_;  // robots proven connected in G1
};

}  // namespace ripsnav::cert
