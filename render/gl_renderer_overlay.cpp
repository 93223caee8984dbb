#include <algorithm>

#include "render/gl_renderer_impl.hpp"

namespace ripsnav::render {
namespace {

Eigen::Matrix4d pixel_matrix(int w, int h) {
  // Pixels (x right, y down) to NDC.
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 0) = 2.0 / w;
  m(0, 3) = -1;
  m(1, 1) = -2.0 / h;
  m(1, 3) = 1;
  return m;
}

}  // namespace

void GlRenderer::Impl::draw_overlay(const Scene& s) {
  if (s.overlay.empty()) return;
  const float k = float(def.supersample);
  const float pad = 6 * k, x0 = 8 * k, y0 = 8 * k;
  const float lh = float(atlas->line_height());
  text_v.clear();
  float width = 0;
  for (std::size_t i = 0; i < s.overlay.size(); ++i) {
    quads.clear();
    width = std::max(width, atlas->layout(s.overlay[i], quads));
    const float oy = y0 + float(i) * lh;
    for (const GlyphQuad& q : quads) {
      const TextVert a{{x0 + q.x0, oy + q.y0}, {q.u0, q.v0}, s.text};
      const TextVert b{{x0 + q.x1, oy + q.y0}, {q.u1, q.v0}, s.text};
      const TextVert c{{x0 + q.x1, oy + q.y1}, {q.u1, q.v1}, s.text};
      const TextVert d{{x0 + q.x0, oy + q.y1}, {q.u0, q.v1}, s.text};
      for (const TextVert& v : {a, b, c, a, c, d}) text_v.push_back(v);
    }
  }
  // Box behind the text, then the glyphs.
  const float bx0 = x0 - pad, by0 = y0 - pad;
  const float bx1 = x0 + width + pad, by1 = y0 + lh * float(s.overlay.size()) + pad;
  flat_v.clear();
  const FlatVert v00{{bx0, by0, 0}, s.text_box}, v10{{bx1, by0, 0}, s.text_box},
      v11{{bx1, by1, 0}, s.text_box}, v01{{bx0, by1, 0}, s.text_box};
  for (const FlatVert& v : {v00, v10, v11, v00, v11, v01}) flat_v.push_back(v);
  glUseProgram(p_flat);
  gl_detail::set_mat(p_flat, "u_vp", pixel_matrix(iw, ih));
  glBindVertexArray(flat.vao);
  flat.upload(flat_v);
  glDrawArrays(GL_TRIANGLES, 0, 6);

  glUseProgram(p_text);
  glUniform2f(glGetUniformLocation(p_text, "u_viewport"), float(iw), float(ih));
  glUniform1i(glGetUniformLocation(p_text, "u_atlas"), 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, atlas_tex);
  glBindVertexArray(text.vao);
  text.upload(text_v);
  glDrawArrays(GL_TRIANGLES, 0, GLsizei(text_v.size()));
}

}  // namespace ripsnav::render
