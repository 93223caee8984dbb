// Private to render/gl_renderer*.cpp: GlRenderer's state (Impl), the vertex layouts and the GL
// helpers its parts share. Includes the GL and OSMesa headers, so only render/ may include it.
#pragma once
// GL_GLEXT_PROTOTYPES (set by render/CMakeLists.txt): libOSMesa exports the GL 3.x/4.x entry
// points used here directly; nothing links libGL.
#include <GL/glcorearb.h>
#include <GL/osmesa.h>

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <initializer_list>
#include <memory>
#include <vector>

#include "render/gl_renderer.hpp"

namespace ripsnav::render {
namespace gl_detail {

// ---------------------------------------------------------------------------------------------
// Vertex layouts (tightly packed; colours as normalised bytes).

struct FlatVert {
  float p[3];
  Color c;
};
struct LineInst {
  float a[3], b[3];
  Color c;
  float size[2];
};
struct DiskInst {
  float c[3];
  float radius[4];
  Color fill, edge;
};
struct SphereInst {
  float c[3];
  float r;
  Color color;
};
struct MeshVert {
  float p[3], n[3];
};
struct TextVert {
  float p[2], uv[2];
  Color c;
};

inline void copy3(float* dst, const P3& p) {
  dst[0] = p[0];
  dst[1] = p[1];
  dst[2] = p[2];
}

// One attribute of a vertex or instance layout.
struct Attr {
  GLint size;
  GLenum type;  // GL_FLOAT or GL_UNSIGNED_BYTE (normalised)
  std::size_t offset;
};

// A VAO over one dynamic buffer. Instanced layouts advance once per instance.
struct Batch {
  GLuint vao = 0, vbo = 0;
  void init(std::size_t stride, std::initializer_list<Attr> attrs, bool instanced);
  template <class T>
  void upload(const std::vector<T>& data) {
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(data.size() * sizeof(T)), data.data(), GL_STREAM_DRAW);
  }
  void destroy();
};

inline void set_mat(GLuint prog, const char* name, const Eigen::Matrix4d& m) {
  const Eigen::Matrix4f f = m.cast<float>();
  glUniformMatrix4fv(glGetUniformLocation(prog, name), 1, GL_FALSE, f.data());  // column-major
}

}  // namespace gl_detail

struct GlRenderer::Impl {
  using FlatVert = gl_detail::FlatVert;
  using LineInst = gl_detail::LineInst;
  using DiskInst = gl_detail::DiskInst;
  using SphereInst = gl_detail::SphereInst;
  using MeshVert = gl_detail::MeshVert;
  using TextVert = gl_detail::TextVert;
  using Batch = gl_detail::Batch;

  RenderDef def;
  int iw = 0, ih = 0;  // internal (supersampled) size
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> dummy;
  GLuint fbo = 0, color_rb = 0, depth_rb = 0;
  GLuint p_flat = 0, p_line = 0, p_disk = 0, p_sphere = 0, p_mesh = 0, p_text = 0;
  Batch flat, line, disk, sphere, mesh, text;
  GLuint atlas_tex = 0;
  std::unique_ptr<GlyphAtlas> atlas;
  std::vector<unsigned char> readback;

  // Scratch buffers reused across frames.
  std::vector<FlatVert> flat_v;
  std::vector<LineInst> line_v;
  std::vector<DiskInst> disk_v;
  std::vector<SphereInst> sphere_v;
  std::vector<MeshVert> mesh_v;             // scratch of upload_mesh()
  std::vector<std::array<P3, 3>> mesh_key;   // the triangles in the mesh buffer
  std::size_t mesh_vertices = 0;
  std::vector<TextVert> text_v;
  std::vector<GlyphQuad> quads;

  // gl_renderer_context.cpp: context, framebuffer, batches, atlas; readback.
  void init();
  void create_context();
  void create_framebuffer();
  void create_batches();
  void create_atlas();
  void destroy();
  void resolve(Image& img);
  // gl_renderer_shaders.cpp
  void create_programs();
  // gl_renderer_2d.cpp (rings, triangles and lines are drawn in 3D views too)
  void draw_rings(const Scene& s, const Eigen::Matrix4d& vp);
  void draw_triangles(const std::vector<Triangle>& tris, const Eigen::Matrix4d& vp);
  void draw_lines(const std::vector<Line>& lines, const std::vector<Arrow>& arrows,
                  const Eigen::Matrix4d& vp);
  void draw_disks(const Eigen::Matrix4d& vp, double px_per_unit);
  void fill_regions_2d(const Scene& s);
  void fill_disks_2d(const Scene& s);
  void fill_markers(const Scene& s);
  // gl_renderer_3d.cpp
  void draw_mesh(const Scene& s, const Camera& cam);
  bool mesh_uploaded(const std::vector<Triangle>& tris) const;
  void upload_mesh(const std::vector<Triangle>& tris);
  void draw_spheres(const Camera& cam);
  // gl_renderer_overlay.cpp
  void draw_overlay(const Scene& s);
  // gl_renderer.cpp: the draw order of a frame.
  void pass_2d(const Scene& s, const Camera& cam, const Eigen::Matrix4d& vp);
  void pass_3d(const Scene& s, const Camera& cam, const Eigen::Matrix4d& vp);
};

}  // namespace ripsnav::render
