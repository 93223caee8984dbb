#include <Eigen/Geometry>

#include "render/gl_renderer_impl.hpp"

namespace ripsnav::render {

using gl_detail::set_mat;

// A sequence's frames share one static mesh (a million triangles for a large world): it is
// tessellated and uploaded once, and kept while the scene's triangles are the same ones. Comparing
// the vertices costs a fraction of building and copying the vertex buffer.
bool GlRenderer::Impl::mesh_uploaded(const std::vector<Triangle>& tris) const {
  if (tris.size() != mesh_key.size()) return false;
  for (std::size_t i = 0; i < tris.size(); ++i)
    if (tris[i].v != mesh_key[i]) return false;
  return true;
}

void GlRenderer::Impl::upload_mesh(const std::vector<Triangle>& tris) {
  mesh_v.clear();
  mesh_v.reserve(3 * tris.size());
  mesh_key.resize(tris.size());
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const Triangle& t = tris[i];
    mesh_key[i] = t.v;
    const Eigen::Vector3f a(t.v[0][0], t.v[0][1], t.v[0][2]);
    const Eigen::Vector3f b(t.v[1][0], t.v[1][1], t.v[1][2]);
    const Eigen::Vector3f c(t.v[2][0], t.v[2][1], t.v[2][2]);
    Eigen::Vector3f n = (b - a).cross(c - a);
    const float len = n.norm();
    n = len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f(0, 0, 1);
    for (const P3& p : t.v) mesh_v.push_back({{p[0], p[1], p[2]}, {n[0], n[1], n[2]}});
  }
  glBindVertexArray(mesh.vao);
  glBindBuffer(GL_ARRAY_BUFFER, mesh.vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(mesh_v.size() * sizeof(MeshVert)), mesh_v.data(),
               GL_STATIC_DRAW);
  mesh_vertices = mesh_v.size();
  std::vector<MeshVert>().swap(mesh_v);  // the GL buffer holds them now
}

void GlRenderer::Impl::draw_mesh(const Scene& s, const Camera& cam) {
  if (s.obstacle_triangles.empty()) return;
  if (!mesh_uploaded(s.obstacle_triangles)) upload_mesh(s.obstacle_triangles);
  glUseProgram(p_mesh);
  set_mat(p_mesh, "u_view", cam.view);
  set_mat(p_mesh, "u_proj", cam.proj);
  glUniform1i(glGetUniformLocation(p_mesh, "u_ortho"), cam.perspective ? 0 : 1);
  const Color& c = s.obstacle_fill;
  glUniform4f(glGetUniformLocation(p_mesh, "u_color"), c.r / 255.0f, c.g / 255.0f, c.b / 255.0f,
              c.a / 255.0f);
  glBindVertexArray(mesh.vao);
  glDrawArrays(GL_TRIANGLES, 0, GLsizei(mesh_vertices));
}

void GlRenderer::Impl::draw_spheres(const Camera& cam) {
  if (sphere_v.empty()) return;
  glUseProgram(p_sphere);
  set_mat(p_sphere, "u_view", cam.view);
  set_mat(p_sphere, "u_proj", cam.proj);
  glUniform1i(glGetUniformLocation(p_sphere, "u_ortho"), cam.perspective ? 0 : 1);
  // Minimum size only where it is well defined (orthographic: pixels per unit is constant).
  const double min_r = cam.perspective ? 0.0 : def.min_ball_px / cam.px_per_unit;
  glUniform1f(glGetUniformLocation(p_sphere, "u_min_radius"), float(min_r));
  glBindVertexArray(sphere.vao);
  sphere.upload(sphere_v);
  glDrawArraysInstanced(GL_TRIANGLES, 0, 6, GLsizei(sphere_v.size()));
}

}  // namespace ripsnav::render
