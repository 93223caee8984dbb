#include "render/gl_renderer.hpp"

// GL_GLEXT_PROTOTYPES (set by render/CMakeLists.txt): libOSMesa exports the GL 3.x/4.x entry
// points used here directly; nothing links libGL.
#include <GL/glcorearb.h>
#include <GL/osmesa.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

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

// ---------------------------------------------------------------------------------------------
// Shaders (GLSL 3.30 core; the context is 4.5 core).

constexpr const char* kFlatVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec4 a_color;
uniform mat4 u_vp;
out vec4 v_color;
void main() {
  gl_Position = u_vp * vec4(a_pos, 1.0);
  v_color = a_color;
})";
constexpr const char* kFlatFs = R"(#version 330 core
in vec4 v_color;
out vec4 o_color;
void main() { o_color = v_color; })";

// Screen-space quads of constant pixel width along world segments; used for lines and arrows.
// Arrow instances use 9 vertices (shaft quad + head triangle), lines the first 6.
constexpr const char* kLineVs = R"(#version 330 core
layout(location = 0) in vec3 a_from;
layout(location = 1) in vec3 a_to;
layout(location = 2) in vec4 a_color;
layout(location = 3) in vec2 a_size;  // width, head length (0: plain line), output pixels
uniform mat4 u_vp;
uniform vec2 u_viewport;
uniform float u_scale;
out vec4 v_color;
noperspective out float v_dist;
flat out float v_half;
void main() {
  vec4 ca = u_vp * vec4(a_from, 1.0), cb = u_vp * vec4(a_to, 1.0);
  vec2 half_vp = 0.5 * u_viewport;
  vec2 sa = ca.xy / ca.w * half_vp, sb = cb.xy / cb.w * half_vp;
  vec2 d = sb - sa;
  float len = length(d);
  vec2 dir = len > 1e-4 ? d / len : vec2(1.0, 0.0);
  vec2 n = vec2(-dir.y, dir.x);
  float hw = 0.5 * a_size.x * u_scale;
  float ext = hw + 1.0;
  float head = min(a_size.y * u_scale, len);
  float shaft_end = a_size.y > 0.0 ? (len - 0.8 * head) / max(len, 1e-4) : 1.0;
  int k = gl_VertexID % 9;
  float t, side;
  v_dist = 0.0;
  vec2 s;
  if (k < 6) {
    // two triangles: (0,-)(1,-)(1,+) (0,-)(1,+)(0,+)
    float tt = (k == 1 || k == 2 || k == 4) ? 1.0 : 0.0;
    side = (k == 2 || k == 4 || k == 5) ? 1.0 : -1.0;
    t = tt * shaft_end;
    s = mix(sa, sb, t) + n * side * ext;
    v_dist = side * ext;
  } else {
    float hwid = 0.45 * head;
    vec2 base = sb - dir * head;
    if (k == 6) { s = sb; t = 1.0; }
    else if (k == 7) { s = base + n * hwid; t = 1.0 - head / max(len, 1e-4); }
    else { s = base - n * hwid; t = 1.0 - head / max(len, 1e-4); }
    if (a_size.y <= 0.0) s = sa;  // degenerate: plain lines draw no head
  }
  vec4 c = mix(ca, cb, t);
  gl_Position = vec4(s / half_vp * c.w, c.z, c.w);
  v_color = a_color;
  v_half = hw;
})";
constexpr const char* kLineFs = R"(#version 330 core
in vec4 v_color;
noperspective in float v_dist;
flat in float v_half;
out vec4 o_color;
void main() {
  float cov = clamp(v_half + 0.5 - abs(v_dist), 0.0, 1.0);
  if (cov <= 0.0) discard;
  o_color = vec4(v_color.rgb, v_color.a * cov);
})";

