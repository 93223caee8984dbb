#include <stdexcept>
#include <string>

#include "render/gl_renderer_impl.hpp"

namespace ripsnav::render {
namespace {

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

}  // namespace

void GlRenderer::Impl::create_programs() {
  p_flat = link(kFlatVs, kFlatFs);
  p_line = link(kLineVs, kLineFs);
  p_disk = link(kDiskVs, kDiskFs);
  p_sphere = link(kSphereVs, kSphereFs);
  p_mesh = link(kMeshVs, kMeshFs);
  p_text = link(kTextVs, kTextFs);
}

}  // namespace ripsnav::render
