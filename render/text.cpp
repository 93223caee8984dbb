#include "render/text.hpp"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ripsnav::render {
namespace {

struct FtLibrary {
  FT_Library lib = nullptr;
  FT_Face face = nullptr;
  ~FtLibrary() {
    if (face) FT_Done_Face(face);
    if (lib) FT_Done_FreeType(lib);
  }
};

}  // namespace

GlyphAtlas::GlyphAtlas(const std::string& font_path, int pixel_size) {
  FtLibrary ft;
  if (FT_Init_FreeType(&ft.lib) != 0) throw std::runtime_error("FreeType: cannot initialise");
  if (FT_New_Face(ft.lib, font_path.c_str(), 0, &ft.face) != 0) {
    throw std::runtime_error(font_path +
                             ": cannot load font (install the Debian package fonts-dejavu-core)");
  }
  FT_Set_Pixel_Sizes(ft.face, 0, FT_UInt(std::max(pixel_size, 4)));
  ascender_ = int(ft.face->size->metrics.ascender >> 6);
  line_height_ = int(ft.face->size->metrics.height >> 6);

  // Shelf packing into a fixed-width atlas: two passes, the first only measures.
  constexpr int kPad = 1;
  width_ = 16 * (pixel_size + 2 * kPad) + 2;
  std::vector<std::vector<std::uint8_t>> bitmaps(glyphs_.size());
  int x = kPad, y = kPad, shelf = 0;
  for (int c = kFirst; c <= kLast; ++c) {
    if (FT_Load_Char(ft.face, FT_ULong(c), FT_LOAD_RENDER) != 0) continue;
    const FT_GlyphSlot g = ft.face->glyph;
    Glyph& gl = glyphs_[c - kFirst];
    gl.w = int(g->bitmap.width);
    gl.h = int(g->bitmap.rows);
    gl.left = g->bitmap_left;
    gl.top = g->bitmap_top;
    gl.advance = float(g->advance.x) / 64.0f;
    if (x + gl.w + kPad > width_) {
      x = kPad;
      y += shelf + kPad;
      shelf = 0;
    }
    gl.x = x;
    gl.y = y;
    x += gl.w + kPad;
    shelf = std::max(shelf, gl.h);
    auto& bm = bitmaps[c - kFirst];
    bm.resize(std::size_t(gl.w) * std::size_t(gl.h));
    for (int r = 0; r < gl.h; ++r) {
      const unsigned char* row = g->bitmap.buffer + std::ptrdiff_t(r) * g->bitmap.pitch;
      std::copy(row, row + gl.w, bm.begin() + std::ptrdiff_t(r) * gl.w);
    }
  }
  height_ = y + shelf + kPad;
  pixels_.assign(std::size_t(width_) * std::size_t(height_), 0);
  for (std::size_t i = 0; i < glyphs_.size(); ++i) {
    const Glyph& gl = glyphs_[i];
    for (int r = 0; r < gl.h; ++r) {
      std::copy(bitmaps[i].begin() + std::ptrdiff_t(r) * gl.w,
                bitmaps[i].begin() + std::ptrdiff_t(r + 1) * gl.w,
                pixels_.begin() + std::ptrdiff_t(gl.y + r) * width_ + gl.x);
    }
  }
}

float GlyphAtlas::layout(std::string_view text, std::vector<GlyphQuad>& out) const {
  float pen = 0;
  const float iw = 1.0f / float(width_), ih = 1.0f / float(height_);
  for (const char ch : text) {
    int c = static_cast<unsigned char>(ch);
    if (c < kFirst || c > kLast) c = '?';
    const Glyph& g = glyphs_[c - kFirst];
    if (g.w > 0 && g.h > 0) {
      const float x0 = std::floor(pen + 0.5f) + float(g.left), y0 = float(ascender_ - g.top);
      out.push_back({x0, y0, x0 + float(g.w), y0 + float(g.h), float(g.x) * iw, float(g.y) * ih,
                     float(g.x + g.w) * iw, float(g.y + g.h) * ih});
    }
    pen += g.advance;
  }
  return pen;
}

}  // namespace ripsnav::render