// Screen-aligned disks, diamonds and rings with analytic edges. Radius from world units (times
// pixels per unit) or directly in pixels.
constexpr const char* kDiskVs = R"(#version 330 core
layout(location = 0) in vec3 a_center;
layout(location = 1) in vec4 a_radius;  // world radius, pixel radius, outline px, shape
layout(location = 2) in vec4 a_fill;
layout(location = 3) in vec4 a_outline;
uniform mat4 u_vp;
uniform vec2 u_viewport;
uniform float u_scale;
uniform float u_px_per_unit;
uniform float u_min_px;
out vec2 v_local;
flat out float v_r;
flat out float v_outline;
flat out int v_shape;
flat out vec4 v_fill;
flat out vec4 v_edge;
void main() {
  float r = a_radius.x > 0.0 ? max(a_radius.x * u_px_per_unit, u_min_px * u_scale)
                             : a_radius.y * u_scale;
  float ext = r + 1.5;
  int k = gl_VertexID % 6;
  vec2 corner = vec2((k == 1 || k == 2 || k == 4) ? 1.0 : -1.0,
                     (k == 2 || k == 4 || k == 5) ? 1.0 : -1.0);
  vec4 c = u_vp * vec4(a_center, 1.0);
  vec2 ndc = c.xy / c.w + corner * ext / (0.5 * u_viewport);
  gl_Position = vec4(ndc * c.w, c.z, c.w);
  v_local = corner * ext;
  v_r = r;
  v_outline = a_radius.z * u_scale;
  v_shape = int(a_radius.w + 0.5);
  v_fill = a_fill;
  v_edge = a_outline;
})";
constexpr const char* kDiskFs = R"(#version 330 core
in vec2 v_local;
flat in float v_r;
flat in float v_outline;
flat in int v_shape;  // 0 disk, 1 crossed disk, 2 diamond, 3 ring
flat in vec4 v_fill;
flat in vec4 v_edge;
out vec4 o_color;
void main() {
  float d = v_shape == 2 ? (abs(v_local.x) + abs(v_local.y) - v_r) * 0.70710678
                         : length(v_local) - v_r;
  float cov = clamp(0.5 - d, 0.0, 1.0);
  if (v_shape == 3) cov = min(cov, clamp(d + v_outline + 0.5, 0.0, 1.0));
  if (cov <= 0.0) discard;
  vec4 col = v_shape == 3 ? v_edge : v_fill;
  if (v_outline > 0.0 && v_shape != 3) col = mix(v_fill, v_edge, clamp(d + v_outline + 0.5, 0.0, 1.0));
  if (v_shape == 1) {
    float w = max(0.12 * v_r, 0.75);
    float dx = min(abs(v_local.x - v_local.y), abs(v_local.x + v_local.y)) * 0.70710678;
    float inside = clamp(0.62 * v_r - length(v_local) + 0.5, 0.0, 1.0);
    col = mix(col, v_edge, clamp(w + 0.5 - dx, 0.0, 1.0) * inside);
  }
  o_color = vec4(col.rgb, col.a * cov);
})";

// Sphere impostors: a camera-facing quad through the centre; the fragment shader intersects the
// view ray with the sphere, shades it and writes its true depth.
constexpr const char* kSphereVs = R"(#version 330 core
layout(location = 0) in vec3 a_center;
layout(location = 1) in float a_radius;
layout(location = 2) in vec4 a_color;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform bool u_ortho;
uniform float u_min_radius;
out vec3 v_pos;
flat out vec3 v_center;
flat out float v_r;
flat out vec4 v_color;
void main() {
  vec3 cv = (u_view * vec4(a_center, 1.0)).xyz;
  float r = max(a_radius, u_min_radius);
  vec3 fwd = u_ortho ? vec3(0.0, 0.0, -1.0) : normalize(cv);
  vec3 up0 = abs(fwd.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
  vec3 right = normalize(cross(fwd, up0));
  vec3 up = cross(right, fwd);
  int k = gl_VertexID % 6;
  vec2 corner = vec2((k == 1 || k == 2 || k == 4) ? 1.0 : -1.0,
                     (k == 2 || k == 4 || k == 5) ? 1.0 : -1.0);
  float grow = u_ortho ? 1.05 : 1.6;
  vec3 p = cv + (right * corner.x + up * corner.y) * r * grow;
  if (u_ortho) p.z = cv.z + r;  // in front of the sphere, so that no part of it is depth-clipped
  gl_Position = u_proj * vec4(p, 1.0);
  v_pos = p;
  v_center = cv;
  v_r = r;
  v_color = a_color;
})";
constexpr const char* kSphereFs = R"(#version 330 core
in vec3 v_pos;
flat in vec3 v_center;
flat in float v_r;
flat in vec4 v_color;
uniform mat4 u_proj;
uniform bool u_ortho;
out vec4 o_color;
void main() {
  vec3 ro = u_ortho ? vec3(v_pos.xy, v_center.z + 2.0 * v_r) : vec3(0.0);
  vec3 rd = u_ortho ? vec3(0.0, 0.0, -1.0) : normalize(v_pos);
  vec3 oc = ro - v_center;
  float b = dot(oc, rd);
  float h = b * b - (dot(oc, oc) - v_r * v_r);
  if (h < 0.0) discard;
  vec3 hit = ro + (-b - sqrt(h)) * rd;
  vec3 n = (hit - v_center) / v_r;
  vec3 l = normalize(vec3(0.35, 0.55, 0.75));
  float diff = max(dot(n, l), 0.0);
  float spec = pow(max(dot(reflect(-l, n), -rd), 0.0), 40.0);
  vec3 col = v_color.rgb * (0.38 + 0.62 * diff) + vec3(0.22 * spec);
  vec4 clip = u_proj * vec4(hit, 1.0);
  gl_FragDepth = clamp(clip.z / clip.w * 0.5 + 0.5, 0.0, 1.0);
  o_color = vec4(min(col, vec3(1.0)), v_color.a);
})";

