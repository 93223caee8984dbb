// Rendering a large 3D world (issue 19 target: a 1,000,000-triangle world's frame in <= 200 ms at
// 1024 x 1024 with 2x supersampling). BM_MeshFrame/k draws frames of the bench sphere mesh
// (sphere_mesh.hpp, 12 k^2 triangles) with the 35 robots of the mesh planning bench after a few
// planned steps: scene built once from the run data, then drawn repeatedly as a sequence does.
// Counters: first_ms (the first frame, including whatever the renderer does once per world),
// median_ms and p90_ms of the following frames.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <variant>

#include "coordination/mission/session.hpp"
#include "coordination/mission/world_env.hpp"
#include "coordination/planner/planner.hpp"
#include "render/gl_renderer.hpp"
#include "render/scene_builder.hpp"
#include "render/sequence.hpp"
#include "sphere_mesh.hpp"

namespace ripsnav {
namespace {

using namespace render;

// The run data of frame 0 of a 35-robot mission past the k-sphere, 5 steps in.
RunData sphere_run(int k) {
  const Scenario s = bench::sphere_scenario(k);
  ScenarioWorld sw = load_world(s);
  const World3& world = std::get<World3>(sw.world);
  WorldEnvironment<3> env(world, s.robots.radius, s.radius);
  std::vector<Vec3> pos = initial_positions<3>(s, env);
  const auto h = scenario_heuristic<3>(s, env, scenario_point<3>(s.goal.position));
  Planner<3> planner(planner_def(s), RobotDef{s.robots.radius, s.robots.max_speed}, env);
  planner.set_heuristic(h.get());
  for (int step = 0; step < 5; ++step)
    for (const Move<3>& mv : planner.plan(pos).moves) pos[static_cast<std::size_t>(mv.robot)] = mv.to;
  RunData run;
  run.dim = 3;
  run.num_robots = static_cast<int>(pos.size());
  run.summary.dim = 3;
  run.summary.R = s.radius;
  run.summary.r = s.robots.radius;
  run.summary.delta = s.delta;
  run.summary.goal = Vec3(s.goal.position[0], s.goal.position[1], s.goal.position[2]);
  run.frames.push_back({0, 0.0, pos, std::vector<bool>(pos.size(), false)});
  run.world = AnyWorld(std::move(sw.world));
  return run;
}

void BM_MeshFrame(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const RunData run = sphere_run(k);
  SceneDef sd;
  sd.grid = true;
  const Scene scene = build_scene(run, 0, sd);
  RenderDef rd;
  rd.width = rd.height = 1024;
  rd.supersample = 2;
  GlRenderer renderer(rd);
  const Camera cam = frame_camera(scene, CameraDef{}, true, 0, rd.width, rd.height);
  Image img;
  std::vector<double> ms;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    renderer.render(scene, cam, img);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                     .count());
  }
  state.counters["triangles"] = static_cast<double>(scene.obstacle_triangles.size());
  state.counters["first_ms"] = ms.front();
  if (ms.size() > 1) {
    std::vector<double> rest(ms.begin() + 1, ms.end());
    std::sort(rest.begin(), rest.end());
    state.counters["median_ms"] = rest[rest.size() / 2];
    state.counters["p90_ms"] = rest[std::min(rest.size() - 1, rest.size() * 9 / 10)];
  }
}
BENCHMARK(BM_MeshFrame)->Arg(21)->Arg(289)->Iterations(12)->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace ripsnav
