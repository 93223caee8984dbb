// ripsnav render RUN_DIR [--out DIR] [--size WxH] [--every K] [--from S] [--to S]
//   [--fps F [--max-frames N]] [--view 2d|3d] [--camera AZ,EL[,DIST]] [--orbit DEG]
//   [--fit world|team] [--viewport XMIN,YMIN,XMAX,YMAX] [--show LIST] [--aa K] [--zlevel N]
//   [--video FILE.mp4|FILE.gif] [--video-fps N]
// Renders the frames of a run folder to PNG (frame_%06d.png, numbered in order of the selected
// steps) and optionally a video with ffmpeg. Prints where the frames (and the video) are.
//
// Without --fps: one frame per selected step (--from/--to/--every). With --fps F: the schedule
// of steps --from..--to is sampled at F frames per second of schedule time, so the team is seen
// in mid-motion: about F x (the span's duration_s sum) + 1 frames. --every does not apply, and
// more than --max-frames (default 10000) frames is an error before anything is drawn, so a long
// mission never turns into an unbounded frame count. The video plays --video-fps frames per
// second (default 10), i.e. video-fps / F times faster than the schedule.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "maps/input_error.hpp"
#include "maps/points_csv.hpp"
#include "render/sequence.hpp"
#include "render/video.hpp"

