#include "render/gl_renderer.hpp"

#include <stdexcept>

#include "render/gl_renderer_impl.hpp"

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

// The parts of GlRenderer::Impl (gl_renderer_impl.hpp): context, framebuffer and readback in
// gl_renderer_context.cpp, shaders in gl_renderer_shaders.cpp, 2D drawing (fills, lines, disks)
// in gl_renderer_2d.cpp, meshes and spheres in gl_renderer_3d.cpp, the text box in
// gl_renderer_overlay.cpp. This file: the public interface and the draw order of a frame.

namespace ripsnav::render {
namespace {

// libOSMesa keeps per-context buffers it never frees (Mesa 22); under LeakSanitizer its
// allocations are not tracked, so the sanitizer pass reports only ripsnav's own leaks.
struct MesaAllocations {
#if defined(__SANITIZE_ADDRESS__)
  MesaAllocations() { __lsan_disable(); }
  ~MesaAllocations() { __lsan_enable(); }
#endif
};

}  // namespace

GlRenderer::GlRenderer(const RenderDef& def) : impl_(std::make_unique<Impl>()) {
  [[maybe_unused]] const MesaAllocations untracked{};
  impl_->def = def;
  try {
    impl_->init();
  } catch (...) {
    impl_->destroy();
    throw;
  }
}

GlRenderer::~GlRenderer() {
  [[maybe_unused]] const MesaAllocations untracked{};
  impl_->destroy();
}

void GlRenderer::make_current() {
  [[maybe_unused]] const MesaAllocations untracked{};
  if (!OSMesaMakeCurrent(impl_->ctx, impl_->dummy.data(), GL_UNSIGNED_BYTE, 16, 16)) {
    throw std::runtime_error("OSMesa: cannot make the context current");
  }
}

void GlRenderer::release_current() {
  [[maybe_unused]] const MesaAllocations untracked{};
  OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
}

const RenderDef& GlRenderer::def() const { return impl_->def; }

Image GlRenderer::render(const Scene& s, const Camera& cam) {
  Image img;
  render(s, cam, img);
  return img;
}

void GlRenderer::render(const Scene& s, const Camera& cam, Image& out) {
  Impl& m = *impl_;
  if (cam.width != m.def.width || cam.height != m.def.height) {
    throw std::invalid_argument("camera size differs from the renderer's size");
  }
  if (OSMesaGetCurrentContext() != m.ctx) make_current();
  const Eigen::Matrix4d vp = cam.view_proj();
  const bool style3d = cam.perspective || s.dim == 3;

  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  glViewport(0, 0, m.iw, m.ih);
  glDisable(GL_CULL_FACE);
  glDisable(GL_SCISSOR_TEST);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(GL_TRUE);
  glStencilMask(0xff);
  glClearColor(s.background.r / 255.0f, s.background.g / 255.0f, s.background.b / 255.0f, 1.0f);
  glClearDepth(1.0);
  glClearStencil(0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);

  m.disk_v.clear();
  m.sphere_v.clear();
  if (!style3d) {
    m.pass_2d(s, cam, vp);
  } else {
    m.pass_3d(s, cam, vp);
  }
  glDisable(GL_DEPTH_TEST);
  m.draw_overlay(s);
  m.resolve(out);
}

void GlRenderer::Impl::pass_2d(const Scene& s, const Camera& cam, const Eigen::Matrix4d& vp) {
  // Painter's order, no depth.
  glDisable(GL_DEPTH_TEST);
  draw_rings(s, vp);
  fill_regions_2d(s);
  draw_disks(vp, cam.px_per_unit);
  draw_triangles(s.triangles, vp);
  draw_lines(s.lines, s.arrows, vp);
  disk_v.clear();
  fill_disks_2d(s);
  fill_markers(s);
  draw_disks(vp, cam.px_per_unit);
}

void GlRenderer::Impl::pass_3d(const Scene& s, const Camera& cam, const Eigen::Matrix4d& vp) {
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  // Opaque first, with depth writes.
  draw_rings(s, vp);
  draw_mesh(s, cam);
  for (const Ball& b : s.balls) {
    sphere_v.push_back({{b.c[0], b.c[1], b.c[2]}, b.radius, b.fill});
  }
  draw_spheres(cam);
  // Translucent and thin things test depth but do not write it.
  glDepthMask(GL_FALSE);
  draw_lines(s.lines, s.arrows, vp);
  sphere_v.clear();
  for (const Region& r : s.regions) {
    sphere_v.push_back({{r.c[0], r.c[1], r.c[2]}, r.radius, r.fill});
  }
  draw_spheres(cam);
  draw_triangles(s.triangles, vp);
  glDisable(GL_DEPTH_TEST);
  fill_markers(s);
  draw_disks(vp, cam.px_per_unit);
  glDepthMask(GL_TRUE);
}

}  // namespace ripsnav::render
