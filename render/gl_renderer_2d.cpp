#include <algorithm>
#include <cmath>

#include "render/gl_renderer_impl.hpp"

namespace ripsnav::render {

using gl_detail::copy3;
using gl_detail::set_mat;

// Non-zero winding fill: every ring is fanned from its first vertex into the stencil buffer
// (front faces increment, back faces decrement), then one cover quad paints where it is non-zero.
void GlRenderer::Impl::draw_rings(const Scene& s, const Eigen::Matrix4d& vp) {
  if (s.obstacle_rings.empty()) return;
  flat_v.clear();
  float lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  for (const auto& ring : s.obstacle_rings) {
    for (std::size_t i = 1; i + 1 < ring.size(); ++i) {
      for (const P2& q : {ring[0], ring[i], ring[i + 1]}) {
        flat_v.push_back({{q[0], q[1], 0.0f}, s.obstacle_fill});
      }
    }
    for (const P2& q : ring) {
      lo[0] = std::min(lo[0], q[0]);
      lo[1] = std::min(lo[1], q[1]);
      hi[0] = std::max(hi[0], q[0]);
      hi[1] = std::max(hi[1], q[1]);
    }
  }
  const std::size_t fan = flat_v.size();
  const FlatVert c00{{lo[0], lo[1], 0}, s.obstacle_fill}, c10{{hi[0], lo[1], 0}, s.obstacle_fill},
      c11{{hi[0], hi[1], 0}, s.obstacle_fill}, c01{{lo[0], hi[1], 0}, s.obstacle_fill};
  for (const FlatVert& v : {c00, c10, c11, c00, c11, c01}) flat_v.push_back(v);

  glUseProgram(p_flat);
  set_mat(p_flat, "u_vp", vp);
  glBindVertexArray(flat.vao);
  flat.upload(flat_v);
  glEnable(GL_STENCIL_TEST);
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  GLboolean depth_was = GL_FALSE;
  glGetBooleanv(GL_DEPTH_WRITEMASK, &depth_was);
  glDepthMask(GL_FALSE);
  glStencilFunc(GL_ALWAYS, 0, 0xff);
  glStencilOpSeparate(GL_FRONT, GL_KEEP, GL_KEEP, GL_INCR_WRAP);
  glStencilOpSeparate(GL_BACK, GL_KEEP, GL_KEEP, GL_DECR_WRAP);
  glDrawArrays(GL_TRIANGLES, 0, GLsizei(fan));
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDepthMask(depth_was);
  glStencilFunc(GL_NOTEQUAL, 0, 0xff);
  glStencilOp(GL_ZERO, GL_ZERO, GL_ZERO);  // leaves the stencil clear for the next use
  glDrawArrays(GL_TRIANGLES, GLsizei(fan), 6);
  glDisable(GL_STENCIL_TEST);

  // Outlines hide the staircase of the fill at supersample 1.
  std::vector<Line> outlines;
  if (s.obstacle_edge_px > 0) {
    for (const auto& ring : s.obstacle_rings) {
      for (std::size_t i = 0; i < ring.size(); ++i) {
        const P2& a = ring[i];
        const P2& b = ring[(i + 1) % ring.size()];
        outlines.push_back({{a[0], a[1], 0}, {b[0], b[1], 0}, s.obstacle_edge, s.obstacle_edge_px});
      }
    }
    draw_lines(outlines, {}, vp);
  }
}

void GlRenderer::Impl::draw_triangles(const std::vector<Triangle>& tris,
                                      const Eigen::Matrix4d& vp) {
  if (tris.empty()) return;
  flat_v.clear();
  for (const Triangle& t : tris) {
    for (const P3& p : t.v) flat_v.push_back({{p[0], p[1], p[2]}, t.color});
  }
  glUseProgram(p_flat);
  set_mat(p_flat, "u_vp", vp);
  glBindVertexArray(flat.vao);
  flat.upload(flat_v);
  glDrawArrays(GL_TRIANGLES, 0, GLsizei(flat_v.size()));
}

void GlRenderer::Impl::draw_lines(const std::vector<Line>& lines, const std::vector<Arrow>& arrows,
                                  const Eigen::Matrix4d& vp) {
  if (lines.empty() && arrows.empty()) return;
  line_v.clear();
  for (const Line& l : lines) {
    LineInst li{};
    copy3(li.a, l.a);
    copy3(li.b, l.b);
    li.c = l.color;
    li.size[0] = l.width_px;
    li.size[1] = 0;
    line_v.push_back(li);
  }
  const std::size_t n_lines = line_v.size();
  for (const Arrow& a : arrows) {
    LineInst li{};
    copy3(li.a, a.from);
    copy3(li.b, a.to);
    li.c = a.color;
    li.size[0] = a.width_px;
    li.size[1] = std::max(a.head_px, 0.01f);
    line_v.push_back(li);
  }
  glUseProgram(p_line);
  set_mat(p_line, "u_vp", vp);
  glUniform2f(glGetUniformLocation(p_line, "u_viewport"), float(iw), float(ih));
  glUniform1f(glGetUniformLocation(p_line, "u_scale"), float(def.supersample));
  glBindVertexArray(line.vao);
  line.upload(line_v);
  if (n_lines > 0) glDrawArraysInstanced(GL_TRIANGLES, 0, 6, GLsizei(n_lines));
  if (line_v.size() > n_lines) {
    glDrawArraysInstancedBaseInstance(GL_TRIANGLES, 0, 9, GLsizei(line_v.size() - n_lines),
                                      GLuint(n_lines));
  }
}

// Goal regions: disks with an edge, drawn under the simplices.
void GlRenderer::Impl::fill_regions_2d(const Scene& s) {
  for (const Region& r : s.regions) {
    DiskInst d{};
    copy3(d.c, r.c);
    d.radius[0] = std::max(r.radius, 1e-30f);
    d.radius[2] = 1.5f;
    d.fill = r.fill;
    d.edge = r.edge;
    disk_v.push_back(d);
  }
}

void GlRenderer::Impl::fill_disks_2d(const Scene& s) {
  for (const Ball& b : s.balls) {
    DiskInst d{};
    copy3(d.c, b.c);
    d.radius[0] = std::max(b.radius, 1e-30f);
    d.radius[2] = b.radius > 0 ? 1.25f : 0.0f;
    d.radius[3] = b.crossed ? 1.0f : 0.0f;
    d.fill = b.fill;
    d.edge = b.outline;
    disk_v.push_back(d);
  }
}

void GlRenderer::Impl::fill_markers(const Scene& s) {
  for (const Marker& m : s.markers) {
    DiskInst d{};
    copy3(d.c, m.c);
    d.radius[1] = m.size_px;
    d.radius[2] = m.shape == MarkerShape::Ring ? 2.0f : 1.5f;
    d.radius[3] = m.shape == MarkerShape::Diamond ? 2.0f : 3.0f;
    d.fill = m.fill;
    d.edge = m.shape == MarkerShape::Ring ? m.fill : m.outline;
    disk_v.push_back(d);
  }
}

void GlRenderer::Impl::draw_disks(const Eigen::Matrix4d& vp, double px_per_unit) {
  if (disk_v.empty()) return;
  glUseProgram(p_disk);
  set_mat(p_disk, "u_vp", vp);
  glUniform2f(glGetUniformLocation(p_disk, "u_viewport"), float(iw), float(ih));
  glUniform1f(glGetUniformLocation(p_disk, "u_scale"), float(def.supersample));
  glUniform1f(glGetUniformLocation(p_disk, "u_px_per_unit"), float(px_per_unit * def.supersample));
  glUniform1f(glGetUniformLocation(p_disk, "u_min_px"), def.min_ball_px);
  glBindVertexArray(disk.vao);
  disk.upload(disk_v);
  glDrawArraysInstanced(GL_TRIANGLES, 0, 6, GLsizei(disk_v.size()));
}

}  // namespace ripsnav::render
