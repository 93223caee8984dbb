#include "coordination/planner/later_push.hpp"

#include <algorithm>

#include "geometry/assert.hpp"

namespace ripsnav {

void LaterPushContext::start(int n, const CsrGraph& g) {
  const auto m = static_cast<std::size_t>(n);
  push = 0;
  g0 = g;
  moved.assign(m, 0);
  linked.assign(m, 0);
  near_tail.assign(m, 0);
  is_link.assign(m, 0);
  node_of.assign(m, -1);
  taker.assign(m, -1);
  tails.clear();
  heads.clear();
  links.clear();
  link_start.assign(1, 0);
}

// Places, not robots, carry the proof (README): a node's established line ends where a viewer
// stood. When a later path moves that viewer, the robot behind it on the path takes its place,
// and the line now ends at that robot. A tail's place is vacated; no tail is ever a link.
void LaterPushContext::add(std::span<const int> path, std::span<const int> viewers, int anchor) {
  RIPSNAV_ASSERT(!path.empty(), "a push moves at least its head");
  const std::size_t len = path.size();
  const int tail = path.front(), head = path.back();
  taker[static_cast<std::size_t>(tail)] = -2;
  bool moves_link = false;
  for (std::size_t i = 1; i < len; ++i) {
    const auto v = static_cast<std::size_t>(path[i]);
    taker[v] = path[i - 1];
    moves_link = moves_link || is_link[v] != 0;
  }
  RIPSNAV_ASSERT(is_link[static_cast<std::size_t>(tail)] == 0, "a tail is never a node's link");
  if (moves_link) {
    for (std::size_t i = 1; i < len; ++i) is_link[static_cast<std::size_t>(path[i])] = 0;
    for (int& w : links) {
      const int t = taker[static_cast<std::size_t>(w)];
      if (t < 0) continue;
      w = t;
      is_link[static_cast<std::size_t>(t)] = 1;
    }
  }
  const auto add_link = [&](int v) {
    const int t = taker[static_cast<std::size_t>(v)];
    if (t == -2) return;  // the tail's own place (a one-robot path): vacated
    const int at = t >= 0 ? t : v;
    links.push_back(at);
    is_link[static_cast<std::size_t>(at)] = 1;
  };
  for (const int v : viewers) {
    linked[static_cast<std::size_t>(v)] = 1;
    add_link(v);
  }
  if (anchor >= 0) {
    linked[static_cast<std::size_t>(anchor)] = 1;
    add_link(anchor);
  }
  link_start.push_back(static_cast<int>(links.size()));
  for (const int v : path) {
    moved[static_cast<std::size_t>(v)] = 1;
    taker[static_cast<std::size_t>(v)] = -1;
  }
  near_tail[static_cast<std::size_t>(tail)] = 1;
  for (const int w : g0.neighbors(tail)) near_tail[static_cast<std::size_t>(w)] = 1;
  node_of[static_cast<std::size_t>(head)] = static_cast<int>(heads.size());
  tails.push_back(tail);
  heads.push_back(head);
  ++push;
}

namespace planner_detail {

// Breadth-first search inside t's neighbourhood: the neighbours of a member that are also
// neighbours of t (both lists ascending, merged).
bool link_connected(const CsrGraph& g, int t, std::vector<std::uint8_t>& seen,
                    std::vector<int>& queue) {
  const auto nb = g.neighbors(t);
  if (nb.empty()) return false;
  seen.assign(nb.size(), 0);
  queue.assign(1, 0);
  seen[0] = 1;
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const auto around = g.neighbors(nb[static_cast<std::size_t>(queue[q])]);
    std::size_t a = 0, b = 0;
    while (a < around.size() && b < nb.size()) {
      if (around[a] < nb[b]) {
        ++a;
      } else if (nb[b] < around[a]) {
        ++b;
      } else {
        if (!seen[b]) {
          seen[b] = 1;
          queue.push_back(static_cast<int>(b));
        }
        ++a;
        ++b;
      }
    }
  }
  return queue.size() == nb.size();
}

void counted_sensing_edges(std::span<const std::array<int, 2>> sensing, const LaterPushContext& ctx,
                           std::vector<std::array<int, 2>>& out) {
  out.clear();
  for (const auto& e : sensing)
    if (ctx.node_of[static_cast<std::size_t>(e[0])] < 0 && ctx.node_of[static_cast<std::size_t>(e[1])] < 0)
      out.push_back(e);
  // Links stand on places, never on nodes, so these edges were all dropped above: each is added once.
  for (std::size_t p = 0; p < ctx.heads.size(); ++p) {
    const int h = ctx.heads[p];
    for (int k = ctx.link_start[p]; k < ctx.link_start[p + 1]; ++k) {
      const int w = ctx.links[static_cast<std::size_t>(k)];
      out.push_back({std::min(h, w), std::max(h, w)});
    }
  }
}

}  // namespace planner_detail
}  // namespace ripsnav