// Obstacle meshes: flat normals, lit from both sides (open surfaces are common).
constexpr const char* kMeshVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_view;
uniform mat4 u_proj;
out vec3 v_pos;
out vec3 v_normal;
void main() {
  vec4 pv = u_view * vec4(a_pos, 1.0);
  v_pos = pv.xyz;
  v_normal = mat3(u_view) * a_normal;
  gl_Position = u_proj * pv;
})";
constexpr const char* kMeshFs = R"(#version 330 core
in vec3 v_pos;
in vec3 v_normal;
uniform vec4 u_color;
uniform bool u_ortho;
out vec4 o_color;
void main() {
  vec3 n = normalize(v_normal);
  vec3 to_eye = u_ortho ? vec3(0.0, 0.0, 1.0) : -v_pos;
  if (dot(n, to_eye) < 0.0) n = -n;
  vec3 l = normalize(vec3(0.35, 0.55, 0.75));
  float diff = max(dot(n, l), 0.0);
  float head = max(dot(n, normalize(to_eye)), 0.0);
  o_color = vec4(u_color.rgb * (0.30 + 0.45 * diff + 0.25 * head), u_color.a);
})";

constexpr const char* kTextVs = R"(#version 330 core
layout(location = 0) in vec2 a_pos;  // pixels, y down
layout(location = 1) in vec2 a_uv;
layout(location = 2) in vec4 a_color;
uniform vec2 u_viewport;
out vec2 v_uv;
out vec4 v_color;
void main() {
  gl_Position = vec4(a_pos.x / u_viewport.x * 2.0 - 1.0, 1.0 - a_pos.y / u_viewport.y * 2.0, 0.0, 1.0);
  v_uv = a_uv;
  v_color = a_color;
})";
constexpr const char* kTextFs = R"(#version 330 core
in vec2 v_uv;
in vec4 v_color;
uniform sampler2D u_atlas;
out vec4 o_color;
void main() {
  float cov = texture(u_atlas, v_uv).r;
  if (cov <= 0.0) discard;
  o_color = vec4(v_color.rgb, v_color.a * cov);
})";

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

void copy3(float* dst, const P3& p) {
  dst[0] = p[0];
  dst[1] = p[1];
  dst[2] = p[2];
}

GLuint compile(GLenum type, const char* src) {
  const GLuint sh = glCreateShader(type);
  glShaderSource(sh, 1, &src, nullptr);
  glCompileShader(sh);
  GLint ok = 0;
  glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetShaderInfoLog(sh, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("GL shader compile failed: ") + log);
  }
  return sh;
}

