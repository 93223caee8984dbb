// Rendering throughput: 1000 robots at 1024 x 1024 with edges, simplices and fences.
//  * BM_RenderSequence2D/3D: the whole pipeline of `ripsnav render` on a generated run folder
//    (read, build scenes, draw, encode in parallel, write files); reports ms per frame.
//  * BM_BuildScene2D, BM_Draw2D, BM_Draw3D, BM_EncodePng: the parts, one frame each.
// Target (2 cores): <= 40 ms per 2D frame averaged over the sequence.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "geometry/rng.hpp"
#include "render/gl_renderer.hpp"
#include "render/png_writer.hpp"
#include "render/scene_builder.hpp"
#include "render/sequence.hpp"

namespace {

namespace fs = std::filesystem;
using namespace ripsnav;
using namespace ripsnav::render;

constexpr int kRobots = 1000;
constexpr int kSteps = 31;  // 32 frames: context creation and shader compilation amortised
constexpr int kSize = 1024;

// A jittered grid of robots (spacing 0.55 R: about 10 neighbours each) drifting towards +x, in a
// world with a row of box obstacles; one plan per step.
fs::path make_run(int dim) {
  const fs::path dir =
      fs::temp_directory_path() / ("ripsnav_render_bench_" + std::to_string(dim) + "d");
  if (fs::exists(dir / "summary.json")) return dir;
  fs::create_directories(dir);
  const double R = 10, s = 0.55 * R;
  const int side = dim == 2 ? 32 : 10;  // 32^2 ~ 1000, 10^3 = 1000
  Rng rng(7);
  std::vector<std::array<double, 3>> pos;
  for (int i = 0; i < kRobots; ++i) {
    const int x = i % side, y = (i / side) % side, z = dim == 3 ? i / (side * side) : 0;
    pos.push_back({x * s + rng.uniform(-1, 1), y * s + rng.uniform(-1, 1),
                   dim == 3 ? z * s + rng.uniform(-1, 1) : 0.0});
  }
  const double ext = side * s + 60;
  std::ofstream w(dir / "world.json");
  if (dim == 2) {
    w << "{\"schema\":1,\"dim\":2,\"bounds\":{\"min\":[-20,-20],\"max\":[" << ext << "," << ext
      << "]},\"obstacles\":[";
    for (int k = 0; k < 8; ++k) {
      const double x0 = side * s + 10, y0 = k * 25.0;
      w << (k ? "," : "") << "{\"polygon\":[[" << x0 << "," << y0 << "],[" << x0 + 12 << "," << y0
        << "],[" << x0 + 12 << "," << y0 + 12 << "],[" << x0 << "," << y0 + 12 << "]]}";
    }
    w << "],\"source\":\"bench\"}\n";
  } else {
    w << "{\"schema\":1,\"dim\":3,\"bounds\":{\"min\":[-20,-20,-20],\"max\":[" << ext << "," << ext
      << "," << ext << "]},\"triangles\":[";
    const double x0 = side * s + 10, x1 = x0 + 12, y0 = 0, y1 = 40, z0 = 0, z1 = 30;
    const double c[8][3] = {{x0, y0, z0}, {x1, y0, z0}, {x1, y1, z0}, {x0, y1, z0},
                            {x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}};
    const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                          {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
    for (int t = 0; t < 12; ++t) {
      w << (t ? "," : "") << "[";
      for (int k = 0; k < 3; ++k) {
        const double* p = c[f[t][k]];
        w << (k ? "," : "") << "[" << p[0] << "," << p[1] << "," << p[2] << "]";
      }
      w << "]";
    }
    w << "],\"source\":\"bench\"}\n";
  }
  std::ofstream traj(dir / "trajectory.csv"), steps(dir / "steps.csv"), paths(dir / "paths.csv");
  traj << (dim == 2 ? "step,robot,x,y,state\n" : "step,robot,x,y,z,state\n");
  steps << "step,frontier_kind,frontier_x,frontier_y" << (dim == 3 ? ",frontier_z" : "")
        << ",tail,path_length,moved,pushes,duration_s,compute_ms,certify_ms,comm_components,"
           "sensing_components,min_separation,min_clearance,fence,viewers,path\n";
  paths << "step,push,order,robot,from_x,from_y" << (dim == 3 ? ",from_z" : "") << ",to_x,to_y"
        << (dim == 3 ? ",to_z" : "") << ",t_start,t_end\n";
  auto pt = [&](const std::array<double, 3>& p) {
    char b[96];
    if (dim == 2) {
      std::snprintf(b, sizeof b, "%.17g,%.17g", p[0], p[1]);
    } else {
      std::snprintf(b, sizeof b, "%.17g,%.17g,%.17g", p[0], p[1], p[2]);
    }
    return std::string(b);
  };
  for (int st = 0; st <= kSteps; ++st) {
    if (st > 0) {
      // Push the last robots of a row (up to 20) one spacing to the right.
      const int row = st % std::min(side, kRobots / side), n = std::min(20, side);
      std::string path;
      std::array<double, 3> head = pos[std::size_t(row * side + side - 1)];
      head[0] += s;
      steps << st << ",fence," << pt(head) << "," << row * side + side - n << "," << n << "," << n
            << ",1,1,1,1,1,1,1,1," << row * side + side - 2 << ";" << row * side + side - 1 << ","
            << row * side + side - 1 << ",";
      for (int k = 0; k < n; ++k)
        path += (k ? ";" : "") + std::to_string(row * side + side - n + k);
      steps << path << "\n";
      for (int k = n - 1, order = 0; k >= 0; --k, ++order) {
        auto& p = pos[std::size_t(row * side + side - n + k)];
        const auto from = p;
        p[0] += s;
        // Sequential, one spacing per second.
        paths << st << ",0," << order << "," << row * side + side - n + k << "," << pt(from) << ","
              << pt(p) << "," << order * s << "," << (order + 1) * s << "\n";
      }
    }
    for (int i = 0; i < kRobots; ++i)
      traj << st << "," << i << "," << pt(pos[std::size_t(i)]) << ",active\n";
  }
  // Last: its presence marks a complete folder.
  std::ofstream(dir / "summary.json")
      << "{\"schema\":1,\"status\":\"reached\",\"steps\":" << kSteps << ",\"dim\":" << dim
      << ",\"mode\":\"centralized\",\"radius\":" << R << ",\"robot_radius\":0.5,\"delta\":0.5,"
      << "\"goal\":" << (dim == 2 ? "[250,100]" : "[150,30,30]") << ",\"goal_radius\":5}\n";
  return dir;
}

double process_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return 1e3 * double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-3 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void sequence(benchmark::State& state, int dim) {
  const fs::path run = make_run(dim);
  SequenceDef d;
  d.run_dir = run.string();
  d.out_dir = (run / "frames").string();
  d.render.width = d.render.height = kSize;
  double frames = 0, seconds = 0;
  const double cpu0 = process_cpu_ms();
  for (auto _ : state) {
    const SequenceResult r = render_sequence(d);
    frames += r.frames;
    seconds += r.seconds;
  }
  state.counters["ms_per_frame"] = 1000 * seconds / frames;
  // All threads (llvmpipe's included): on an idle machine, wall time >= this / cores.
  state.counters["cpu_ms_per_frame"] = (process_cpu_ms() - cpu0) / frames;
  state.counters["frames"] = frames / double(state.iterations());
}

void BM_RenderSequence2D(benchmark::State& state) { sequence(state, 2); }
void BM_RenderSequence3D(benchmark::State& state) { sequence(state, 3); }
BENCHMARK(BM_RenderSequence2D)->Unit(benchmark::kMillisecond)->Iterations(2)->UseRealTime();
BENCHMARK(BM_RenderSequence3D)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

struct Frame {
  RunData run;
  Scene scene;
  std::unique_ptr<GlRenderer> renderer;
  Camera cam;
};

Frame& frame(int dim) {
  static std::unique_ptr<Frame> f[2];
  auto& slot = f[dim - 2];
  if (!slot) {
    slot = std::make_unique<Frame>(
        Frame{read_run(make_run(dim).string(), {0, 0, 1}), {}, nullptr, {}});
    SceneDef sd;
    sd.grid = dim == 3;
    slot->scene = build_scene(slot->run, 0, sd);
    RenderDef rd;
    rd.width = rd.height = kSize;
    rd.supersample = dim == 3 ? 2 : 1;
    slot->renderer = std::make_unique<GlRenderer>(rd);
    slot->cam = frame_camera(slot->scene, CameraDef{}, dim == 3, 0, kSize, kSize);
  }
  slot->renderer->make_current();
  return *slot;
}

void BM_BuildScene2D(benchmark::State& state) {
  Frame& f = frame(2);
  for (auto _ : state) benchmark::DoNotOptimize(build_scene(f.run, 0));
  state.counters["lines"] = double(f.scene.lines.size());
  state.counters["triangles"] = double(f.scene.triangles.size());
}
BENCHMARK(BM_BuildScene2D)->Unit(benchmark::kMillisecond)->UseRealTime();

void draw(benchmark::State& state, int dim) {
  Frame& f = frame(dim);
  const double cpu0 = process_cpu_ms();
  for (auto _ : state) benchmark::DoNotOptimize(f.renderer->render(f.scene, f.cam));
  state.counters["cpu_ms_all_threads"] = (process_cpu_ms() - cpu0) / double(state.iterations());
}

void BM_Draw2D(benchmark::State& state) { draw(state, 2); }
BENCHMARK(BM_Draw2D)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Draw3D(benchmark::State& state) { draw(state, 3); }

// What the draw time goes to: 0 everything, 1 without simplices, 2 without edges, 3 bodies only.
void BM_Draw2DLayers(benchmark::State& state) {
  Frame& f = frame(2);
  SceneDef sd;
  const int mode = int(state.range(0));
  sd.simplices = mode == 0 || mode == 2;
  sd.edges = sd.sensing = mode <= 1;
  sd.fences = mode <= 1;
  const Scene scene = build_scene(f.run, 0, sd);
  const double cpu0 = process_cpu_ms();
  for (auto _ : state) benchmark::DoNotOptimize(f.renderer->render(scene, f.cam));
  state.counters["cpu_ms_all_threads"] = (process_cpu_ms() - cpu0) / double(state.iterations());
}
BENCHMARK(BM_Draw2DLayers)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Draw3D)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EncodePng(benchmark::State& state) {
  Frame& f = frame(2);
  const Image img = f.renderer->render(f.scene, f.cam);
  PngDef def;
  def.zlib_level = int(state.range(0));
  std::size_t bytes = 0;
  for (auto _ : state) bytes = encode_png(img, def).size();
  state.counters["kB"] = double(bytes) / 1024;
}
BENCHMARK(BM_EncodePng)->Arg(1)->Arg(2)->Arg(6)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
