// Deterministic OpenMP work split used by topology/: [0, n) is cut into one contiguous chunk per
// thread, in index order, and per-chunk outputs are concatenated in chunk order, which reproduces
// the serial order at any thread count.
#pragma once
#include <omp.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <tuple>
#include <utility>
#include <vector>

namespace ripsnav::detail {

// Below this many items a parallel team costs more than it saves.
inline constexpr int kMinParallelItems = 1024;

// Small inputs, one thread, or already inside a parallel region (no nested teams).
inline bool run_serial(int n) {
  return n < kMinParallelItems || omp_get_max_threads() == 1 || omp_in_parallel();
}

// Runs body(lo, hi, bufs...) over contiguous chunks of [0, n); each call appends its items for
// indices lo..hi-1 to its buffers (one per output). outs receive the concatenations in chunk order.
// Serial runs append straight into outs. Parallel runs use thread-local buffers that keep their
// capacity across calls (one set per call site, as Body is a distinct lambda type), so repeated
// calls touch no fresh memory for them (they hold the largest chunk seen, per thread); each
// thread then copies its part into place.
// `work` is how many of the n items need real work (the rest are copies): a team is started
// only for enough of them. Same outputs either way.
template <class Body, class... T>
void collect_chunks_work(int n, int work, Body&& body, std::vector<T>&... outs) {
  (outs.clear(), ...);
  if (run_serial(work)) {
    body(0, n, outs...);
    return;
  }
  constexpr std::size_t kOuts = sizeof...(T);
  std::vector<std::array<std::size_t, kOuts>> offset(omp_get_max_threads() + 1);
#pragma omp parallel
  {
    static thread_local std::tuple<std::vector<T>...> bufs;
    const int nt = omp_get_num_threads();
    const int t = omp_get_thread_num();
    const int lo = static_cast<int>(std::int64_t{n} * t / nt);
    const int hi = static_cast<int>(std::int64_t{n} * (t + 1) / nt);
    std::apply(
        [&](auto&... b) {
          (b.clear(), ...);
          body(lo, hi, b...);
          std::size_t m = 0;
          ((offset[t + 1][m++] = b.size()), ...);
        },
        bufs);
#pragma omp barrier
#pragma omp single
    {
      for (int c = 0; c < nt; ++c)
        for (std::size_t m = 0; m < kOuts; ++m) offset[c + 1][m] += offset[c][m];
      std::size_t m = 0;
      (outs.resize(offset[nt][m++]), ...);
    }  // implicit barrier: outs are sized before anyone copies
    std::apply(
        [&](auto&... b) {
          std::size_t m = 0;
          (std::copy(b.begin(), b.end(), outs.begin() + offset[t][m++]), ...);
        },
        bufs);
  }
}

template <class Body, class... T>
void collect_chunks(int n, Body&& body, std::vector<T>&... outs) {
  collect_chunks_work(n, n, std::forward<Body>(body), outs...);
}

}  // namespace ripsnav::detail
