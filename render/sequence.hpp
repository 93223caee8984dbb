// Renders the frames of a run folder to frame_%06d.png files, numbered 0,1,2,... in the order of
// the selected steps, or with `fps` in the order of the sampled times (timeline.hpp). Frames are
// drawn one after another on one GL context and encoded in parallel (OpenMP tasks) while the next
// frames are drawn; every frame is encoded on its own, so the bytes do not depend on the thread
// count.
//
// Output is atomic per call: frames go to a hidden temporary folder beside the output folder and
// are moved in only when all of them are written. Old frame_*.png files in the output folder are
// replaced; nothing else in it is touched. On failure the temporary folder is removed.
#pragma once
#include <optional>
#include <string>

#include "render/camera.hpp"
#include "render/gl_renderer.hpp"
#include "render/png_writer.hpp"
#include "render/run_reader.hpp"
#include "render/scene_builder.hpp"
#include "render/timeline.hpp"

namespace ripsnav::render {

enum class View : std::uint8_t { Auto, TwoD, ThreeD };  // Auto: the run's dimension

struct CameraDef {
  View view = View::Auto;
  Fit fit = Fit::World;
  std::optional<Rect2> viewport;   // 2D views: overrides fit
  Orbit orbit;                     // 3D views
  double orbit_deg_per_frame = 0;  // added to the azimuth per frame
};

struct SequenceDef {
  std::string run_dir;
  std::string out_dir;  // "" -> RUN_DIR/frames
  StepSelection steps;
  // Sample the schedule at fps frames per second of schedule time instead of one frame per step
  // (needs steps.every == 1). More than max_frames frames is an InputError before anything is
  // drawn.
  std::optional<double> fps;
  long long max_frames = 10000;
  RenderDef render;  // supersample 0 -> 1 for 2D views, 2 for 3D views
  SceneDef scene;
  bool auto_grid = true;  // also draw the ground grid in 3D views
  CameraDef camera;
  PngDef png;
  int batch = 4;  // frames drawn before their encoding is handed out
};

struct SequenceResult {
  std::string out_dir;
  int frames = 0;
  int first_step = 0, last_step = 0;
  double schedule_s = 0;  // with fps: the schedule time the frames span
  int width = 0, height = 0;
  double seconds = 0;
};

// The camera of frame `index` (exposed for tests and the benchmark).
Camera frame_camera(const Scene& s, const CameraDef& def, bool three_d, int index, int width,
                    int height);

// Throws InputError for run-folder and option problems (before anything is written) and
// std::runtime_error for rendering or file-system failures (after removing partial output).
SequenceResult render_sequence(const SequenceDef& def);

}  // namespace ripsnav::render
