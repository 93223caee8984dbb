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

}  // namespace

template <int D>
std::vector<Fence<D>> find_fences(const RipsComplex<D>& cx, std::span<const Vec<D>> pts, double R,
                                  double delta, std::span<const std::uint8_t> dirty,
                                  std::span<const Fence<D>> previous) {
  RIPSNAV_ASSERT(static_cast<int>(pts.size()) == cx.num_vertices(),
                 "fence points must be the complex's vertices");
  RIPSNAV_ASSERT(dirty.empty() || dirty.size() == pts.size(), "dirty flags per vertex");
  const auto ridges = cx.ridges();
  const auto clean = [&](const std::array<int, D>& r) {
    if (dirty.empty()) return false;
    for (int m = 0; m < D; ++m)
      if (dirty[static_cast<std::size_t>(r[m])]) return false;
    return true;
  };
  const auto by_simplex = [](const Fence<D>& f, const std::array<int, D>& r) { return f.simplex < r; };
  // A step that moved few robots has few dirty ridges: the clean ones are copies, too little
  // work for a thread team (on a shared machine its spinning costs more than the copies).
  int work = static_cast<int>(ridges.size());
  if (!dirty.empty()) {
    work = 0;
    for (const auto& r : ridges) work += clean(r) ? 0 : 1;
  }
  std::vector<Fence<D>> fences;
  detail::collect_chunks_work(
      static_cast<int>(ridges.size()), work,
      [&](int lo, int hi, std::vector<Fence<D>>& out) {
        static thread_local std::vector<int> mark, mark2;
        ApexFinder<D> finder(cx, mark, mark2);
        // A clean ridge is a fence now iff it was one before (its vertices, their edges and its
        // apexes are unchanged), so the clean fences of this chunk's ridge range are the previous
        // ones with clean simplices there: copied in order between the recomputed dirty ridges,
        // without looking each clean ridge up.
        auto prev = lo < hi ? std::lower_bound(previous.begin(), previous.end(), ridges[lo], by_simplex)
                            : previous.end();
        const auto stop = hi < static_cast<int>(ridges.size())
                              ? std::lower_bound(prev, previous.end(), ridges[hi], by_simplex)
                              : previous.end();
        const auto copy_before = [&](const std::array<int, D>* upto) {
          for (; prev != stop && (upto == nullptr || prev->simplex < *upto); ++prev)
            if (clean(prev->simplex)) out.push_back(*prev);
        };
        for (int r = lo; r < hi; ++r) {
          const std::array<int, D>& ridge = ridges[r];
          if (clean(ridge)) continue;
          copy_before(&ridge);
          std::array<Vec<D>, D> v;
          for (int m = 0; m < D; ++m) v[m] = pts[ridge[m]];
          const std::span<const Vec<D>> fence(v);
          if (!affinely_independent<D>(fence)) continue;
          bool pos = false, neg = false;
          for (int a : finder.find(ridge)) {
            const Side s = side_of_fence<D>(fence, pts[a]);
            pos |= s == Side::Positive;
            neg |= s == Side::Negative;
            if (pos && neg) break;
          }
          if (pos && neg) continue;
          Fence<D>& f = out.emplace_back();
          f.simplex = ridge;
          f.outer_positive = !pos;
          f.outer_negative = !neg;
          if (f.outer_positive) f.node_positive = virtual_node<D>(fence, Side::Positive, R, delta);
          if (f.outer_negative) f.node_negative = virtual_node<D>(fence, Side::Negative, R, delta);
        }
        copy_before(nullptr);
      },
      fences);
  return fences;
}

template <int D>
std::vector<Fence<D>> find_fences(const RipsComplex<D>& cx, std::span<const Vec<D>> pts, double R,
                                  double delta) {
  return find_fences<D>(cx, pts, R, delta, {}, {});
}

template std::vector<Fence<2>> find_fences<2>(const RipsComplex<2>&, std::span<const Vec<2>>,
                                              double, double, std::span<const std::uint8_t>,
                                              std::span<const Fence<2>>);
template std::vector<Fence<3>> find_fences<3>(const RipsComplex<3>&, std::span<const Vec<3>>,
                                              double, double, std::span<const std::uint8_t>,
                                              std::span<const Fence<3>>);
template std::vector<Fence<2>> find_fences<2>(const RipsComplex<2>&, std::span<const Vec<2>>,
                                              double, double);
template std::vector<Fence<3>> find_fences<3>(const RipsComplex<3>&, std::span<const Vec<3>>,
                                              double, double);

}  // namespace ripsnav