GLuint link(const char* vs, const char* fs) {
  const GLuint p = glCreateProgram();
  const GLuint v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs);
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("GL program link failed: ") + log);
  }
  return p;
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
  void init(std::size_t stride, std::initializer_list<Attr> attrs, bool instanced) {
    glGenVertexArrays(1, &vao);
    glGenBuffers(1, &vbo);
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    GLuint loc = 0;
    for (const Attr& a : attrs) {
      glVertexAttribPointer(loc, a.size, a.type, a.type == GL_UNSIGNED_BYTE ? GL_TRUE : GL_FALSE,
                            GLsizei(stride), reinterpret_cast<const void*>(a.offset));
      glEnableVertexAttribArray(loc);
      if (instanced) glVertexAttribDivisor(loc, 1);
      ++loc;
    }
    glBindVertexArray(0);
  }
  template <class T>
  void upload(const std::vector<T>& data) {
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(data.size() * sizeof(T)), data.data(), GL_STREAM_DRAW);
  }
  void destroy() {
    if (vbo) glDeleteBuffers(1, &vbo);
    if (vao) glDeleteVertexArrays(1, &vao);
  }
};

void set_mat(GLuint prog, const char* name, const Eigen::Matrix4d& m) {
  const Eigen::Matrix4f f = m.cast<float>();
  glUniformMatrix4fv(glGetUniformLocation(prog, name), 1, GL_FALSE, f.data());  // column-major
}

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

struct GlRenderer::Impl {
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
  std::vector<MeshVert> mesh_v;
  std::vector<TextVert> text_v;
  std::vector<GlyphQuad> quads;

  void init();
  void destroy();
  void draw_rings(const Scene& s, const Eigen::Matrix4d& vp);
  void draw_mesh(const Scene& s, const Camera& cam);
  void draw_triangles(const std::vector<Triangle>& tris, const Eigen::Matrix4d& vp);
  void draw_lines(const std::vector<Line>& lines, const std::vector<Arrow>& arrows,
                  const Eigen::Matrix4d& vp);
  void draw_disks(const Eigen::Matrix4d& vp, double px_per_unit);
  void draw_spheres(const Camera& cam);
  void draw_overlay(const Scene& s);
  void fill_disks_2d(const Scene& s);
  void fill_markers(const Scene& s);
  void resolve(Image& img);
};

void GlRenderer::Impl::init() {
  if (def.width < 1 || def.height < 1 || def.width > 16384 || def.height > 16384) {
    throw std::invalid_argument("render size must be within 1..16384 pixels per side");
  }
  if (def.supersample < 1 || def.supersample > 4) {
    throw std::invalid_argument("supersample factor must be within 1..4");
  }
  iw = def.width * def.supersample;
  ih = def.height * def.supersample;
  const int attribs[] = {OSMESA_FORMAT,
                         OSMESA_RGBA,
                         OSMESA_DEPTH_BITS,
                         0,
                         OSMESA_STENCIL_BITS,
                         0,
                         OSMESA_PROFILE,
                         OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION,
                         4,
                         OSMESA_CONTEXT_MINOR_VERSION,
                         5,
                         0};
  ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx) {
    throw std::runtime_error(
        "OSMesa: cannot create an OpenGL 4.5 core context (Debian package libosmesa6)");
  }
  dummy.assign(16 * 16 * 4, 0);
  if (!OSMesaMakeCurrent(ctx, dummy.data(), GL_UNSIGNED_BYTE, 16, 16)) {
    throw std::runtime_error("OSMesa: cannot make the context current");
  }
  GLint max_rb = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_rb);
  if (iw > max_rb || ih > max_rb) {
    throw std::invalid_argument("render size times supersampling exceeds the GL limit of " +
                                std::to_string(max_rb) + " pixels");
  }

  glGenFramebuffers(1, &fbo);
  glGenRenderbuffers(1, &color_rb);
  glGenRenderbuffers(1, &depth_rb);
  glBindRenderbuffer(GL_RENDERBUFFER, color_rb);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, iw, ih);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_rb);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, iw, ih);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw std::runtime_error("GL: incomplete framebuffer");
  }

  p_flat = link(kFlatVs, kFlatFs);
  p_line = link(kLineVs, kLineFs);
  p_disk = link(kDiskVs, kDiskFs);
  p_sphere = link(kSphereVs, kSphereFs);
  p_mesh = link(kMeshVs, kMeshFs);
  p_text = link(kTextVs, kTextFs);

  flat.init(sizeof(FlatVert),
            {{3, GL_FLOAT, offsetof(FlatVert, p)}, {4, GL_UNSIGNED_BYTE, offsetof(FlatVert, c)}},
            false);
  line.init(sizeof(LineInst),
            {{3, GL_FLOAT, offsetof(LineInst, a)},
             {3, GL_FLOAT, offsetof(LineInst, b)},
             {4, GL_UNSIGNED_BYTE, offsetof(LineInst, c)},
             {2, GL_FLOAT, offsetof(LineInst, size)}},
            true);
  disk.init(sizeof(DiskInst),
            {{3, GL_FLOAT, offsetof(DiskInst, c)},
             {4, GL_FLOAT, offsetof(DiskInst, radius)},
             {4, GL_UNSIGNED_BYTE, offsetof(DiskInst, fill)},
             {4, GL_UNSIGNED_BYTE, offsetof(DiskInst, edge)}},
            true);
  sphere.init(sizeof(SphereInst),
              {{3, GL_FLOAT, offsetof(SphereInst, c)},
               {1, GL_FLOAT, offsetof(SphereInst, r)},
               {4, GL_UNSIGNED_BYTE, offsetof(SphereInst, color)}},
              true);
  mesh.init(sizeof(MeshVert),
            {{3, GL_FLOAT, offsetof(MeshVert, p)}, {3, GL_FLOAT, offsetof(MeshVert, n)}}, false);
  text.init(sizeof(TextVert),
            {{2, GL_FLOAT, offsetof(TextVert, p)},
             {2, GL_FLOAT, offsetof(TextVert, uv)},
             {4, GL_UNSIGNED_BYTE, offsetof(TextVert, c)}},
            false);

  atlas = std::make_unique<GlyphAtlas>(def.font_path, def.font_px * def.supersample);
  glGenTextures(1, &atlas_tex);
  glBindTexture(GL_TEXTURE_2D, atlas_tex);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, atlas->width(), atlas->height(), 0, GL_RED,
               GL_UNSIGNED_BYTE, atlas->pixels().data());
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  if (glGetError() != GL_NO_ERROR) throw std::runtime_error("GL: error while initialising");
}

