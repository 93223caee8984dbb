#include "topology/graph.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/assert.hpp"

namespace ripsnav {

CsrGraph CsrGraph::from_edges(int n, std::span<const std::array<int, 2>> edges) {
  CsrGraph g;
  g.assign(n, edges);
  return g;
}

void CsrGraph::assign(int n, std::span<const std::array<int, 2>> edges) {
  RIPSNAV_ASSERT(n >= 0, "vertex count must be >= 0");
  start.assign(static_cast<std::size_t>(n) + 1, 0);
  bool sorted = true;  // lexicographically, each edge as (a < b): the Rips edge lists
  std::array<int, 2> last{-1, -1};
  for (const auto& e : edges) {
    RIPSNAV_ASSERT(e[0] >= 0 && e[0] < n && e[1] >= 0 && e[1] < n, "edge vertex out of range");
    RIPSNAV_ASSERT(e[0] != e[1], "self-loop in edge list");
    ++start[e[0] + 1];
    ++start[e[1] + 1];
    sorted = sorted && e[0] < e[1] && last < e;
    last = e;
  }
  for (int v = 0; v < n; ++v) start[v + 1] += start[v];
  adj.resize(start[n]);
  static thread_local std::vector<int> fill;
  fill.assign(start.begin(), start.end() - 1);
  if (sorted) {
    // Vertex a's lower neighbours all come from earlier runs, so its own run (its upper
    // neighbours, ascending) lands after them: every list comes out ascending, and a's cursor
    // is not incremented once per edge (a store-to-load chain in the general loop below).
    const std::size_t m = edges.size();
    for (std::size_t k = 0; k < m;) {
      const int a = edges[k][0];
      int* out = adj.data() + fill[a];
      const std::size_t first = k;
      for (; k < m && edges[k][0] == a; ++k) {
        const int b = edges[k][1];
        out[k - first] = b;
        adj[fill[b]++] = a;
      }
      fill[a] += static_cast<int>(k - first);
    }
    return;
  }
  for (const auto& e : edges) {
    adj[fill[e[0]]++] = e[1];
    adj[fill[e[1]]++] = e[0];
  }
  for (int v = 0; v < n; ++v) {
    const auto first = adj.begin() + start[v];
    const auto end = adj.begin() + start[v + 1];
    if (!std::is_sorted(first, end)) std::sort(first, end);
    RIPSNAV_ASSERT(std::adjacent_find(first, end) == end, "duplicate edge in edge list");
  }
}

void CsrGraph::assign_without(const CsrGraph& g, std::span<const std::array<int, 2>> removed) {
  RIPSNAV_ASSERT(&g != this, "assign_without needs another graph");
  const int n = g.num_vertices();
  static thread_local std::vector<std::array<int, 2>> half;  // (vertex, removed neighbour)
  half.clear();
  for (const auto& e : removed) {
    RIPSNAV_ASSERT(e[0] >= 0 && e[0] < n && e[1] >= 0 && e[1] < n && e[0] != e[1], "removed edge out of range");
    half.push_back({e[0], e[1]});
    half.push_back({e[1], e[0]});
  }
  std::sort(half.begin(), half.end());
  start.resize(static_cast<std::size_t>(n) + 1);
  RIPSNAV_ASSERT(half.size() <= g.adj.size(), "more edges removed than the graph has");
  adj.resize(g.adj.size() - half.size());
  int out = 0;
  std::size_t h = 0;
  for (int v = 0; v < n;) {
    // Vertices v .. w - 1 lose nothing: one block copy of their lists.
    const int w = h < half.size() ? half[h][0] : n;
    const int shift = g.start[v] - out;
    for (int x = v; x < w; ++x) start[x] = g.start[x] - shift;
    std::copy(g.adj.begin() + g.start[v], g.adj.begin() + g.start[w], adj.begin() + out);
    out += g.start[w] - g.start[v];
    if (w == n) break;
    start[w] = out;
    for (const int u : g.neighbors(w)) {
      if (h < half.size() && half[h][0] == w && half[h][1] == u) {
        ++h;
        continue;
      }
      adj[static_cast<std::size_t>(out++)] = u;
    }
    RIPSNAV_ASSERT(h == half.size() || half[h][0] != w, "removed edge not in the graph");
    v = w + 1;
  }
  start[static_cast<std::size_t>(n)] = out;
  RIPSNAV_ASSERT(static_cast<std::size_t>(out) == adj.size(), "removed edge not in the graph");
}

int count_components(int n, std::span<const std::array<int, 2>> edges, std::vector<int>& scratch) {
  std::vector<int>& up = scratch;
  up.resize(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v) up[static_cast<std::size_t>(v)] = v;
  const auto find = [&](int v) {
    while (up[static_cast<std::size_t>(v)] != v) {
      up[static_cast<std::size_t>(v)] = up[static_cast<std::size_t>(up[static_cast<std::size_t>(v)])];
      v = up[static_cast<std::size_t>(v)];
    }
    return v;
  };
  int count = n;
  for (const auto& e : edges) {
    const int a = find(e[0]), b = find(e[1]);
    if (a == b) continue;
    up[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    --count;
  }
  return count;
}

int connected_components(const CsrGraph& g, std::vector<int>& label) {
  const int n = g.num_vertices();
  label.assign(n, -1);
  std::vector<int> queue;
  queue.reserve(n);
  int count = 0;
  for (int s = 0; s < n; ++s) {
    if (label[s] != -1) continue;
    label[s] = count;
    queue.clear();
    queue.push_back(s);
    for (std::size_t head = 0; head < queue.size(); ++head) {
      for (int u : g.neighbors(queue[head])) {
        if (label[u] == -1) {
          label[u] = count;
          queue.push_back(u);
        }
      }
    }
    ++count;
  }
  return count;
}

namespace {
// Depths level by level from the roots; with a wanted set, stops after the level below the last
// wanted vertex reached. Returns the deepest level whose vertices' children are all known.
int grow_levels(const CsrGraph& g, std::span<const int> root_links,
                std::span<const std::uint8_t> wanted, int num_wanted, HopTree& out) {
  const int n = g.num_vertices();
  const auto un = static_cast<std::size_t>(n);
  if (out.depth.size() == un && out.parent.size() == un && out.is_leaf.size() == un) {
    for (const int v : out.touched) {
      const auto k = static_cast<std::size_t>(v);
      out.depth[k] = -1;
      out.parent[k] = -1;
      out.is_leaf[k] = 0;
      if (out.has_child.size() == un) out.has_child[k] = 0;
    }
  } else {
    out.depth.assign(un, -1);
    out.parent.assign(un, -1);
    out.is_leaf.assign(un, 0);
    out.has_child.assign(un, 0);
  }
  out.touched.clear();
  auto& queue = out.order;
  queue.clear();
  const bool truncate = !wanted.empty();
  int remaining = num_wanted;
  const auto reach = [&](int u, int d) {
    out.depth[static_cast<std::size_t>(u)] = d;
    queue.push_back(u);
    if (truncate && wanted[static_cast<std::size_t>(u)]) --remaining;
  };
  for (int r : root_links) {
    RIPSNAV_ASSERT(r >= 0 && r < n, "root link out of range");
    if (out.depth[static_cast<std::size_t>(r)] == -1) reach(r, 1);
  }
  int stop = !truncate || remaining > 0 ? n + 1 : 1;  // last level to expand
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const int v = queue[head];
    const int d = out.depth[static_cast<std::size_t>(v)];
    if (d > stop) return stop;
    for (int u : g.neighbors(v)) {
      if (out.depth[static_cast<std::size_t>(u)] != -1) continue;
      reach(u, d + 1);
      if (truncate && remaining == 0 && stop > n) stop = d + 1;
    }
  }
  return n + 1;  // everything reachable was expanded
}
}  // namespace

void bfs_hop_tree(const CsrGraph& g, std::span<const int> root_links, std::span<const double> key,
                  HopTree& out) {
  bfs_hop_tree_until(g, root_links, key, {}, 0, out);
}

void bfs_hop_tree_until(const CsrGraph& g, std::span<const int> root_links,
                        std::span<const double> key, std::span<const std::uint8_t> wanted,
                        int num_wanted, HopTree& out) {
  const int n = g.num_vertices();
  RIPSNAV_ASSERT(static_cast<int>(key.size()) == n, "one key per vertex");
  RIPSNAV_ASSERT(wanted.empty() || static_cast<int>(wanted.size()) == n, "one wanted flag per vertex");
  const int known = grow_levels(g, root_links, wanted, num_wanted, out);
  out.touched.assign(out.order.begin(), out.order.end());  // every write below is to one of them
  const auto& depth = out.depth;
  // Parents are chosen after all depths are known, so the choice cannot depend on visiting order.
  const auto parent_of = [&](int v) {
    const int dv = depth[static_cast<std::size_t>(v)];
    int best = -1;
    for (int u : g.neighbors(v)) {
      if (depth[static_cast<std::size_t>(u)] != dv - 1) continue;
      RIPSNAV_ASSERT(!std::isnan(key[u]), "hop-tree keys must not be NaN");
      if (best == -1 || key[u] < key[best] || (key[u] == key[best] && u < best)) best = u;
    }
    RIPSNAV_ASSERT(best != -1, "BFS vertex without a parent");
    return best;
  };
  if (!wanted.empty() && static_cast<std::size_t>(num_wanted) * 16 < out.order.size()) {
    // Few wanted vertices: decide their leaf status from their neighbours one level down, and
    // give parents only to the ancestors of the wanted leaves.
    for (int q : out.order) {
      const auto k = static_cast<std::size_t>(q);
      if (!wanted[k] || depth[k] > known) continue;
      bool leaf = true;
      for (int w : g.neighbors(q))
        if (leaf && depth[static_cast<std::size_t>(w)] == depth[k] + 1 && parent_of(w) == q) leaf = false;
      out.is_leaf[k] = leaf ? 1 : 0;
      for (int v = q; leaf && depth[static_cast<std::size_t>(v)] >= 2 && out.parent[static_cast<std::size_t>(v)] == -1;
           v = out.parent[static_cast<std::size_t>(v)])
        out.parent[static_cast<std::size_t>(v)] = parent_of(v);
    }
    return;
  }
  if (out.has_child.size() != static_cast<std::size_t>(n)) out.has_child.assign(static_cast<std::size_t>(n), 0);
  for (int v : out.order) {
    if (depth[static_cast<std::size_t>(v)] < 2) continue;
    const int best = parent_of(v);
    out.parent[static_cast<std::size_t>(v)] = best;
    out.has_child[static_cast<std::size_t>(best)] = 1;
  }
  for (int v : out.order)
    if (out.depth[static_cast<std::size_t>(v)] <= known)
      out.is_leaf[static_cast<std::size_t>(v)] = out.has_child[static_cast<std::size_t>(v)] ? 0 : 1;
}

int articulation_points(const CsrGraph& g, std::vector<std::uint8_t>& is_cut) {
  const int n = g.num_vertices();
  is_cut.assign(n, 0);
  static thread_local std::vector<int> disc, low, parent, next, stack;  // reused between calls
  disc.assign(n, -1);
  low.assign(n, 0);
  parent.assign(n, -1);
  next.assign(g.start.begin(), g.start.end() - 1);
  stack.clear();
  int timer = 0, components = 0;
  // Iterative Tarjan: next[v] is the position of the next neighbour of v to explore.
  for (int s = 0; s < n; ++s) {
    if (disc[s] != -1) continue;
    ++components;
    disc[s] = low[s] = timer++;
    stack.push_back(s);
    int root_children = 0;
    while (!stack.empty()) {
      const int v = stack.back();
      const int pv = parent[v], end = g.start[v + 1];
      int lowv = low[v];
      bool descended = false;
      // Scan on to v's next undiscovered neighbour without going back to the stack.
      for (int& at = next[v]; at < end;) {
        const int u = g.adj[at++];
        if (disc[u] == -1) {
          parent[u] = v;
          disc[u] = low[u] = timer++;
          stack.push_back(u);
          if (v == s) ++root_children;
          descended = true;
          break;
        }
        if (u != pv) lowv = std::min(lowv, disc[u]);
      }
      low[v] = lowv;
      if (descended) continue;
      stack.pop_back();
      if (pv == -1) continue;
      low[pv] = std::min(low[pv], lowv);
      if (pv != s && lowv >= disc[pv]) is_cut[pv] = 1;
    }
    if (root_children > 1) is_cut[s] = 1;
  }
  return components;
}

}  // namespace ripsnav
