#include <cstring>
#include <stdexcept>
#include <string>

#include "render/gl_renderer_impl.hpp"

namespace ripsnav::render {

namespace gl_detail {

void Batch::init(std::size_t stride, std::initializer_list<Attr> attrs, bool instanced) {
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

void Batch::destroy() {
  if (vbo) glDeleteBuffers(1, &vbo);
  if (vao) glDeleteVertexArrays(1, &vao);
}

}  // namespace gl_detail

void GlRenderer::Impl::init() {
  if (def.width < 1 || def.height < 1 || def.width > 16384 || def.height > 16384) {
    throw std::invalid_argument("render size must be within 1..16384 pixels per side");
  }
  if (def.supersample < 1 || def.supersample > 4) {
    throw std::invalid_argument("supersample factor must be within 1..4");
  }
  iw = def.width * def.supersample;
  ih = def.height * def.supersample;
  create_context();
  create_framebuffer();
  create_programs();
  create_batches();
  create_atlas();
}

void GlRenderer::Impl::create_context() {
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
}

void GlRenderer::Impl::create_framebuffer() {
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
}

void GlRenderer::Impl::create_batches() {
  using gl_detail::Attr;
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
}

void GlRenderer::Impl::create_atlas() {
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

}  // namespace ripsnav::render
