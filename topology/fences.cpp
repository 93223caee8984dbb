#include "topology/fences.hpp"

#include <algorithm>

#include "geometry/assert.hpp"
#include "geometry/predicates.hpp"
#include "topology/chunked_parallel.hpp"

namespace ripsnav {

namespace {

// Coface apexes of ridges visited in lexicographic order, by stamping neighbour lists instead of
// merging them: one pass over N(r[0]) per first vertex (and over N(r[1]) per first edge in 3D),
// then one pass over the last vertex's list per ridge.
template <int D>
class ApexFinder {
 public:
  // mark and mark2 are caller-owned scratch (reused across calls), resized and reset here.
  ApexFinder(const RipsComplex<D>& cx, std::vector<int>& mark, std::vector<int>& mark2)
      : cx_(cx), mark_(mark), mark2_(mark2) {
    mark_.assign(cx.num_vertices(), -1);
    mark2_.assign(D == 3 ? cx.num_vertices() : 0, -1);
    int max_deg = 0;
    for (int v = 0; v < cx.num_vertices(); ++v)
      max_deg = std::max(max_deg, static_cast<int>(cx.neighbors(v).size()));
    out_.resize(max_deg);
  }

  // Apexes of ridge r, ascending; valid until the next call.
  std::span<const int> find(const std::array<int, D>& r) {
    if (r[0] != first_) {
      first_ = r[0];
      for (int v : cx_.neighbors(first_)) mark_[v] = first_;
      second_ = -1;
    }
    const int* mark = mark_.data();
    int want = first_;
    if constexpr (D == 3) {
      if (r[1] != second_) {
        second_ = r[1];
        ++stamp2_;
        for (int v : cx_.neighbors(second_))
          if (mark_[v] == first_) mark2_[v] = stamp2_;
      }
      mark = mark2_.data();
      want = stamp2_;
    }
    int* w = out_.data();
    for (int v : cx_.neighbors(r[D - 1])) {
      *w = v;
      w += mark[v] == want;  // branch-free: the test is unpredictable
    }
    return {out_.data(), w};
  }

