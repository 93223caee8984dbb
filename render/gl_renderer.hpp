// Draws a Scene with OpenGL 4.5 core in an off-screen OSMesa (llvmpipe) context: no display, no
// GPU, no libGL. Output is an 8-bit RGB image. The same scene, camera and options give the same
// pixels (llvmpipe is deterministic for a fixed draw order, which the renderer fixes).
//
// Anti-aliasing: disks, lines and markers are smoothed analytically in their fragment shaders
// (one-pixel coverage ramps); everything else, polygon and sphere edges included, is smoothed by
// supersampling: the frame is drawn at k x k the size and box-filtered down.
#pragma once
#include <memory>
#include <string>

#include "render/camera.hpp"
#include "render/image.hpp"
#include "render/scene.hpp"
#include "render/text.hpp"

namespace ripsnav::render {

struct RenderDef {
  int width = 1280;
  int height = 720;
  int supersample = 1;  // k in 1..4
  std::string font_path = kDefaultFont;
  int font_px = 15;          // overlay text height in output pixels
  float min_ball_px = 2.5f;  // a body is never drawn with a smaller radius (output pixels)
};

class GlRenderer {
 public:
  // Creates the context and its resources and makes it current on the calling thread. Throws
  // std::runtime_error (context, font) or std::invalid_argument (sizes).
  explicit GlRenderer(const RenderDef& def);
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  // A context is current on one thread at a time: call before render() on another thread.
  void make_current();
  // Unbinds the context from the calling thread (before another thread makes it current).
  void release_current();
  // The camera's size must equal the renderer's.
  Image render(const Scene& scene, const Camera& cam);
  // Same, into `out`, reusing its storage (no page faults for a recycled frame buffer).
  void render(const Scene& scene, const Camera& cam, Image& out);
  const RenderDef& def() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ripsnav::render
