#include "render/png_writer.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace ripsnav::render {
namespace {

Image pattern(int w, int h) {
  Image img(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = img.rgb.data() + (std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3;
      p[0] = std::uint8_t(x * 7 + y);
      p[1] = std::uint8_t(y * 3);
      p[2] = std::uint8_t((x / 8 + y / 8) % 2 ? 250 : 10);
    }
  }
  return img;
}

TEST(PngWriter, RoundTripsAtEveryLevelAndFilter) {
  const Image img = pattern(37, 23);  // odd sizes, rows not 4-byte aligned
  for (int level : {0, 1, 2, 6, 9}) {
    for (PngFilter f :
         {PngFilter::None, PngFilter::Sub, PngFilter::Up, PngFilter::Paeth, PngFilter::Adaptive}) {
      const Image back = decode_png(encode_png(img, {level, f}));
      EXPECT_EQ(back.width, 37);
      EXPECT_EQ(back.height, 23);
      EXPECT_EQ(back.rgb, img.rgb) << level << " " << int(f);
    }
  }
}

TEST(PngWriter, BytesAreDeterministicAndStartWithTheSignature) {
  const Image img = pattern(64, 48);
  const auto a = encode_png(img), b = encode_png(img);
  EXPECT_EQ(a, b);
  ASSERT_GT(a.size(), 24u);
  const std::uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  EXPECT_TRUE(std::equal(sig, sig + 8, a.begin()));
  // IHDR: width and height big-endian at bytes 16..23.
  EXPECT_EQ(a[19], 64);
  EXPECT_EQ(a[23], 48);
}

TEST(PngWriter, HigherLevelsCompressFlatImagesBetter) {
  Image img(256, 256);
  std::fill(img.rgb.begin(), img.rgb.end(), std::uint8_t(200));
  EXPECT_LT(encode_png(img, {9, PngFilter::Up}).size(), encode_png(img, {0, PngFilter::Up}).size());
}

TEST(PngWriter, RejectsBadInput) {
  Image img(4, 4);
  img.rgb.pop_back();
  EXPECT_THROW(encode_png(img), std::invalid_argument);
  EXPECT_THROW(decode_png({1, 2, 3}), std::runtime_error);
  auto bytes = encode_png(pattern(8, 8));
  bytes.resize(bytes.size() / 2);
  EXPECT_THROW(decode_png(bytes), std::runtime_error);
}

}  // namespace
}  // namespace ripsnav::render
