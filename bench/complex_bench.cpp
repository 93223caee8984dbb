// Rips complex + fences + virtual nodes on lattice-like robot teams (the `ripsnav complex` core).
// 2D: jittered triangular lattice in a long band (16 rows); 3D: jittered FCC lattice in a slab.
// Spacings give about 6-12 neighbours per robot; inputs are seeded and in lattice order.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <span>
#include <vector>

#include "topology/fences.hpp"
#include "topology/rips.hpp"

namespace ripsnav {
namespace {

constexpr double kR = 10.0;
constexpr double kDelta = 0.5;
constexpr std::uint64_t kSeed = 20240611;

// Triangular lattice, spacing 0.6 R: the 6 nearest at 0.6 R, the next ring at 1.04 R, so jitter
// pulls some of the second ring inside R.
std::vector<Vec2> band_2d(int n) {
  constexpr int kRows = 16;
  const double s = 0.6 * kR;
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> jit(-0.05 * kR, 0.05 * kR);
  std::vector<Vec2> pts;
  pts.reserve(n);
  for (int i = 0; static_cast<int>(pts.size()) < n; ++i) {
    const int col = i / kRows, row = i % kRows;
    const double x = s * (col + 0.5 * (row % 2)) + jit(rng);
    const double y = s * std::sqrt(3.0) / 2 * row + jit(rng);
    pts.emplace_back(x, y);
  }
  return pts;
}

// FCC lattice with nearest spacing 0.8 R (12 neighbours; the next shell is at 1.13 R).
std::vector<Vec3> slab_3d(int n) {
  constexpr int kNy = 6, kNz = 3;  // conventional cells across the slab
  const double a = 0.8 * kR * std::sqrt(2.0);
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> jit(-0.05 * kR, 0.05 * kR);
  std::vector<Vec3> pts;
  pts.reserve(n);
  for (int i = 0; static_cast<int>(pts.size()) < n; ++i) {
    const int b = i % 4, cell = i / 4;
    const int z = cell % kNz, y = (cell / kNz) % kNy, x = cell / (kNz * kNy);
    pts.emplace_back(a * (x + basis[b][0]) + jit(rng), a * (y + basis[b][1]) + jit(rng),
                     a * (z + basis[b][2]) + jit(rng));
  }
  return pts;
}

template <int D>
std::vector<Vec<D>> team(int n) {
  if constexpr (D == 2) {
    return band_2d(n);
  } else {
    return slab_3d(n);
  }
}

template <int D>
void set_counters(benchmark::State& state, const RipsComplex<D>& cx,
                  const std::vector<Fence<D>>& fences) {
  state.counters["degree"] = 2.0 * cx.edges().size() / cx.num_vertices();
  state.counters["triangles"] = static_cast<double>(cx.triangles().size());
  state.counters["fences"] = static_cast<double>(fences.size());
}

template <int D>
void BM_Complex(benchmark::State& state) {
  const auto pts = team<D>(static_cast<int>(state.range(0)));
  const std::span<const Vec<D>> span(pts);
  for (auto _ : state) {
    const auto cx = RipsComplex<D>::build(span, kR);
    auto fences = find_fences<D>(cx, span, kR, kDelta);
    benchmark::DoNotOptimize(fences.data());
  }
  const auto cx = RipsComplex<D>::build(span, kR);
  set_counters<D>(state, cx, find_fences<D>(cx, span, kR, kDelta));
}

template <int D>
void BM_Build(benchmark::State& state) {
  const auto pts = team<D>(static_cast<int>(state.range(0)));
  const std::span<const Vec<D>> span(pts);
  for (auto _ : state) {
    auto cx = RipsComplex<D>::build(span, kR);
    benchmark::DoNotOptimize(cx.edges().data());
  }
}

template <int D>
void BM_Fences(benchmark::State& state) {
  const auto pts = team<D>(static_cast<int>(state.range(0)));
  const std::span<const Vec<D>> span(pts);
  const auto cx = RipsComplex<D>::build(span, kR);
  for (auto _ : state) {
    auto fences = find_fences<D>(cx, span, kR, kDelta);
    benchmark::DoNotOptimize(fences.data());
  }
}

BENCHMARK(BM_Complex<2>)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Build<2>)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Fences<2>)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Complex<3>)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Build<3>)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Fences<3>)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ripsnav