void GlRenderer::Impl::destroy() {
  if (!ctx) return;
  OSMesaMakeCurrent(ctx, dummy.data(), GL_UNSIGNED_BYTE, 16, 16);
  for (Batch* b : {&flat, &line, &disk, &sphere, &mesh, &text}) b->destroy();
  for (GLuint p : {p_flat, p_line, p_disk, p_sphere, p_mesh, p_text}) {
    if (p) glDeleteProgram(p);
  }
  if (atlas_tex) glDeleteTextures(1, &atlas_tex);
  if (fbo) glDeleteFramebuffers(1, &fbo);
  if (color_rb) glDeleteRenderbuffers(1, &color_rb);
  if (depth_rb) glDeleteRenderbuffers(1, &depth_rb);
  OSMesaDestroyContext(ctx);
  ctx = nullptr;
}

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

void GlRenderer::Impl::draw_mesh(const Scene& s, const Camera& cam) {
  if (s.obstacle_triangles.empty()) return;
  mesh_v.clear();
  for (const Triangle& t : s.obstacle_triangles) {
    const Eigen::Vector3f a(t.v[0][0], t.v[0][1], t.v[0][2]);
    const Eigen::Vector3f b(t.v[1][0], t.v[1][1], t.v[1][2]);
    const Eigen::Vector3f c(t.v[2][0], t.v[2][1], t.v[2][2]);
    Eigen::Vector3f n = (b - a).cross(c - a);
    const float len = n.norm();
    n = len > 0 ? Eigen::Vector3f(n / len) : Eigen::Vector3f(0, 0, 1);
    for (const P3& p : t.v) mesh_v.push_back({{p[0], p[1], p[2]}, {n[0], n[1], n[2]}});
  }
  glUseProgram(p_mesh);
  set_mat(p_mesh, "u_view", cam.view);
  set_mat(p_mesh, "u_proj", cam.proj);
  glUniform1i(glGetUniformLocation(p_mesh, "u_ortho"), cam.perspective ? 0 : 1);
  const Color& c = s.obstacle_fill;
  glUniform4f(glGetUniformLocation(p_mesh, "u_color"), c.r / 255.0f, c.g / 255.0f, c.b / 255.0f,
              c.a / 255.0f);
  glBindVertexArray(mesh.vao);
  mesh.upload(mesh_v);
  glDrawArrays(GL_TRIANGLES, 0, GLsizei(mesh_v.size()));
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
  set_mat(p_flat, "u_vp", pixel_matrix(iw, ih));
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

// Reads the framebuffer, box-filters k x k blocks and flips to top-down RGB.
void GlRenderer::Impl::resolve(Image& img) {
  const int k = def.supersample, w = def.width, h = def.height;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  img.width = w;
  img.height = h;
  img.rgb.resize(std::size_t(w) * std::size_t(h) * 3);
  if (k == 1) {
    // RGB straight from GL, rows flipped.
    readback.resize(std::size_t(iw) * std::size_t(ih) * 3);
    glReadPixels(0, 0, iw, ih, GL_RGB, GL_UNSIGNED_BYTE, readback.data());
    const GLenum err = glGetError();
    if (err != GL_NO_ERROR) throw std::runtime_error("GL error " + std::to_string(err));
    const std::size_t stride = std::size_t(w) * 3;
    for (int y = 0; y < h; ++y) {
      std::memcpy(img.rgb.data() + std::size_t(y) * stride,
                  readback.data() + std::size_t(h - 1 - y) * stride, stride);
    }
    return;
  }
  readback.resize(std::size_t(iw) * std::size_t(ih) * 4);
  glReadPixels(0, 0, iw, ih, GL_RGBA, GL_UNSIGNED_BYTE, readback.data());
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) throw std::runtime_error("GL error " + std::to_string(err));

  const unsigned kk = unsigned(k * k);
  for (int y = 0; y < h; ++y) {
    std::uint8_t* out = img.rgb.data() + std::size_t(y) * std::size_t(w) * 3;
    const int src_y0 = (h - 1 - y) * k;  // GL rows are bottom-up
    for (int x = 0; x < w; ++x) {
      unsigned sum[3] = {0, 0, 0};
      for (int dy = 0; dy < k; ++dy) {
        const unsigned char* row =
            readback.data() + (std::size_t(src_y0 + dy) * std::size_t(iw) + std::size_t(x * k)) * 4;
        for (int dx = 0; dx < k; ++dx) {
          sum[0] += row[dx * 4];
          sum[1] += row[dx * 4 + 1];
          sum[2] += row[dx * 4 + 2];
        }
      }
      for (int c = 0; c < 3; ++c) out[x * 3 + c] = std::uint8_t((sum[c] + kk / 2) / kk);
    }
  }
}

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
    // Painter's order, no depth.
    glDisable(GL_DEPTH_TEST);
    m.draw_rings(s, vp);
    for (const Region& r : s.regions) {
      DiskInst d{};
      copy3(d.c, r.c);
      d.radius[0] = std::max(r.radius, 1e-30f);
      d.radius[2] = 1.5f;
      d.fill = r.fill;
      d.edge = r.edge;
      m.disk_v.push_back(d);
    }
    m.draw_disks(vp, cam.px_per_unit);
    m.draw_triangles(s.triangles, vp);
    m.draw_lines(s.lines, s.arrows, vp);
    m.disk_v.clear();
    m.fill_disks_2d(s);
    m.fill_markers(s);
    m.draw_disks(vp, cam.px_per_unit);
  } else {
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    // Opaque first, with depth writes.
    m.draw_rings(s, vp);
    m.draw_mesh(s, cam);
    for (const Ball& b : s.balls) {
      m.sphere_v.push_back({{b.c[0], b.c[1], b.c[2]}, b.radius, b.fill});
    }
    m.draw_spheres(cam);
    // Translucent and thin things test depth but do not write it.
    glDepthMask(GL_FALSE);
    m.draw_lines(s.lines, s.arrows, vp);
    m.sphere_v.clear();
    for (const Region& r : s.regions) {
      m.sphere_v.push_back({{r.c[0], r.c[1], r.c[2]}, r.radius, r.fill});
    }
    m.draw_spheres(cam);
    m.draw_triangles(s.triangles, vp);
    glDisable(GL_DEPTH_TEST);
    m.fill_markers(s);
    m.draw_disks(vp, cam.px_per_unit);
    glDepthMask(GL_TRUE);
  }
  glDisable(GL_DEPTH_TEST);
  m.draw_overlay(s);
  m.resolve(out);
}

}  // namespace ripsnav::render
