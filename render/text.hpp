// Text for the frame overlay: FreeType rasterises the printable ASCII glyphs of one font at one
// pixel size into a single-channel atlas once; layout() turns a string into textured quads.
// Other characters are drawn as '?'.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace ripsnav::render {

inline constexpr const char* kDefaultFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

struct GlyphQuad {
  float x0, y0, x1, y1;  // pixels, y down, relative to the layout origin (top left of the line)
  float u0, v0, u1, v1;  // atlas texture coordinates
};

class GlyphAtlas {
 public:
  // Throws std::runtime_error naming the font file (and its Debian package) if it cannot load.
  GlyphAtlas(const std::string& font_path, int pixel_size);

  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<std::uint8_t>& pixels() const { return pixels_; }  // coverage, rows top down
  int line_height() const { return line_height_; }

  // Quads for one line of text; returns the advance width in pixels.
  float layout(std::string_view text, std::vector<GlyphQuad>& out) const;

 private:
  struct Glyph {
    int x = 0, y = 0, w = 0, h = 0;  // in the atlas
    int left = 0, top = 0;           // bearing
    float advance = 0;
  };
  static constexpr int kFirst = 32, kLast = 126;
  std::array<Glyph, kLast - kFirst + 1> glyphs_{};
  int width_ = 0, height_ = 0;
  int ascender_ = 0, line_height_ = 0;
  std::vector<std::uint8_t> pixels_;
};

}  // namespace ripsnav::render
