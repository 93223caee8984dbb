// Sensing-graph build for 10,000 robots (jittered triangular lattice band, ~6-12 neighbours)
// among rectangle obstacles covering ~30% of the band, against the raw rtcOccluded1 cost of the
// same rays (SensingScene::baseline_occluded_count: same scenes, trivial filters).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_map>
#include <vector>

#include "geometry/clearance.hpp"
#include "geometry/predicates.hpp"
#include "geometry/rng.hpp"
#include "geometry/sensing.hpp"
#include "coordination/mission/placement.hpp"
#include "coordination/mission/world_env.hpp"
#include "maps/generators.hpp"
#include "topology/rips.hpp"

namespace ripsnav {
namespace {

constexpr int kRobots = 10000;
constexpr double kSpacing = 1.0;
constexpr double kRadius = 0.1;
constexpr double kRange = 1.8;  // just past the 2nd lattice shell (sqrt 3)
constexpr double kLength = 260, kWidth = 60;

World2 make_world() {
  Rng rng(2024);
  std::vector<Polygon> obs;
  // Rectangles until ~30% of the band is covered (estimated on a sample grid, overlaps count once).
  const int gx = 520, gy = 120;
  std::vector<char> covered(gx * gy, 0);
  int hits = 0;
  while (hits < 0.3 * gx * gy) {
    const double w = rng.uniform(0.3, 2.0), h = rng.uniform(0.3, 2.0);
    const double x = rng.uniform(0, kLength - w), y = rng.uniform(0, kWidth - h);
    obs.push_back(Polygon{{{x, y}, {x + w, y}, {x + w, y + h}, {x, y + h}}, {}});
    // Sample points ((i + 0.5) L / gx, (j + 0.5) W / gy) inside the rectangle.
    const int i0 = std::max(0, int(std::ceil(x / kLength * gx - 0.5)));
    const int i1 = std::min(gx - 1, int(std::floor((x + w) / kLength * gx - 0.5)));
    const int j0 = std::max(0, int(std::ceil(y / kWidth * gy - 0.5)));
    const int j1 = std::min(gy - 1, int(std::floor((y + h) / kWidth * gy - 0.5)));
    for (int i = i0; i <= i1; ++i)
      for (int j = j0; j <= j1; ++j)
        if (!covered[i * gy + j]) covered[i * gy + j] = 1, ++hits;
  }
  return World2::create(Aabb2{{0, 0}, {kLength, kWidth}}, std::move(obs), "bench");
}

std::vector<Vec2> make_robots(const World2& w) {
  Rng rng(7);
  std::vector<Vec2> out;
  const PointGrid<2> none;  // no robots
  const double row = kSpacing * std::sqrt(3.0) / 2;
  for (int j = 0; out.size() < kRobots; ++j) {
    for (int i = 0; i * kSpacing < kLength && out.size() < kRobots; ++i) {
      const Vec2 p((i + 0.5 * (j & 1)) * kSpacing + rng.uniform(-0.15, 0.15),
                   j * row + rng.uniform(-0.15, 0.15));
      if (occupancy(w, none, p, kRadius, {}) == Occupancy::Free) out.push_back(p);
    }
    if ((j + 1) * row > kWidth) break;
  }
  return out;
}

std::vector<Edge> comm_edges(const std::vector<Vec2>& c) {
  std::unordered_map<long long, std::vector<int>> cells;
  auto key = [](long long x, long long y) { return x * 1000003LL + y; };
  for (int k = 0; k < int(c.size()); ++k)
    cells[key(std::floor(c[k][0] / kRange), std::floor(c[k][1] / kRange))].push_back(k);
  std::vector<Edge> e;
  for (int k = 0; k < int(c.size()); ++k) {
    const long long cx = std::floor(c[k][0] / kRange), cy = std::floor(c[k][1] / kRange);
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy) {
        auto it = cells.find(key(cx + dx, cy + dy));
        if (it == cells.end()) continue;
        for (int o : it->second)
          if (o > k && within<2>(c[k], c[o], kRange)) e.push_back({k, o});
      }
  }
  std::sort(e.begin(), e.end());
  return e;
}

struct Fixture {
  World2 world = make_world();
  std::vector<Vec2> robots = make_robots(world);
  std::vector<Edge> comm = comm_edges(robots);
  SensingScene2 scene{world, kRadius};
  std::vector<Edge> sensing;
  Fixture() {
    scene.update_robots(robots);
    sensing = scene.sensing_edges(comm);
    std::printf(
        "sensing bench: %zu robots, %zu obstacles, %zu comm edges (mean degree %.2f), "
        "%zu sensing edges, %zu occluded by baseline\n",
        robots.size(), world.obstacles().size(), comm.size(), 2.0 * comm.size() / robots.size(),
        sensing.size(), scene.baseline_occluded_count(comm));
  }
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void set_threads(benchmark::State& state) { omp_set_num_threads(int(state.range(0))); }

void BM_SensingGraph(benchmark::State& state) {
  Fixture& f = fixture();
  set_threads(state);
  for (auto _ : state) benchmark::DoNotOptimize(f.scene.sensing_edges(f.comm));
  state.counters["rays"] = double(f.comm.size());
  state.counters["rays/s"] =
      benchmark::Counter(double(f.comm.size()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_SensingGraph)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RawOccluded(benchmark::State& state) {
  Fixture& f = fixture();
  set_threads(state);
  for (auto _ : state) benchmark::DoNotOptimize(f.scene.baseline_occluded_count(f.comm));
  state.counters["rays"] = double(f.comm.size());
}
BENCHMARK(BM_RawOccluded)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_UpdateRobots(benchmark::State& state) {
  Fixture& f = fixture();
  set_threads(state);
  for (auto _ : state) f.scene.update_robots(f.robots);
}
BENCHMARK(BM_UpdateRobots)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MotionClearEdges(benchmark::State& state) {
  Fixture& f = fixture();
  set_threads(state);
  for (auto _ : state) benchmark::DoNotOptimize(f.scene.motion_clear_edges(f.sensing));
  state.counters["edges"] = double(f.sensing.size());
}
BENCHMARK(BM_MotionClearEdges)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();


// The same comparison on the built-in map the issue names: thesis-dense at scale 10, 10,000 robots
// placed by the scenario rule around the start (R = 10, r = 1).
struct DenseFixture {
  Generated<2> map = generate2(GeneratorDef{"thesis-dense", 1, 10.0});
  std::vector<Vec2> robots;
  std::vector<Edge> comm;
  SensingScene2 scene{map.world, map.r};
  DenseFixture() {
    WorldEnvironment<2> env(map.world, map.r, map.R);
    PlacementDef pd;
    pd.count = kRobots;
    robots = place_robots<2>(pd, map.start, map.R, RobotDef{map.r, 1.0}, env);
    comm = RipsComplex<2>::build(robots, map.R).edges();
    scene.update_robots(robots);
    std::printf("thesis-dense x10: %zu robots, %zu obstacles, %zu comm edges, %zu occluded by baseline\n",
                robots.size(), map.world.obstacles().size(), comm.size(),
                scene.baseline_occluded_count(comm));
  }
};

DenseFixture& dense_fixture() {
  static DenseFixture f;
  return f;
}

void BM_SensingGraphThesisDense(benchmark::State& state) {
  DenseFixture& f = dense_fixture();
  set_threads(state);
  for (auto _ : state) benchmark::DoNotOptimize(f.scene.sensing_edges(f.comm));
  state.counters["rays"] = double(f.comm.size());
}
BENCHMARK(BM_SensingGraphThesisDense)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RawOccludedThesisDense(benchmark::State& state) {
  DenseFixture& f = dense_fixture();
  set_threads(state);
  for (auto _ : state) benchmark::DoNotOptimize(f.scene.baseline_occluded_count(f.comm));
  state.counters["rays"] = double(f.comm.size());
}
BENCHMARK(BM_RawOccludedThesisDense)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace ripsnav