namespace ripsnav::cli {
namespace {

constexpr const char* kShowItems =
    "edges, sensing, simplices, tetrahedra, fences, path, goal, text, grid";

struct RenderOptions {
  std::string run_dir;
  std::string out;
  std::string size = "1280x720";
  std::string every = "1";
  std::string from = "0";
  std::string to;
  std::string view;
  std::string camera;
  std::string orbit = "0";
  std::string fit = "world";
  std::string viewport;
  std::string show;
  std::string aa;
  std::string zlevel = "2";
  std::string video;
  std::string video_fps = "10";
  std::string fps;  // "" -> one frame per step
  std::string max_frames;  // "" -> 10000
};

std::string q(const std::string& s) { return "'" + s + "'"; }

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  if (!s.empty() && s.back() == ',') out.push_back("");
  return out;
}

int parse_int_in(const std::string& opt, const std::string& text, int lo, int hi) {
  const ParsedNumber n = parse_number(text);
  if (!n.ok() || n.value < lo || n.value > hi || n.value != std::floor(n.value)) {
    throw InputError(opt, "expected an integer in " + std::to_string(lo) + ".." +
                              std::to_string(hi) + ", got " + q(text));
  }
  return int(n.value);
}

std::vector<double> parse_numbers(const std::string& opt, const std::string& text,
                                  std::size_t min_n, std::size_t max_n, const char* form) {
  const auto parts = split_commas(text);
  std::vector<double> v;
  for (const auto& p : parts) {
    const ParsedNumber n = parse_number(p);
    if (!n.ok()) break;
    v.push_back(n.value);
  }
  if (v.size() != parts.size() || v.size() < min_n || v.size() > max_n) {
    throw InputError(opt, std::string("expected ") + form + ", got " + q(text));
  }
  return v;
}

void parse_size(const std::string& text, render::RenderDef& r) {
  const auto x = text.find('x');
  if (x != std::string::npos) {
    const ParsedNumber w = parse_number(text.substr(0, x)), h = parse_number(text.substr(x + 1));
    auto ok = [](const ParsedNumber& n) {
      return n.ok() && n.value >= 16 && n.value <= 8192 && n.value == std::floor(n.value);
    };
    if (ok(w) && ok(h)) {
      r.width = int(w.value);
      r.height = int(h.value);
      return;
    }
  }
  throw InputError(
      "--size", "expected WIDTHxHEIGHT with integers in 16..8192, e.g. 1280x720, got " + q(text));
}

void parse_show(const std::string& text, render::SceneDef& s) {
  s = render::SceneDef{};
  bool* flags[] = {&s.edges, &s.sensing, &s.simplices, &s.tetrahedra, &s.fences,
                   &s.path,  &s.goal,    &s.text,      &s.grid};
  const char* names[] = {"edges", "sensing", "simplices", "tetrahedra", "fences",
                         "path",  "goal",    "text",      "grid"};
  for (bool* f : flags) *f = false;
  if (text == "none") return;
  for (const auto& item : split_commas(text)) {
    bool found = false;
    for (std::size_t i = 0; i < std::size(names); ++i) {
      if (item == names[i] || item == "all") {
        *flags[i] = true;
        found = true;
      }
    }
    if (!found) {
      throw InputError("--show", std::string("expected a comma-separated list of ") + kShowItems +
                                     " (or all, none), got " + q(item));
    }
  }
  // Sensing edges are a refinement of the edges.
  if (s.sensing && !s.edges) s.edges = true;
}

render::SequenceDef to_def(const RenderOptions& o) {
  render::SequenceDef d;
  d.run_dir = o.run_dir;
  d.out_dir = o.out;
  parse_size(o.size, d.render);
  d.steps.every = parse_int_in("--every", o.every, 1, 1 << 30);
  d.steps.from = parse_int_in("--from", o.from, 0, 1 << 30);
  if (!o.to.empty()) d.steps.to = parse_int_in("--to", o.to, d.steps.from, 1 << 30);
  if (o.view == "2d") {
    d.camera.view = render::View::TwoD;
  } else if (o.view == "3d") {
    d.camera.view = render::View::ThreeD;
  } else if (!o.view.empty()) {
    throw InputError("--view", "expected 2d or 3d, got " + q(o.view));
  }
  if (!o.camera.empty()) {
    const auto v = parse_numbers("--camera", o.camera, 2, 3,
                                 "AZIMUTH,ELEVATION[,DISTANCE] in degrees and world units");
    if (v[1] < -89.9 || v[1] > 89.9 || (v.size() == 3 && !(v[2] > 0))) {
      throw InputError("--camera", "expected an elevation in -89.9..89.9 and a distance > 0, got " +
                                       q(o.camera));
    }
    d.camera.orbit.azimuth_deg = v[0];
    d.camera.orbit.elevation_deg = v[1];
    if (v.size() == 3) d.camera.orbit.distance = v[2];
  }
  d.camera.orbit_deg_per_frame = parse_numbers("--orbit", o.orbit, 1, 1, "degrees per frame")[0];
  if (o.fit == "world") {
    d.camera.fit = render::Fit::World;
  } else if (o.fit == "team") {
    d.camera.fit = render::Fit::Team;
  } else {
    throw InputError("--fit", "expected world or team, got " + q(o.fit));
  }
  if (!o.viewport.empty()) {
    const auto v = parse_numbers("--viewport", o.viewport, 4, 4, "XMIN,YMIN,XMAX,YMAX");
    if (!(v[2] > v[0] && v[3] > v[1])) {
      throw InputError("--viewport", "expected XMIN < XMAX and YMIN < YMAX, got " + q(o.viewport));
    }
    d.camera.viewport = render::Rect2{v[0], v[1], v[2], v[3]};
  }
  if (!o.show.empty()) {
    parse_show(o.show, d.scene);
    d.auto_grid = false;
  }
  if (!o.fps.empty()) {
    const ParsedNumber f = parse_number(o.fps);
    if (!f.ok() || !(f.value > 0)) {
      throw InputError("--fps",
                       "expected a finite number > 0 (frames per second of schedule "
                       "time), got " +
                           q(o.fps));
    }
    d.fps = f.value;
  }
  if (!o.max_frames.empty()) {
    if (!d.fps) throw InputError("--max-frames", "expected --fps too (it limits sampled frames)");
    d.max_frames = parse_int_in("--max-frames", o.max_frames, 1, 1000000);
  }
  d.render.supersample = o.aa.empty() ? 0 : parse_int_in("--aa", o.aa, 1, 4);
  d.png.zlib_level = parse_int_in("--zlevel", o.zlevel, 0, 9);
  return d;
}

int run_render(const RenderOptions& o) {
  const render::SequenceDef def = to_def(o);
  const int video_fps = parse_int_in("--video-fps", o.video_fps, 1, 240);
  if (!o.video.empty() && !render::video_format(o.video)) {
    throw InputError("--video", "expected a file name ending in .mp4 or .gif, got " + q(o.video));
  }
  render::SequenceResult r;
  try {
    r = render::render_sequence(def);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ripsnav render: %s\n", e.what());
    return 1;
  }
  char line[512];
  char span[128];
  if (def.fps) {
    std::snprintf(span, sizeof span, "steps %d..%d at %.6g fps over %.2f s of schedule",
                  r.first_step, r.last_step, *def.fps, r.schedule_s);
  } else {
    std::snprintf(span, sizeof span, "steps %d..%d every %d", r.first_step, r.last_step,
                  def.steps.every);
  }
  std::snprintf(line, sizeof line,
                "frames: %s/frame_%06d.png .. frame_%06d.png (%d frames, %s, %dx%d, %.2f s)\n",
                r.out_dir.c_str(), 0, r.frames - 1, r.frames, span, r.width, r.height, r.seconds);
  std::string out = line;
  if (o.video.empty()) {
    write_stdout(out);
    return 0;
  }
  const render::VideoResult v = render::make_video({r.out_dir, o.video, video_fps});
  switch (v.status) {
    case render::VideoStatus::Written:
      write_stdout(out + "video: " + o.video + "\n");
      return 0;
    case render::VideoStatus::FfmpegMissing:
      write_stdout(out);
      std::fprintf(stderr, "ripsnav render: warning: no video written: %s\n", v.message.c_str());
      return 0;
    case render::VideoStatus::Failed:
      break;
  }
  write_stdout(out);
  std::fprintf(stderr, "ripsnav render: no video written: %s\n", v.message.c_str());
  return 1;
}

}  // namespace

