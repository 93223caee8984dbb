// The certificate's local connectivity re-check on hand-built graphs: robots on a line 1 apart
// with R = 1.5 (edges between neighbours only), or a ring.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "coordination/mission/cert_graph.hpp"

namespace ripsnav::cert {
namespace {

struct Graph {
  std::vector<Vec2> pos;
  std::vector<Edge> edges;
  std::vector<int> first;
  PointGrid<2> grid;
  void build(double R, const TeamFlags& team) {
    comm_edges<2>(pos, R, team, grid, edges);
    first.assign(pos.size() + 1, 0);
    for (const Edge& e : edges) ++first[static_cast<std::size_t>(e[0]) + 1];
    for (std::size_t i = 0; i < pos.size(); ++i) first[i + 1] += first[i];
  }
};

std::vector<Vec2> line(int n) {
  std::vector<Vec2> p;
  for (int i = 0; i < n; ++i) p.emplace_back(i, 0);
  return p;
}

TEST(CertGraph, EdgeKeyOrdersLikePairs) {
  std::vector<Edge> e{{3, 4}, {0, 9}, {1, 2}, {0, 1}, {1000000, 1000001}};
  std::vector<Edge> by_key = e;
  std::sort(e.begin(), e.end());
  std::sort(by_key.begin(), by_key.end(), edge_less);
  EXPECT_EQ(by_key, e);
}

TEST(CertGraph, PathSplitsRingDoesNot) {
  Graph g;
  g.pos = line(8);
  g.pos[5] = {20, 0};  // 4-5 and 5-6 lost: 5 is alone, and 0-4 is cut from 6-7
  g.build(1.5, {});
  LocalReach<2> reach;
  const std::vector<Edge> lost{{4, 5}, {5, 6}};
  EXPECT_FALSE(reach.reconnected(g.pos, 1.5, {}, g.grid, g.edges, g.first, {}, lost, 1000));
  EXPECT_TRUE(find_disconnection(8, g.edges, {}, {}).has_value());

  Graph ring;  // 12 robots on a circle of radius 2: neighbours 1.04 apart
  for (int i = 0; i < 12; ++i) {
    const double t = 2 * std::numbers::pi * i / 12;
    ring.pos.emplace_back(2 * std::cos(t), 2 * std::sin(t));
  }
  ring.build(1.5, {});
  ASSERT_EQ(ring.edges.size(), 12u);
  // Drop edge 0-1 by hand through the keep flags: the rest of the ring still joins 0 and 1.
  std::vector<std::uint8_t> keep(ring.edges.size(), 1);
  keep[0] = 0;
  ASSERT_EQ(ring.edges[0], (Edge{0, 1}));
  const std::vector<Edge> one{{0, 1}};
  EXPECT_TRUE(reach.reconnected(ring.pos, 1.5, {}, ring.grid, ring.edges, ring.first, keep, one,
                                1000));
  // The detour visits about 10 robots: a budget of 3 gives up (the caller then checks it all).
  EXPECT_FALSE(
      reach.reconnected(ring.pos, 1.5, {}, ring.grid, ring.edges, ring.first, keep, one, 3));
  keep[6] = 0;  // a second cut: 0 and 1 are now apart
  ASSERT_EQ(ring.edges[6], (Edge{5, 6}));
  EXPECT_FALSE(reach.reconnected(ring.pos, 1.5, {}, ring.grid, ring.edges, ring.first, keep, one,
                                 1000));
  EXPECT_TRUE(find_disconnection(12, ring.edges, keep, {}).has_value());
}

TEST(CertGraph, SearchStaysInTheGroup) {
  Graph g;
  g.pos = line(5);
  g.pos.emplace_back(2, 1);  // 5 (group 1) is within 1.5 of 1, 2 and 3
  const std::vector<int> groups{0, 0, 0, 0, 0, 1};
  const TeamFlags team{{}, groups};
  g.build(1.5, team);
  std::vector<std::uint8_t> keep(g.edges.size(), 1);
  for (std::size_t k = 0; k < g.edges.size(); ++k)
    if (g.edges[k] == Edge{1, 2} || g.edges[k] == Edge{2, 3}) keep[k] = 0;
  const std::vector<Edge> lost{{1, 2}, {2, 3}};
  LocalReach<2> reach;
  // Within group 0 robot 2 is cut off; the detour through 5 (group 1) does not count.
  EXPECT_FALSE(reach.reconnected(g.pos, 1.5, team, g.grid, g.edges, g.first, keep, lost, 1000));
  // Without groups 1-5-2 and 2-5-3 join them again.
  EXPECT_TRUE(reach.reconnected(g.pos, 1.5, {}, g.grid, g.edges, g.first, keep, lost, 1000));
}

}  // namespace
}  // namespace ripsnav::cert
