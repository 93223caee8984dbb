#include "render/png_writer.hpp"

#include <png.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace ripsnav::render {
namespace {

// libpng reports errors by longjmp back to the setjmp in the calling function (no C++ exception
// crosses libpng's C frames); the message is kept in the error pointer's buffer.
struct PngError {
  char msg[256] = "";
};
void on_png_error(png_structp png, png_const_charp msg) {
  auto* e = static_cast<PngError*>(png_get_error_ptr(png));
  std::snprintf(e->msg, sizeof e->msg, "%s", msg);
  png_longjmp(png, 1);
}
void on_png_warning(png_structp, png_const_charp) {}

void append_bytes(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + n);
}
void flush_nothing(png_structp) {}

int filter_flags(PngFilter f) {
  switch (f) {
    case PngFilter::None:
      return PNG_FILTER_NONE;
    case PngFilter::Sub:
      return PNG_FILTER_SUB;
    case PngFilter::Up:
      return PNG_FILTER_UP;
    case PngFilter::Paeth:
      return PNG_FILTER_PAETH;
    case PngFilter::Adaptive:
      return PNG_ALL_FILTERS;
  }
  return PNG_FILTER_UP;
}

struct WriteGuard {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~WriteGuard() { png_destroy_write_struct(&png, &info); }
};

struct ReadSource {
  const std::vector<std::uint8_t>* bytes;
  std::size_t pos = 0;
};

void read_bytes(png_structp png, png_bytep data, png_size_t n) {
  auto* src = static_cast<ReadSource*>(png_get_io_ptr(png));
  if (src->pos + n > src->bytes->size()) png_error(png, "truncated PNG");
  std::memcpy(data, src->bytes->data() + src->pos, n);
  src->pos += n;
}

struct ReadGuard {
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~ReadGuard() { png_destroy_read_struct(&png, &info, nullptr); }
};

}  // namespace

std::vector<std::uint8_t> encode_png(const Image& img, const PngDef& def) {
  std::vector<std::uint8_t> out;
  encode_png(img, def, out);
  return out;
}

void encode_png(const Image& img, const PngDef& def, std::vector<std::uint8_t>& out) {
  if (img.width <= 0 || img.height <= 0 ||
      img.rgb.size() != std::size_t(img.width) * std::size_t(img.height) * 3) {
    throw std::invalid_argument("encode_png: image size does not match its pixel buffer");
  }
  out.clear();
  out.reserve(img.rgb.size() / 4);
  PngError err;
  WriteGuard g;
  g.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, on_png_error, on_png_warning);
  if (!g.png) throw std::runtime_error("libpng: cannot create write struct");
  g.info = png_create_info_struct(g.png);
  if (!g.info) throw std::runtime_error("libpng: cannot create info struct");
  if (setjmp(png_jmpbuf(g.png))) throw std::runtime_error(std::string("libpng: ") + err.msg);
  png_set_write_fn(g.png, &out, append_bytes, flush_nothing);
  png_set_compression_level(g.png,
                            def.zlib_level < 0 ? 0 : (def.zlib_level > 9 ? 9 : def.zlib_level));
  png_set_filter(g.png, PNG_FILTER_TYPE_BASE, filter_flags(def.filter));
  png_set_IHDR(g.png, g.info, png_uint_32(img.width), png_uint_32(img.height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE,
               PNG_FILTER_TYPE_BASE);
  png_write_info(g.png, g.info);
  const std::size_t stride = std::size_t(img.width) * 3;
  for (int y = 0; y < img.height; ++y) {
    png_write_row(g.png, const_cast<png_bytep>(img.rgb.data() + std::size_t(y) * stride));
  }
  png_write_end(g.png, nullptr);
}

void write_file(const std::string& path, const std::vector<std::uint8_t>& bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::runtime_error(path + ": cannot create file: " + std::strerror(errno));
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error(path + ": write failed");
}

Image decode_png(const std::vector<std::uint8_t>& bytes) {
  if (bytes.size() < 8 || png_sig_cmp(bytes.data(), 0, 8) != 0) {
    throw std::runtime_error("not a PNG file");
  }
  PngError err;
  ReadGuard g;
  g.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, on_png_error, on_png_warning);
  if (!g.png) throw std::runtime_error("libpng: cannot create read struct");
  g.info = png_create_info_struct(g.png);
  if (!g.info) throw std::runtime_error("libpng: cannot create info struct");
  ReadSource src{&bytes, 0};
  Image img;
  if (setjmp(png_jmpbuf(g.png))) throw std::runtime_error(std::string("libpng: ") + err.msg);
  png_set_read_fn(g.png, &src, read_bytes);
  png_read_info(g.png, g.info);
  const int depth = png_get_bit_depth(g.png, g.info);
  const int type = png_get_color_type(g.png, g.info);
  if (depth != 8 || (type != PNG_COLOR_TYPE_RGB && type != PNG_COLOR_TYPE_RGB_ALPHA)) {
    std::snprintf(err.msg, sizeof err.msg, "expected 8-bit RGB or RGBA");
    png_longjmp(g.png, 1);
  }
  if (type == PNG_COLOR_TYPE_RGB_ALPHA) png_set_strip_alpha(g.png);
  png_read_update_info(g.png, g.info);
  img = Image(int(png_get_image_width(g.png, g.info)), int(png_get_image_height(g.png, g.info)));
  const std::size_t stride = std::size_t(img.width) * 3;
  for (int y = 0; y < img.height; ++y) {
    png_read_row(g.png, img.rgb.data() + std::size_t(y) * stride, nullptr);
  }
  png_read_end(g.png, nullptr);
  return img;
}

Image read_png(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  try {
    return decode_png(bytes);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace ripsnav::render
