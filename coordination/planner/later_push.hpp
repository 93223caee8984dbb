// Several pushes per step (issue 16; README, "Several pushes per step"): what push j >= 1 of a
// step knows besides the positions C_{j-1} the earlier pushes leave. Everything here is local to
// a robot and its messages (the decentralized runtime will decide the same): which robots moved,
// which are earlier viewers or anchors, which stand on earlier frontier nodes and which sight
// lines to those nodes are established, and C0's sensing graph for the local tail conditions.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "topology/graph.hpp"

namespace ripsnav {

struct LaterPushContext {
  // A context for the second push of a step on n robots whose configuration C0 has the sensing
  // graph g0 (copied).
  void start(int n, const CsrGraph& g0);
  // Records a planned push (path tail..head, its viewers, its anchor or -1) and moves on to the
  // next one.
  void add(std::span<const int> path, std::span<const int> viewers, int anchor);

  int push = 0;  // pushes recorded so far: the index of the push being planned (1 = the second)
  CsrGraph g0;   // the sensing graph of C0
  std::vector<std::uint8_t> moved;      // [robot] on an earlier path (tails included)
  std::vector<std::uint8_t> linked;     // [robot] an earlier push's viewer or anchor
  std::vector<std::uint8_t> near_tail;  // [robot] an earlier tail or one of its g0 neighbours
  std::vector<int> tails;               // earlier tails, in push order
  // Earlier frontier nodes: heads[p] stands on push p's node; links[link_start[p] ..
  // link_start[p + 1]) are the robots standing where push p's viewers (and anchor) stood, whose
  // sight lines to the node were established when it was chosen. Only those lines count as
  // sensing edges at the node. A head's own place is taken by the next robot of its path.
  std::vector<int> heads;
  std::vector<int> links;
  std::vector<int> link_start{0};
  std::vector<int> node_of;  // [robot] the earlier push whose node it stands on, else -1
  std::vector<std::uint8_t> is_link;  // [robot] in links
  std::vector<int> taker;             // scratch of add(): who takes a path robot's place
};

namespace planner_detail {

// The local tail conditions of a later push (README, "Several pushes per step"): t's sensing
// neighbours in g form a non-empty connected subgraph (its link). seen / queue: scratch.
bool link_connected(const CsrGraph& g, int t, std::vector<std::uint8_t>& seen,
                    std::vector<int>& queue);

// The sensing graph later pushes count on C_{j-1}: `sensing` (its edges, each once) without the
// edges at robots on earlier nodes, plus each node's established lines. out: scratch edge list.
void counted_sensing_edges(std::span<const std::array<int, 2>> sensing, const LaterPushContext& ctx,
                           std::vector<std::array<int, 2>>& out);

}  // namespace planner_detail
}  // namespace ripsnav