 private:
  const RipsComplex<D>& cx_;
  std::vector<int>& mark_;
  std::vector<int>& mark2_;
  std::vector<int> out_;
  int first_ = -1, second_ = -1, stamp2_ = -1;
};

// Appends ridge's fence to out when it is one.
template <int D>
void add_fence(const std::array<int, D>& ridge, ApexFinder<D>& finder, std::span<const Vec<D>> pts,
               double R, double delta, std::vector<Fence<D>>& out) {
  std::array<Vec<D>, D> v;
  for (int m = 0; m < D; ++m) v[m] = pts[ridge[m]];
  const std::span<const Vec<D>> fence(v);
  if (!affinely_independent<D>(fence)) return;
  bool pos = false, neg = false;
  for (int a : finder.find(ridge)) {
    const Side s = side_of_fence<D>(fence, pts[a]);
    pos |= s == Side::Positive;
    neg |= s == Side::Negative;
    if (pos && neg) return;
  }
  Fence<D>& f = out.emplace_back();
  f.simplex = ridge;
  f.outer_positive = !pos;
  f.outer_negative = !neg;
  if (f.outer_positive) f.node_positive = virtual_node<D>(fence, Side::Positive, R, delta);
  if (f.outer_negative) f.node_negative = virtual_node<D>(fence, Side::Negative, R, delta);
}

// The ridges of cx among the vertices of `set` (ascending ids, stamped in mark), appended to out.
// local / start: scratch for the set's induced adjacency (higher neighbours only).
template <int D>
void ridges_within(const RipsComplex<D>& cx, std::span<const int> set, std::vector<int>& mark,
                   int stamp, std::vector<int>& local, std::vector<int>& start,
                   std::vector<std::array<int, D>>& out) {
  for (const int v : set) mark[static_cast<std::size_t>(v)] = stamp;
  local.clear();
  start.assign(1, 0);
  for (const int a : set) {
    for (const int b : cx.neighbors(a))
      if (b > a && mark[static_cast<std::size_t>(b)] == stamp) local.push_back(b);
    start.push_back(static_cast<int>(local.size()));
  }
  for (std::size_t i = 0; i < set.size(); ++i) {
    const int* lo = local.data() + start[i];
    const int* hi = local.data() + start[i + 1];
    for (const int* b = lo; b != hi; ++b) {
      if constexpr (D == 2) {
        out.push_back({set[i], *b});
      } else {
        // Common higher neighbours of a and b inside the set: merge a's list after b with b's.
        const auto j = static_cast<std::size_t>(std::lower_bound(set.begin(), set.end(), *b) - set.begin());
        const int* p = b + 1;
        const int* q = local.data() + start[j];
        const int* qe = local.data() + start[j + 1];
        while (p != hi && q != qe) {
          if (*p < *q) ++p;
          else if (*q < *p) ++q;
          else {
            out.push_back({set[i], *b, *p});
            ++p, ++q;
          }
        }
      }
    }
  }
}

// Sorts and dedupes simplices by one 64-bit key each (ids below 2^(64/D), lexicographic order
// kept), several times faster than comparing arrays; larger ids compare arrays.
template <int D>
void sort_unique(std::vector<std::array<int, D>>& s, int n) {
  constexpr int kBits = 64 / D;
  if (n > 0 && static_cast<std::uint64_t>(n - 1) >> kBits == 0) {
    static thread_local std::vector<std::uint64_t> keys;
    keys.clear();
    for (const auto& r : s) {
      std::uint64_t k = 0;
      for (int m = 0; m < D; ++m) k = (k << kBits) | static_cast<std::uint64_t>(r[m]);
      keys.push_back(k);
    }
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    constexpr std::uint64_t kMask = (std::uint64_t{1} << kBits) - 1;
    s.resize(keys.size());
    for (std::size_t i = 0; i < keys.size(); ++i)
      for (int m = 0; m < D; ++m)
        s[i][m] = static_cast<int>((keys[i] >> (kBits * (D - 1 - m))) & kMask);
    return;
  }
  std::sort(s.begin(), s.end());
  s.erase(std::unique(s.begin(), s.end()), s.end());
}

}  // namespace

template <int D>
void ridges_to_recompute(const RipsComplex<D>& cx, std::span<const std::uint8_t> moved,
                         std::span<const std::array<int, 2>> old_edges,
                         std::vector<std::array<int, D>>& out) {
  RIPSNAV_ASSERT(moved.size() == static_cast<std::size_t>(cx.num_vertices()), "moved flags per vertex");
  out.clear();
  static thread_local std::vector<std::array<int, 2>> old_nbrs;  // (mover, old neighbour)
  static thread_local std::vector<int> mark, set, local, start;
  old_nbrs.clear();
  for (const auto& e : old_edges) {
    if (moved[static_cast<std::size_t>(e[0])]) old_nbrs.push_back({e[0], e[1]});
    if (moved[static_cast<std::size_t>(e[1])]) old_nbrs.push_back({e[1], e[0]});
  }
  std::sort(old_nbrs.begin(), old_nbrs.end());
  mark.assign(moved.size(), -1);
  int stamp = 0;
  std::size_t k = 0;
  if constexpr (D == 2) {
    // The ridges are the complex's edges: flag them by index, and the list comes out in order
    // and without repeats, with no sort (neighbouring movers share most of their ridges).
    static thread_local std::vector<std::uint8_t> listed;
    listed.assign(cx.edges().size(), 0);
    const auto flag_within = [&](std::span<const int> within) {
      for (const int v : within) mark[static_cast<std::size_t>(v)] = stamp;
      for (const int a : within) {
        const auto nb = cx.neighbors(a);
        const int* up = std::upper_bound(nb.data(), nb.data() + nb.size(), a);
        const int first = cx.first_edge(a);
        for (const int* b = up; b != nb.data() + nb.size(); ++b)
          if (mark[static_cast<std::size_t>(*b)] == stamp) listed[static_cast<std::size_t>(first + (b - up))] = 1;
      }
      ++stamp;
    };
    for (int m = 0; m < cx.num_vertices(); ++m) {
      if (!moved[static_cast<std::size_t>(m)]) continue;
      set.assign(cx.neighbors(m).begin(), cx.neighbors(m).end());
      set.push_back(m);
      flag_within(set);
      set.clear();
      while (k < old_nbrs.size() && old_nbrs[k][0] < m) ++k;
      for (; k < old_nbrs.size() && old_nbrs[k][0] == m; ++k) set.push_back(old_nbrs[k][1]);
      flag_within(set);
    }
    const auto& edges = cx.edges();
    for (std::size_t e = 0; e < edges.size(); ++e)
      if (listed[e]) out.push_back(edges[e]);
    return;
  }
  for (int m = 0; m < cx.num_vertices(); ++m) {
    if (!moved[static_cast<std::size_t>(m)]) continue;
    // After the move: the ridges through m and those among its neighbours.
    set.clear();
    const auto nb = cx.neighbors(m);
    const auto at = std::lower_bound(nb.begin(), nb.end(), m);
    set.insert(set.end(), nb.begin(), at);
    set.push_back(m);
    set.insert(set.end(), at, nb.end());
    ridges_within<D>(cx, set, mark, stamp++, local, start, out);
    // Before: the ridges (of cx) among its old neighbours.
    set.clear();
    while (k < old_nbrs.size() && old_nbrs[k][0] < m) ++k;
    for (; k < old_nbrs.size() && old_nbrs[k][0] == m; ++k) set.push_back(old_nbrs[k][1]);
    ridges_within<D>(cx, set, mark, stamp++, local, start, out);
  }
  sort_unique<D>(out, cx.num_vertices());
}

template <int D>
std::vector<Fence<D>> find_fences(const RipsComplex<D>& cx, std::span<const Vec<D>> pts, double R,
                                  double delta) {
  RIPSNAV_ASSERT(static_cast<int>(pts.size()) == cx.num_vertices(),
                 "fence points must be the complex's vertices");
  // The ridges are enumerated from the adjacency (per lowest vertex, lexicographically), so that
  // a complex that does not list its triangles (RipsComplex::set_triangles) works too.
  std::vector<Fence<D>> fences;
  detail::collect_chunks(
      cx.num_vertices(),
      [&](int lo, int hi, std::vector<Fence<D>>& out) {
        static thread_local std::vector<int> mark, mark2;
        ApexFinder<D> finder(cx, mark, mark2);
        for (int a = lo; a < hi; ++a) {
          const auto na = cx.neighbors(a);
          const int* up = std::upper_bound(na.data(), na.data() + na.size(), a);
          const int* end = na.data() + na.size();
          for (const int* b = up; b != end; ++b) {
            if constexpr (D == 2) {
              add_fence<D>({a, *b}, finder, pts, R, delta, out);
            } else {
              const auto nb = cx.neighbors(*b);
              const int* p = b + 1;
              const int* q = std::upper_bound(nb.data(), nb.data() + nb.size(), *b);
              const int* qe = nb.data() + nb.size();
              while (p != end && q != qe) {
                if (*p < *q) ++p;
                else if (*q < *p) ++q;
                else {
                  add_fence<D>({a, *b, *p}, finder, pts, R, delta, out);
                  ++p, ++q;
                }
              }
            }
          }
        }
      },
      fences);
  return fences;
}

template <int D>
std::vector<Fence<D>> find_fences(const RipsComplex<D>& cx, std::span<const Vec<D>> pts, double R,
                                  double delta, std::span<const std::uint8_t> moved,
                                  std::span<const std::array<int, D>> recompute,
                                  std::span<const Fence<D>> previous) {
  RIPSNAV_ASSERT(static_cast<int>(pts.size()) == cx.num_vertices(),
                 "fence points must be the complex's vertices");
  RIPSNAV_ASSERT(moved.size() == pts.size(), "moved flags per vertex");
  static thread_local std::vector<Fence<D>> fresh;
  detail::collect_chunks(
      static_cast<int>(recompute.size()),
      [&](int lo, int hi, std::vector<Fence<D>>& out) {
        static thread_local std::vector<int> mark, mark2;
        ApexFinder<D> finder(cx, mark, mark2);
        for (int r = lo; r < hi; ++r) add_fence<D>(recompute[r], finder, pts, R, delta, out);
      },
      fresh);
  // Merge the kept previous fences with the recomputed ones, in simplex order.
  const auto kept = [&](const Fence<D>& f) {
    for (int m = 0; m < D; ++m)
      if (moved[static_cast<std::size_t>(f.simplex[m])]) return false;
    return !std::binary_search(recompute.begin(), recompute.end(), f.simplex);
  };
  std::vector<Fence<D>> fences;
  fences.reserve(previous.size() + fresh.size());
  auto n = fresh.begin();
  for (const Fence<D>& f : previous) {
    if (!kept(f)) continue;
    for (; n != fresh.end() && n->simplex < f.simplex; ++n) fences.push_back(*n);
    fences.push_back(f);
  }
  fences.insert(fences.end(), n, fresh.end());
  return fences;
}

template std::vector<Fence<2>> find_fences<2>(const RipsComplex<2>&, std::span<const Vec<2>>,
                                              double, double, std::span<const std::uint8_t>,
                                              std::span<const std::array<int, 2>>,
                                              std::span<const Fence<2>>);
template std::vector<Fence<3>> find_fences<3>(const RipsComplex<3>&, std::span<const Vec<3>>,
                                              double, double, std::span<const std::uint8_t>,
                                              std::span<const std::array<int, 3>>,
                                              std::span<const Fence<3>>);
template std::vector<Fence<2>> find_fences<2>(const RipsComplex<2>&, std::span<const Vec<2>>,
                                              double, double);
template std::vector<Fence<3>> find_fences<3>(const RipsComplex<3>&, std::span<const Vec<3>>,
                                              double, double);
template void ridges_to_recompute<2>(const RipsComplex<2>&, std::span<const std::uint8_t>,
                                     std::span<const std::array<int, 2>>,
                                     std::vector<std::array<int, 2>>&);
template void ridges_to_recompute<3>(const RipsComplex<3>&, std::span<const std::uint8_t>,
                                     std::span<const std::array<int, 2>>,
                                     std::vector<std::array<int, 3>>&);

}  // namespace ripsnav
