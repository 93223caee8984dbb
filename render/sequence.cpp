#include "render/sequence.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <climits>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "maps/input_error.hpp"

namespace ripsnav::render {
namespace {

namespace fs = std::filesystem;

std::string frame_name(int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "frame_%06d.png", index);
  return buf;
}

bool is_frame_file(const fs::path& p) {
  const std::string n = p.filename().string();
  return n.size() == 16 && n.rfind("frame_", 0) == 0 && n.substr(12) == ".png";
}

// Moves the finished frames from tmp into out (replacing old frames there) and removes tmp.
void publish(const fs::path& tmp, const fs::path& out) {
  if (!fs::exists(out)) {
    fs::rename(tmp, out);
    return;
  }
  if (!fs::is_directory(out))
    throw std::runtime_error(out.string() + ": exists and is not a directory");
  std::vector<fs::path> old;
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.is_regular_file() && is_frame_file(e.path())) old.push_back(e.path());
  }
  for (const auto& p : old) fs::remove(p);
  for (const auto& e : fs::directory_iterator(tmp)) fs::rename(e.path(), out / e.path().filename());
  fs::remove(tmp);
}

// First error of a parallel section, by frame index so that the report is deterministic.
struct FirstError {
  std::atomic<int> frame{INT_MAX};
  std::string message;
  void record(int f, const std::string& msg) {
#pragma omp critical(ripsnav_render_error)
    {
      if (f < frame.load()) {
        frame.store(f);
        message = msg;
      }
    }
  }
  bool any() const { return frame.load() != INT_MAX; }
};

}  // namespace

Camera frame_camera(const Scene& s, const CameraDef& def, bool three_d, int index, int width,
                    int height) {
  if (three_d) {
    Orbit o = def.orbit;
    o.azimuth_deg += def.orbit_deg_per_frame * index;
    return orbit_camera(s, o, width, height, def.fit);
  }
  const Rect2 r = def.viewport ? *def.viewport : fit_rect(s, def.fit);
  return ortho_camera(r, width, height, s.bounds_min[2], s.bounds_max[2]);
}

SequenceResult render_sequence(const SequenceDef& d) {
  const auto t0 = std::chrono::steady_clock::now();
  if (d.fps && d.steps.every != 1) {
    throw InputError("--every",
                     "expected no --every with --fps (it samples time; lower --fps for "
                     "fewer frames), got " +
                         std::to_string(d.steps.every));
  }
  const RunData run = read_run(d.run_dir, d.steps);
  const std::vector<FrameTime> times =
      d.fps ? sample_schedule(run, *d.fps, d.max_frames) : step_frames(run);
  const bool three_d =
      d.camera.view == View::ThreeD || (d.camera.view == View::Auto && run.dim == 3);
  RenderDef rdef = d.render;
  if (rdef.supersample == 0) rdef.supersample = three_d ? 2 : 1;
  SceneDef sdef = d.scene;
  sdef.grid = sdef.grid || (three_d && d.auto_grid);

  fs::path shown = d.out_dir.empty() ? fs::path(d.run_dir) / "frames" : fs::path(d.out_dir);
  if (!shown.has_filename() && shown.has_parent_path()) shown = shown.parent_path();  // "dir/"
  // The temporary folder is a sibling of the output: resolve "." and ".." first.
  fs::path out = fs::absolute(shown).lexically_normal();
  if (!out.has_filename()) out = out.parent_path();
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  const fs::path tmp =
      parent / ("." + out.filename().string() + ".partial-" + std::to_string(::getpid()));
  std::error_code ec;
  fs::create_directories(parent, ec);
  fs::remove_all(tmp, ec);
  if (!fs::create_directory(tmp, ec)) {
    throw std::runtime_error(tmp.string() +
                             ": cannot create the temporary frame folder: " + ec.message());
  }

  SequenceResult res;
  res.out_dir = shown.string();
  res.width = rdef.width;
  res.height = rdef.height;
  res.frames = int(times.size());
  res.first_step = run.frames.front().step;
  res.last_step = run.frames.back().step;
  if (d.fps) res.schedule_s = *times.back().clock_s - *times.front().clock_s;
  FirstError err;
  try {
    GlRenderer renderer(rdef);
    const std::size_t batch = std::size_t(std::max(d.batch, 1));
    const PngDef png = d.png;
    renderer.release_current();
    // Two halves of frame buffers: one is drawn into while the other is being encoded. Reusing
    // them avoids page-faulting fresh megabytes for every frame.
    std::vector<Image> slots(2 * batch);
#pragma omp parallel
#pragma omp single
    {
      // The implicit task of `single` is tied to this thread for its whole duration.
      std::size_t base = 0, count = 0;  // first frame and size of the batch being drawn
      try {
        renderer.make_current();
        for (std::size_t i = 0; i < times.size() && !err.any(); ++i) {
          const Scene scene = build_scene(run, times[i], sdef);
          const Camera cam =
              frame_camera(scene, d.camera, three_d, int(i), rdef.width, rdef.height);
          renderer.render(scene, cam, slots[i % slots.size()]);
          ++count;
          if (count < batch && i + 1 < times.size()) continue;
            // Bound memory: the previous batch (the other half) is encoded before this one is
            // handed out.
#pragma omp taskwait
          for (std::size_t j = 0; j < count; ++j) {
            const Image* img = &slots[(base + j) % slots.size()];
            const int index = int(base + j);
            const std::string path = (tmp / frame_name(index)).string();
#pragma omp task firstprivate(img, index, path) shared(err, png)
            {
              try {
                thread_local std::vector<std::uint8_t> bytes;
                encode_png(*img, png, bytes);
                write_file(path, bytes);
              } catch (const std::exception& e) {
                err.record(index, e.what());
              }
            }
          }
          base += count;
          count = 0;
        }
      } catch (const std::exception& e) {
        err.record(int(base + count), e.what());
      }
#pragma omp taskwait
      renderer.release_current();
    }
    renderer.make_current();
    if (err.any()) throw std::runtime_error(err.message);
    publish(tmp, out);
  } catch (const std::exception& e) {
    fs::remove_all(tmp, ec);
    throw std::runtime_error(std::string(e.what()) + " (no frames written; partial output " +
                             tmp.string() + " removed)");
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace ripsnav::render
