// PNG encoding of rendered frames (8-bit RGB, libpng). Encoding, not drawing, dominates the time
// per frame, so the defaults favour speed: zlib level 2 and no row filter (measured on rendered
// frames: both faster and smaller than Sub/Up/Paeth/adaptive at levels 1-3). The bytes depend
// only on the image and the options (no timestamps, no text chunks), so equal frames give equal
// files.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "render/image.hpp"

namespace ripsnav::render {

enum class PngFilter : std::uint8_t { None, Sub, Up, Paeth, Adaptive };

struct PngDef {
  int zlib_level = 2;                  // 0..9
  PngFilter filter = PngFilter::None;  // fastest and, on rendered frames, smallest
};

std::vector<std::uint8_t> encode_png(const Image& img, const PngDef& def = {});
// Same, into `out` (cleared first; its capacity is reused).
void encode_png(const Image& img, const PngDef& def, std::vector<std::uint8_t>& out);

// Writes the bytes to `path`; throws std::runtime_error naming the path on failure.
void write_file(const std::string& path, const std::vector<std::uint8_t>& bytes);

// Decodes an 8-bit RGB or RGBA PNG (alpha dropped); throws std::runtime_error otherwise.
// Used by the tests and to check output.
Image decode_png(const std::vector<std::uint8_t>& bytes);
Image read_png(const std::string& path);

}  // namespace ripsnav::render
