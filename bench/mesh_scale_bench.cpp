// 3D worlds at scale (issue 19): a closed mesh generated here (a box surface cut into k x k
// squares per face, pushed onto a sphere: 12 k^2 triangles), so no large file is shipped.
//   BM_MeshStep/k     one planning step of 35 robots flying past the sphere (k = 21: 5,292
//                     triangles; k = 86: 88,752; k = 289: 1,002,252). Median and p90 counters.
//   BM_MeshLoad/k     reading the mesh file and building the world (OFF text -> World3), with
//                     the process's peak RSS (run it alone: --benchmark_filter=BM_MeshLoad/289).
// Same team, scenario shape and seed for every k; the mesh is written to the temp folder once.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <variant>

#include "coordination/mission/session.hpp"
#include "coordination/mission/world_env.hpp"
#include "coordination/planner/planner.hpp"
#include "maps/scenario.hpp"
#include "sphere_mesh.hpp"

namespace ripsnav {
namespace {

using bench::sphere_scenario;

struct MeshMission {
  explicit MeshMission(int k)
      : s(sphere_scenario(k)),
        sw(std::make_unique<ScenarioWorld>(load_world(s))),
        world(std::get<World3>(sw->world)),
        env(std::make_unique<WorldEnvironment<3>>(world, s.robots.radius, s.radius)),
        pos(initial_positions<3>(s, *env)),
        h(scenario_heuristic<3>(s, *env, scenario_point<3>(s.goal.position))),
        planner(std::make_unique<Planner<3>>(planner_def(s),
                                             RobotDef{s.robots.radius, s.robots.max_speed}, *env)) {
    planner->set_heuristic(h.get());
  }
  Scenario s;
  std::unique_ptr<ScenarioWorld> sw;
  const World3& world;
  std::unique_ptr<WorldEnvironment<3>> env;
  std::vector<Vec3> pos;
  std::unique_ptr<GoalHeuristic<3>> h;
  std::unique_ptr<Planner<3>> planner;
};

void BM_MeshStep(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  MeshMission m(k);
  std::vector<double> ms;
  long moved = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const StepPlan<3> plan = m.planner->plan(m.pos);
    for (const Move<3>& mv : plan.moves) m.pos[static_cast<std::size_t>(mv.robot)] = mv.to;
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                     .count());
    moved += static_cast<long>(plan.moves.size());
  }
  std::sort(ms.begin(), ms.end());
  state.counters["triangles"] = static_cast<double>(m.world.triangles().size());
  state.counters["median_ms"] = ms[ms.size() / 2];
  state.counters["p90_ms"] = ms[std::min(ms.size() - 1, ms.size() * 9 / 10)];
  state.counters["moves"] = static_cast<double>(moved);
}
BENCHMARK(BM_MeshStep)->Arg(21)->Arg(86)->Arg(289)->Iterations(40)->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_MeshLoad(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const Scenario s = sphere_scenario(k);
  std::size_t tris = 0;
  for (auto _ : state) {
    const ScenarioWorld sw = load_world(s);
    tris = std::get<World3>(sw.world).triangles().size();
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  state.counters["triangles"] = static_cast<double>(tris);
  state.counters["peak_rss_mb"] = static_cast<double>(ru.ru_maxrss) / 1024.0;
}
BENCHMARK(BM_MeshLoad)->Arg(21)->Arg(86)->Arg(289)->Iterations(3)->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace ripsnav
