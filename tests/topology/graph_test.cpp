#include "topology/graph.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "geometry/rng.hpp"

#include <algorithm>
#include <random>
#include <vector>

namespace ripsnav {
namespace {

using Edges = std::vector<std::array<int, 2>>;

std::vector<int> nbrs(const CsrGraph& g, int v) {
  const auto s = g.neighbors(v);
  return {s.begin(), s.end()};
}

TEST(Graph, FromEdgesSortsNeighbours) {
  const Edges edges{{3, 0}, {0, 1}, {2, 0}, {1, 2}};
  const auto g = CsrGraph::from_edges(5, edges);
  EXPECT_EQ(g.num_vertices(), 5);
  EXPECT_EQ(nbrs(g, 0), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(nbrs(g, 1), (std::vector<int>{0, 2}));
  EXPECT_EQ(nbrs(g, 2), (std::vector<int>{0, 1}));
  EXPECT_EQ(nbrs(g, 3), (std::vector<int>{0}));
  EXPECT_TRUE(g.neighbors(4).empty());
}

TEST(Graph, EmptyGraph) {
  const auto g = CsrGraph::from_edges(0, {});
  std::vector<int> label{7};
  EXPECT_EQ(connected_components(g, label), 0);
  EXPECT_TRUE(label.empty());
  std::vector<std::uint8_t> cut;
  articulation_points(g, cut);
  EXPECT_TRUE(cut.empty());
}

TEST(Graph, ComponentsLabelledBySmallestVertex) {
  // {0,4}, {1,2,5}, {3}
  const Edges edges{{5, 2}, {4, 0}, {1, 5}};
  const auto g = CsrGraph::from_edges(6, edges);
  std::vector<int> label;
  EXPECT_EQ(connected_components(g, label), 3);
  EXPECT_EQ(label, (std::vector<int>{0, 1, 1, 2, 0, 1}));
}

TEST(Graph, CountComponentsMatchesLabels) {
  const Edges edges{{5, 2}, {4, 0}, {1, 5}};
  std::vector<int> scratch;
  EXPECT_EQ(count_components(6, edges, scratch), 3);
  EXPECT_EQ(count_components(6, {}, scratch), 6);
  EXPECT_EQ(count_components(0, {}, scratch), 0);
  Rng rng(3);
  for (int trial = 0; trial < 50; ++trial) {
    Edges random;
    for (int k = 0; k < 40; ++k) {
      const int a = static_cast<int>(rng.below(60)), b = static_cast<int>(rng.below(60));
      if (a == b) continue;
      const std::array<int, 2> e{std::min(a, b), std::max(a, b)};
      if (std::find(random.begin(), random.end(), e) == random.end()) random.push_back(e);
    }
    std::vector<int> label;
    ASSERT_EQ(count_components(60, random, scratch),
              connected_components(CsrGraph::from_edges(60, random), label));
  }
}

TEST(Graph, AssignReusesAndMatchesFromEdges) {
  CsrGraph g = CsrGraph::from_edges(6, Edges{{0, 1}, {1, 2}, {2, 5}});
  const Edges second{{3, 4}, {0, 4}, {0, 3}};
  g.assign(5, second);
  const CsrGraph want = CsrGraph::from_edges(5, second);
  EXPECT_EQ(g.start, want.start);
  EXPECT_EQ(g.adj, want.adj);
  EXPECT_EQ(std::vector<int>(g.neighbors(0).begin(), g.neighbors(0).end()), (std::vector<int>{3, 4}));
}

// Root links {0, 1}; 2 is adjacent to both, 3 adjacent to 2 and 4, 4 adjacent to 1.
//   root - 0 - 2 - 3
//   root - 1 - 2,  1 - 4 - 3
HopTree tree_for(const Edges& edges, const std::vector<double>& key) {
  HopTree t;
  const std::vector<int> roots{0, 1};
  bfs_hop_tree(CsrGraph::from_edges(6, edges), roots, key, t);
  return t;
}

TEST(Graph, HopTreeTieBreakByKeyThenId) {
  const Edges edges{{0, 2}, {1, 2}, {2, 3}, {1, 4}, {4, 3}};
  {
    const auto t = tree_for(edges, {0, 0, 0, 0, 0, 0});
    EXPECT_EQ(t.depth, (std::vector<int>{1, 1, 2, 3, 2, -1}));
    EXPECT_EQ(t.parent, (std::vector<int>{-1, -1, 0, 2, 1, -1}));  // equal keys: smaller id
    EXPECT_EQ(t.is_leaf, (std::vector<std::uint8_t>{0, 0, 0, 1, 1, 0}));
  }
  {
    const auto t = tree_for(edges, {5, 1, 0, 0, -1, 0});  // key decides before id
    EXPECT_EQ(t.parent, (std::vector<int>{-1, -1, 1, 4, 1, -1}));
    EXPECT_EQ(t.is_leaf, (std::vector<std::uint8_t>{1, 0, 1, 1, 0, 0}));
  }
}

TEST(Graph, HopTreeIndependentOfEdgeOrder) {
  Edges edges{{0, 2}, {1, 2}, {2, 3}, {1, 4}, {4, 3}, {0, 4}, {3, 5}};
  const std::vector<double> key{2, 2, 1, 1, 1, 0};
  const auto ref = tree_for(edges, key);
  std::mt19937 rng(3);
  for (int rep = 0; rep < 20; ++rep) {
    std::shuffle(edges.begin(), edges.end(), rng);
    for (auto& e : edges)
      if (rng() & 1) std::swap(e[0], e[1]);
    const auto t = tree_for(edges, key);
    EXPECT_EQ(t.depth, ref.depth);
    EXPECT_EQ(t.parent, ref.parent);
    EXPECT_EQ(t.is_leaf, ref.is_leaf);
  }
  EXPECT_EQ(ref.parent, (std::vector<int>{-1, -1, 0, 2, 0, 3}));  // 4: keys tie at 2, id 0 < 1
}

TEST(Graph, HopTreeRootOrderAndDuplicatesIrrelevant) {
  const Edges edges{{0, 1}, {1, 2}};
  const auto g = CsrGraph::from_edges(3, edges);
  const std::vector<double> key{0, 0, 0};
  HopTree a, b;
  const std::vector<int> r1{2, 0, 2};
  const std::vector<int> r2{0, 2};
  bfs_hop_tree(g, r1, key, a);
  bfs_hop_tree(g, r2, key, b);
  EXPECT_EQ(a.depth, (std::vector<int>{1, 2, 1}));
  EXPECT_EQ(a.parent, (std::vector<int>{-1, 0, -1}));
  EXPECT_EQ(a.is_leaf, (std::vector<std::uint8_t>{0, 1, 1}));
  EXPECT_EQ(a.depth, b.depth);
  EXPECT_EQ(a.parent, b.parent);
}

Edges random_graph(std::mt19937_64& rng, int n, double p) {
  Edges e;
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (u(rng) < p) e.push_back({i, j});
  std::shuffle(e.begin(), e.end(), rng);
  return e;
}

// The truncated tree agrees with the full one wherever it claims to: depth and parent up to
// level L + 1, is_leaf for every wanted vertex, and it is really truncated on a long path.
TEST(Graph, TruncatedHopTreeAgreesWithFullTree) {
  std::mt19937_64 rng(29);
  int truncated = 0, paths = 0, sparse_cases = 0;
  for (int rep = 0; rep < 300; ++rep) {
    const int n = 5 + rep % 120;
    const auto g = CsrGraph::from_edges(n, random_graph(rng, n, 2.5 / n));
    std::vector<double> key(n);
    for (auto& k : key) k = static_cast<double>(rng() % 3);
    const std::vector<int> roots{static_cast<int>(rng() % n)};
    std::vector<std::uint8_t> wanted(n, 0);
    int num = 0;
    for (int v = 0; v < n; ++v)
      if (rng() % (rep % 3 == 0 ? 48 : 8) == 0) {
        wanted[v] = 1;
        ++num;
      }
    HopTree full, part;
    bfs_hop_tree(g, roots, key, full);
    bfs_hop_tree_until(g, roots, key, wanted, num, part);
    int deepest = 1;  // the roots' level is always expanded
    bool all_reached = true;
    for (int v = 0; v < n; ++v)
      if (wanted[v]) {
        all_reached = all_reached && full.depth[v] > 0;
        deepest = std::max(deepest, full.depth[v]);
      }
    const bool sparse = static_cast<std::size_t>(num) * 16 < part.order.size();
    for (int v = 0; v < n; ++v) {
      const bool exact = !all_reached || (full.depth[v] >= 0 && full.depth[v] <= deepest + 1);
      if (exact) {
        ASSERT_EQ(part.depth[v], full.depth[v]) << rep << " " << v;
        if (!sparse) {
          ASSERT_EQ(part.parent[v], full.parent[v]) << rep << " " << v;
        }
      } else {
        ASSERT_EQ(part.depth[v], -1) << rep << " " << v;
        ++truncated;
      }
      if (!wanted[v]) continue;
      ASSERT_EQ(part.is_leaf[v], full.is_leaf[v]) << rep << " " << v;
      if (!full.is_leaf[v]) continue;
      ++paths;
      for (int u = v; u >= 0; u = full.parent[u]) ASSERT_EQ(part.parent[u], full.parent[u]) << rep << " " << u;
    }
    sparse_cases += sparse;
  }
  EXPECT_GT(truncated, 100);  // the cases do exercise the early stop,
  EXPECT_GT(paths, 100);      // wanted leaves
  EXPECT_GT(sparse_cases, 20);  // and the few-wanted path
  // Path 0 - 1 - ... - 9 rooted at 0, wanted {2}: levels up to 4 (vertex 3) are built.
  Edges path;
  for (int v = 0; v + 1 < 10; ++v) path.push_back({v, v + 1});
  const auto g = CsrGraph::from_edges(10, path);
  std::vector<std::uint8_t> wanted(10, 0);
  wanted[2] = 1;
  HopTree t;
  const std::vector<int> root{0};
  bfs_hop_tree_until(g, root, std::vector<double>(10, 0.0), wanted, 1, t);
  EXPECT_EQ(t.depth, (std::vector<int>{1, 2, 3, 4, -1, -1, -1, -1, -1, -1}));
  EXPECT_EQ(t.parent, (std::vector<int>{-1, 0, 1, 2, -1, -1, -1, -1, -1, -1}));
  EXPECT_EQ(t.is_leaf[2], 0);
}

// A tree object reused across builds (it resets only what its last build wrote) reads exactly
// like a fresh one: same graph size with other roots, wanted sets and edges, and size changes.
TEST(Graph, ReusedHopTreeEqualsFreshOne) {
  std::mt19937_64 rng(31);
  HopTree kept;
  int early_stops = 0;
  for (int rep = 0; rep < 400; ++rep) {
    const int n = rep % 50 == 49 ? 30 : 60;  // now and then another size
    const auto g = CsrGraph::from_edges(n, random_graph(rng, n, (rep % 2 ? 1.5 : 3.0) / n));
    std::vector<double> key(n);
    for (auto& k : key) k = static_cast<double>(rng() % 3);
    const std::vector<int> roots{static_cast<int>(rng() % n)};
    std::vector<std::uint8_t> wanted(n, 0);
    int num = 0;
    if (rep % 4 != 0)
      for (int v = 0; v < n; ++v)
        if (rng() % (rep % 3 == 0 ? 40 : 6) == 0) {
          wanted[v] = 1;
          ++num;
        }
    HopTree fresh;
    if (num == 0) {
      bfs_hop_tree(g, roots, key, fresh);
      bfs_hop_tree(g, roots, key, kept);
    } else {
      bfs_hop_tree_until(g, roots, key, wanted, num, fresh);
      bfs_hop_tree_until(g, roots, key, wanted, num, kept);
    }
    ASSERT_EQ(kept.depth, fresh.depth) << rep;
    ASSERT_EQ(kept.parent, fresh.parent) << rep;
    ASSERT_EQ(kept.is_leaf, fresh.is_leaf) << rep;
    ASSERT_EQ(kept.order, fresh.order) << rep;
    early_stops += static_cast<int>(fresh.order.size()) < n &&
                   std::count(fresh.depth.begin(), fresh.depth.end(), -1) > 0 && num > 0;
  }
  EXPECT_GT(early_stops, 50);  // the reuse does meet partly built trees
}

TEST(Graph, HopTreeMatchesDefinitionOnRandomGraphs) {
  std::mt19937_64 rng(17);
  for (int rep = 0; rep < 40; ++rep) {
    const int n = 5 + rep;
    const auto g = CsrGraph::from_edges(n, random_graph(rng, n, 2.5 / n));
    std::vector<double> key(n);
    for (auto& k : key) k = static_cast<double>(rng() % 3);  // many ties
    const std::vector<int> roots{static_cast<int>(rng() % n), static_cast<int>(rng() % n)};
    HopTree t;
    bfs_hop_tree(g, roots, key, t);
    // Depths by relaxation to a fixed point.
    std::vector<int> depth(n, -1);
    for (int r : roots) depth[r] = 1;
    for (bool changed = true; changed;) {
      changed = false;
      for (int v = 0; v < n; ++v)
        for (int u : g.neighbors(v))
          if (depth[u] > 0 && (depth[v] < 0 || depth[u] + 1 < depth[v])) {
            depth[v] = depth[u] + 1;
            changed = true;
          }
    }
    ASSERT_EQ(t.depth, depth);
    for (int v = 0; v < n; ++v) {
      int want = -1;
      if (depth[v] >= 2)
        for (int u = 0; u < n; ++u) {
          const auto nb = g.neighbors(v);
          if (depth[u] != depth[v] - 1 || std::find(nb.begin(), nb.end(), u) == nb.end()) continue;
          if (want < 0 || key[u] < key[want] || (key[u] == key[want] && u < want)) want = u;
        }
      ASSERT_EQ(t.parent[v], want) << v;
      bool child = false;
      for (int w = 0; w < n; ++w) child = child || t.parent[w] == v;
      ASSERT_EQ(t.is_leaf[v], depth[v] > 0 && !child) << v;
    }
  }
}

TEST(Graph, ArticulationPointsHandBuilt) {
  std::vector<std::uint8_t> cut;
  articulation_points(CsrGraph::from_edges(3, Edges{{0, 1}, {1, 2}}), cut);
  EXPECT_EQ(cut, (std::vector<std::uint8_t>{0, 1, 0}));
  articulation_points(CsrGraph::from_edges(3, Edges{{0, 1}, {1, 2}, {0, 2}}), cut);
  EXPECT_EQ(cut, (std::vector<std::uint8_t>{0, 0, 0}));
  // Two triangles sharing vertex 2, plus a pendant 5 on 0 and an isolated 6.
  EXPECT_EQ(articulation_points(
                CsrGraph::from_edges(7, Edges{{0, 1}, {1, 2}, {0, 2}, {2, 3}, {3, 4}, {2, 4}, {0, 5}}), cut),
            2);  // it also counts the components: the isolated 6 is one
  EXPECT_EQ(cut, (std::vector<std::uint8_t>{1, 0, 1, 0, 0, 0, 0}));
  // Star centred at 0 (the DFS root): a cut vertex through the root rule.
  articulation_points(CsrGraph::from_edges(4, Edges{{0, 1}, {0, 2}, {0, 3}}), cut);
  EXPECT_EQ(cut, (std::vector<std::uint8_t>{1, 0, 0, 0}));
}

int components_without(const CsrGraph& g, int removed) {
  const int n = g.num_vertices();
  std::vector<char> seen(n, 0);
  int count = 0;
  for (int s = 0; s < n; ++s) {
    if (s == removed || seen[s]) continue;
    ++count;
    std::vector<int> stack{s};
    seen[s] = 1;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int u : g.neighbors(v))
        if (u != removed && !seen[u]) {
          seen[u] = 1;
          stack.push_back(u);
        }
    }
  }
  return count;
}

// Lexicographic edge lists (the Rips complex's) take a faster fill: the same graph as from the
// same edges in any order or orientation.
TEST(Graph, SortedEdgeListsGiveTheSameGraph) {
  std::mt19937_64 rng(7);
  for (int rep = 0; rep < 40; ++rep) {
    const int n = 3 + rep % 25;
    Edges sorted = random_graph(rng, n, (1.0 + rep % 5) / n);
    for (auto& e : sorted) e = {std::min(e[0], e[1]), std::max(e[0], e[1])};
    std::sort(sorted.begin(), sorted.end());
    Edges shuffled = sorted;
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    for (auto& e : shuffled)
      if (rng() % 2) std::swap(e[0], e[1]);
    const CsrGraph a = CsrGraph::from_edges(n, sorted), b = CsrGraph::from_edges(n, shuffled);
    ASSERT_EQ(a.start, b.start) << rep;
    ASSERT_EQ(a.adj, b.adj) << rep;
    for (int v = 0; v < n; ++v)
      ASSERT_TRUE(std::is_sorted(a.neighbors(v).begin(), a.neighbors(v).end())) << rep;
  }
}

// A graph without some of its edges, copied in blocks, equals the graph built from the others;
// an edge that is not in the graph is refused.
TEST(Graph, AssignWithoutEqualsTheGraphOfTheOtherEdges) {
  std::mt19937_64 rng(11);
  for (int rep = 0; rep < 40; ++rep) {
    const int n = 2 + rep % 30;
    Edges all = random_graph(rng, n, (1.0 + rep % 5) / n);
    std::shuffle(all.begin(), all.end(), rng);
    const std::size_t cut = all.empty() ? 0 : rng() % (all.size() + 1);
    const Edges removed(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(cut));
    const Edges kept(all.begin() + static_cast<std::ptrdiff_t>(cut), all.end());
    const CsrGraph g = CsrGraph::from_edges(n, all);
    CsrGraph h = CsrGraph::from_edges(3, Edges{{0, 1}});  // reused storage
    h.assign_without(g, removed);
    const CsrGraph want = CsrGraph::from_edges(n, kept);
    ASSERT_EQ(h.start, want.start) << rep;
    ASSERT_EQ(h.adj, want.adj) << rep;
  }
  const CsrGraph path = CsrGraph::from_edges(3, Edges{{0, 1}, {1, 2}});
  CsrGraph h;
  EXPECT_DEATH(h.assign_without(path, Edges{{0, 2}}), "not in the graph");
}

TEST(Graph, ArticulationPointsMatchBruteForce) {
  std::mt19937_64 rng(99);
  for (int rep = 0; rep < 60; ++rep) {
    const int n = 2 + rep % 30;
    const double p = (1.0 + rep % 4) / n;
    const auto g = CsrGraph::from_edges(n, random_graph(rng, n, p));
    std::vector<std::uint8_t> cut;
    const int counted = articulation_points(g, cut);
    std::vector<int> label;
    const int base = connected_components(g, label);
    ASSERT_EQ(counted, base) << "rep " << rep;
    for (int v = 0; v < n; ++v)
      ASSERT_EQ(cut[v], components_without(g, v) > base ? 1 : 0) << "rep " << rep << " v " << v;
  }
}

TEST(Graph, ArticulationPointsLongPathNoRecursion) {
  // 1e6 vertices in a path: recursion would overflow the stack.
  const int n = 1000000;
  Edges e;
  for (int i = 0; i + 1 < n; ++i) e.push_back({i, i + 1});
  std::vector<std::uint8_t> cut;
  EXPECT_EQ(articulation_points(CsrGraph::from_edges(n, e), cut), 1);
  EXPECT_EQ(cut[0], 0);
  EXPECT_EQ(cut[n - 1], 0);
  EXPECT_EQ(std::count(cut.begin(), cut.end(), 1), n - 2);
}

}  // namespace
}  // namespace ripsnav
