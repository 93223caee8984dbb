#include "topology/rips.hpp"

#include <algorithm>
#include <cmath>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"
#include "topology/chunked_parallel.hpp"
#include "topology/neighbor_grid.hpp"

namespace ripsnav {

namespace {

// Writes the common elements of two ascending ranges to out (room for the shorter range) and
// returns their number. Branch-free merge: the comparisons are data-dependent and would
// mispredict about half the time.
int intersect_into(const int* a, const int* a_end, const int* b, const int* b_end, int* out) {
  int* w = out;
  while (a != a_end && b != b_end) {
    const int x = *a, y = *b;
    *w = x;
    w += x == y;
    a += x <= y;
    b += y <= x;
  }
  return static_cast<int>(w - out);
}

// Upper neighbour lists are short (a fraction of the degree), where insertion sort wins.
void sort_by_second(std::array<int, 2>* first, std::array<int, 2>* last) {
  for (auto* p = first + (first != last); p < last; ++p) {
    const auto v = *p;
    auto* q = p;
    for (; q != first && (*(q - 1))[1] > v[1]; --q) *q = *(q - 1);
    *q = v;
  }
}

// Edges (i, j > i): one exact test per unordered candidate pair, sorted per i, so the list is
// lexicographic; up_count[i] = number of edges starting at i.
template <int D>
void collect_edges(std::span<const Vec<D>> pts, double R, std::vector<std::array<int, 2>>& edges,
                   std::vector<int>& up_count) {
  const int n = static_cast<int>(pts.size());
  static thread_local NeighborGrid<D> tls_grid;  // kept so repeated builds reuse its storage
  NeighborGrid<D>& grid = tls_grid;              // named: worker threads must use this one
  grid.assign(pts, R);
  up_count.assign(n, 0);
  detail::collect_chunks(
      n,
      [&](int lo, int hi, std::vector<std::array<int, 2>>& out) {
        for (int i = lo; i < hi; ++i) {
          const std::size_t first = out.size();
          const Vec<D>& p = pts[i];
          grid.for_each_candidate_point(p, [&](int j, const Vec<D>& pj) {
            if (j > i && within<D>(p, pj, R)) out.push_back({i, j});
          });
          sort_by_second(out.data() + first, out.data() + out.size());
          up_count[i] = static_cast<int>(out.size() - first);
        }
      },
      edges);
}

// CSR adjacency: lower neighbours (ascending, as edges are scanned in order) followed by the upper
// ones; up_begin[i] is where the upper part of i starts, edge_start[i] the index of i's first edge.
void build_adjacency(const std::vector<std::array<int, 2>>& edges, const std::vector<int>& up_count,
                     std::vector<int>& start, std::vector<int>& adj, std::vector<int>& up_begin,
                     std::vector<int>& edge_start) {
  const int n = static_cast<int>(up_count.size());
  edge_start.resize(static_cast<std::size_t>(n) + 1);
  edge_start[0] = 0;
  for (int i = 0; i < n; ++i) edge_start[i + 1] = edge_start[i] + up_count[i];
  static thread_local std::vector<int> low_fill;
  low_fill.assign(n, 0);
  for (const auto& e : edges) ++low_fill[e[1]];
  start.assign(n + 1, 0);
  for (int i = 0; i < n; ++i) start[i + 1] = start[i] + low_fill[i] + up_count[i];
  adj.resize(2 * edges.size());
  up_begin.resize(n);
  for (int i = 0; i < n; ++i) {
    up_begin[i] = start[i] + low_fill[i];
    low_fill[i] = start[i];
  }
  for (std::size_t e = 0; e < edges.size();) {
    const int i = edges[e][0];
    int* up = adj.data() + up_begin[i];
    for (; e < edges.size() && edges[e][0] == i; ++e) {
      const int j = edges[e][1];
      adj[low_fill[j]++] = i;
      *up++ = j;
    }
  }
}

// Triangles (and in 3D tetrahedra) per lowest vertex i: common upper neighbours (> j) of i and j
// close triangles, common upper neighbours of those with k close tetrahedra. Lexicographic.
template <int D>
void collect_cofaces(const std::vector<int>& start, const std::vector<int>& adj_v,
                     const std::vector<int>& up_begin, std::vector<std::array<int, 3>>& triangles,
                     std::vector<std::array<int, 4>>& tetrahedra) {
  const int n = static_cast<int>(up_begin.size());
  const int* adj = adj_v.data();
  const int* up_end = start.data() + 1;  // up_end[i] = end of i's list
  int max_up = 0;
  for (int i = 0; i < n; ++i) max_up = std::max(max_up, up_end[i] - up_begin[i]);
  detail::collect_chunks(
      n,
      [&](int lo, int hi, std::vector<std::array<int, 3>>& tris,
          std::vector<std::array<int, 4>>& tets) {
        std::vector<int> common(max_up), common2(max_up);
        // Pairs of upper neighbours bound the triangles: reserving it avoids regrowth copies
        // (it over-reserves by about a third on typical sets; untouched capacity costs no pages).
        std::size_t bound = 0;
        for (int i = lo; i < hi; ++i) {
          const auto d = static_cast<std::size_t>(up_end[i] - up_begin[i]);
          bound += d * (d - (d > 0)) / 2;
        }
        tris.reserve(tris.size() + bound);
        for (int i = lo; i < hi; ++i) {
          const int* ui_end = adj + up_end[i];
          for (const int* pj = adj + up_begin[i]; pj != ui_end; ++pj) {
            const int j = *pj;
            const int nc =
                intersect_into(pj + 1, ui_end, adj + up_begin[j], adj + up_end[j], common.data());
            for (int a = 0; a < nc; ++a) {
              const int k = common[a];
              tris.push_back({i, j, k});
              if constexpr (D == 3) {
                const int nc2 = intersect_into(common.data() + a + 1, common.data() + nc,
                                               adj + up_begin[k], adj + up_end[k], common2.data());
                for (int b = 0; b < nc2; ++b) tets.push_back({i, j, k, common2[b]});
              }
            }
          }
        }
      },
      triangles, tetrahedra);
}

}  // namespace

template <int D>
RipsComplex<D> RipsComplex<D>::build(std::span<const Vec<D>> pts, double R) {
  RipsComplex cx;
  cx.rebuild(pts, R);
  return cx;
}

template <int D>
void RipsComplex<D>::rebuild(std::span<const Vec<D>> pts, double R) {
  RIPSNAV_ASSERT(std::isfinite(R) && R >= 0.0, "Rips radius must be finite and >= 0");
  R_ = R;
  static thread_local std::vector<int> up_count, up_begin;
  collect_edges<D>(pts, R, edges_, up_count);
  build_adjacency(edges_, up_count, adj_start_, adj_, up_begin, edge_start_);
  if (tris_) {
    collect_cofaces<D>(adj_start_, adj_, up_begin, triangles_, tetrahedra_);
  } else {
    triangles_.clear();
    tetrahedra_.clear();
  }
}

namespace {

// out = the elements of `kept` that pass keep(), merged with the sorted `added` (disjoint).
template <class T, class Keep>
void merge_kept(const std::vector<T>& kept, Keep&& keep, const std::vector<T>& added,
                std::vector<T>& out) {
  out.clear();
  out.reserve(kept.size() + added.size());
  auto a = added.begin();
  for (const T& t : kept) {
    if (!keep(t)) continue;
    for (; a != added.end() && *a < t; ++a) out.push_back(*a);
    out.push_back(t);
  }
  out.insert(out.end(), a, added.end());
}

}  // namespace

template <int D>
void RipsComplex<D>::update(std::span<const Vec<D>> pts, std::span<const std::uint8_t> moved) {
  const int n = static_cast<int>(pts.size());
  RIPSNAV_ASSERT(n == num_vertices() && moved.size() == pts.size(),
                 "update needs the same vertices as the complex");
  const auto still = [&](int v) { return moved[static_cast<std::size_t>(v)] == 0; };
  // Edges with a moved endpoint, each once (from its smaller moved endpoint when both moved).
  static thread_local NeighborGrid<D> grid;
  static thread_local std::vector<std::array<int, 2>> new_edges, edges;
  static thread_local std::vector<std::array<int, 3>> new_tris, tris;
  static thread_local std::vector<std::array<int, 4>> new_tets, tets;
  static thread_local std::vector<int> up_count, up_begin, mark, common, common2;
  grid.assign(pts, R_);
  new_edges.clear();
  for (int i = 0; i < n; ++i) {
    if (still(i)) continue;
    grid.for_each_candidate_point(pts[i], [&](int j, const Vec<D>& pj) {
      if (j == i || (!still(j) && j < i) || !within<D>(pts[i], pj, R_)) return;
      new_edges.push_back({std::min(i, j), std::max(i, j)});
    });
  }
  std::sort(new_edges.begin(), new_edges.end());
  merge_kept(edges_, [&](const std::array<int, 2>& e) { return still(e[0]) && still(e[1]); },
             new_edges, edges);
  edges_.swap(edges);
  up_count.assign(static_cast<std::size_t>(n), 0);
  for (const auto& e : edges_) ++up_count[static_cast<std::size_t>(e[0])];
  build_adjacency(edges_, up_count, adj_start_, adj_, up_begin, edge_start_);
  if (!tris_) return;
  // Cofaces with a moved vertex, each emitted by its smallest moved vertex m: m's neighbours,
  // marked, and their common upper neighbours close triangles (and tetrahedra).
  mark.assign(static_cast<std::size_t>(n), -1);
  new_tris.clear();
  new_tets.clear();
  const auto first_moved = [&](auto s) {
    for (int v : s)
      if (!still(v)) return v;
    return -1;
  };
  for (int m = 0; m < n; ++m) {
    if (still(m)) continue;
    const auto nm = neighbors(m);
    for (int v : nm) mark[static_cast<std::size_t>(v)] = m;
    common.resize(nm.size());
    common2.resize(nm.size());
    for (int j : nm) {
      int nc = 0;
      for (int k : neighbors(j))
        if (k > j && mark[static_cast<std::size_t>(k)] == m) common[static_cast<std::size_t>(nc++)] = k;
      for (int a = 0; a < nc; ++a) {
        const int k = common[static_cast<std::size_t>(a)];
        std::array<int, 3> t{m, j, k};
        std::sort(t.begin(), t.end());
        if (first_moved(t) == m) new_tris.push_back(t);
        if constexpr (D == 3) {
          const auto nk = neighbors(k);
          const int nc2 = intersect_into(common.data() + a + 1, common.data() + nc, nk.data(),
                                         nk.data() + nk.size(), common2.data());
          for (int b = 0; b < nc2; ++b) {
            std::array<int, 4> q{m, j, k, common2[static_cast<std::size_t>(b)]};
            std::sort(q.begin(), q.end());
            if (first_moved(q) == m) new_tets.push_back(q);
          }
        }
      }
    }
  }
  const auto all_still = [&](const auto& s) { return first_moved(s) < 0; };
  std::sort(new_tris.begin(), new_tris.end());
  merge_kept(triangles_, all_still, new_tris, tris);
  triangles_.swap(tris);
  if constexpr (D == 3) {
    std::sort(new_tets.begin(), new_tets.end());
    merge_kept(tetrahedra_, all_still, new_tets, tets);
    tetrahedra_.swap(tets);
  }
}

template <int D>
void RipsComplex<D>::coface_apexes(std::span<const int> simplex, std::vector<int>& out) const {
  out.clear();
  RIPSNAV_ASSERT(simplex.size() >= 2, "coface_apexes needs at least two vertices");
  const auto n0 = neighbors(simplex[0]);
  const auto n1 = neighbors(simplex[1]);
  out.resize(std::min(n0.size(), n1.size()));
  out.resize(intersect_into(n0.data(), n0.data() + n0.size(), n1.data(), n1.data() + n1.size(),
                            out.data()));
  for (std::size_t m = 2; m < simplex.size() && !out.empty(); ++m) {
    // In-place intersection: the write position never passes the read position.
    const auto nm = neighbors(simplex[m]);
    const int* b = nm.data();
    const int* b_end = b + nm.size();
    std::size_t w = 0;
    for (std::size_t r = 0; r < out.size() && b != b_end;) {
      if (out[r] < *b) {
        ++r;
      } else if (*b < out[r]) {
        ++b;
      } else {
        out[w++] = out[r++];
        ++b;
      }
    }
    out.resize(w);
  }
}

template <int D>
std::span<const std::array<int, D>> RipsComplex<D>::ridges() const {
  if constexpr (D == 2) {
    return edges_;
  } else {
    return triangles_;
  }
}

template class RipsComplex<2>;
template class RipsComplex<3>;

}  // namespace ripsnav