Command register_render(CLI::App& parent) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* app =
      parent.add_subcommand("render", "Render a run folder's frames to PNG (and a video)");
  app->add_option("RUN_DIR", o->run_dir, "run folder (world.json, trajectory.csv, steps.csv, ...)")
      ->required();
  app->add_option("--out", o->out, "frame folder (default RUN_DIR/frames)");
  app->add_option("--size", o->size, "image size WIDTHxHEIGHT (default 1280x720)");
  app->add_option("--every", o->every, "render every K-th step (default 1; not with --fps)");
  app->add_option("--from", o->from, "first step (default 0)");
  app->add_option("--to", o->to, "last step (default: the last)");
  app->add_option("--fps", o->fps,
                  "sample the schedule at F frames per second of schedule time (robots in "
                  "mid-motion; about F x schedule seconds + 1 frames) instead of one frame per "
                  "step");
  app->add_option("--max-frames", o->max_frames,
                  "with --fps: refuse to draw more than N frames (default 10000, at most 1000000)");
  app->add_option("--view", o->view, "2d (top-down) or 3d (orbit camera); default: the run's dim");
  app->add_option("--camera", o->camera,
                  "3D camera AZIMUTH,ELEVATION[,DISTANCE] (degrees, world units)");
  app->add_option("--orbit", o->orbit, "3D: azimuth degrees added per frame (default 0)");
  app->add_option("--fit", o->fit,
                  "fit the view to the world or to the team with a margin of R (default world)");
  app->add_option("--viewport", o->viewport, "2D: world rectangle XMIN,YMIN,XMAX,YMAX to show");
  app->add_option("--show", o->show,
                  std::string("layers to draw, comma-separated: ") + kShowItems +
                      ", all or none (default: all but tetrahedra; grid in 3D only)");
  app->add_option("--aa", o->aa, "supersampling factor 1..4 (default 1 in 2D, 2 in 3D)");
  app->add_option("--zlevel", o->zlevel, "PNG zlib level 0..9 (default 2)");
  app->add_option("--video", o->video, "also write FILE.mp4 (H.264) or FILE.gif with ffmpeg");
  app->add_option("--video-fps", o->video_fps, "video frame rate 1..240 (default 10)");
  return {app, [o] { return run_render(*o); }};
}

}  // namespace ripsnav::cli
