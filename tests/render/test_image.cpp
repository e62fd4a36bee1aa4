// Image: PNG round trip through libpng, the size limits, colour parsing.
#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "render_test_support.hpp"
#include "throwmap/error.hpp"
#include "throwmap/render/color.hpp"
#include "throwmap/render/image.hpp"

namespace throwmap::render {
namespace {

using test::field_of;

Image random_image(int w, int h, bool opaque, unsigned seed) {
  Image img;
  img.width = w;
  img.height = h;
  img.rgba.resize(static_cast<std::size_t>(w) * h * 4);
  std::mt19937 rng(seed);
  for (std::size_t i = 0; i < img.rgba.size(); ++i)
    img.rgba[i] = (opaque && i % 4 == 3) ? 255 : static_cast<std::uint8_t>(rng() & 0xff);
  return img;
}

TEST(Png, RoundTripRgbKeepsEveryPixel) {
  const Image img = random_image(37, 23, true, 1);
  const std::string png = encode_png(img);
  ASSERT_GE(png.size(), 8u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const Image back = decode_png(png);
  EXPECT_EQ(back.width, 37);
  EXPECT_EQ(back.height, 23);
  EXPECT_EQ(back.rgba, img.rgba);
}

TEST(Png, RoundTripWithAlpha) {
  const Image img = random_image(16, 9, false, 2);
  PngOptions o;
  o.alpha = true;
  o.compression_level = 9;
  EXPECT_EQ(decode_png(encode_png(img, o)).rgba, img.rgba);
}

TEST(Png, DecodeRejectsGarbageAndTruncation) {
  EXPECT_EQ(field_of([] { decode_png("not a png at all"); }), "png");
  const std::string png = encode_png(random_image(20, 20, true, 3));
  EXPECT_EQ(field_of([&] { decode_png(png.substr(0, png.size() / 2)); }), "png");
}

TEST(ImageSize, LimitsNameTheField) {
  EXPECT_NO_THROW(validate_image_size(1, 1));
  EXPECT_NO_THROW(validate_image_size(1280, 720));
  EXPECT_NO_THROW(validate_image_size(kMaxImageSide, 2304));
  EXPECT_EQ(field_of([] { validate_image_size(0, 10); }), "width");
  EXPECT_EQ(field_of([] { validate_image_size(-5, 10); }), "width");
  EXPECT_EQ(field_of([] { validate_image_size(kMaxImageSide + 1, 10); }), "width");
  EXPECT_EQ(field_of([] { validate_image_size(10, 0); }), "height");
  EXPECT_EQ(field_of([] { validate_image_size(10, kMaxImageSide + 1); }), "height");
  // Each side within the cap, the pixel count over it.
  EXPECT_EQ(field_of([] { validate_image_size(kMaxImageSide, kMaxImageSide); }), "height");
}

TEST(Image, ConcatHorizontalPlacesThePanels) {
  Image a = random_image(3, 2, true, 4), b = random_image(5, 2, true, 5);
  const Image c = concat_horizontal(a, b);
  EXPECT_EQ(c.width, 8);
  EXPECT_EQ(c.pixel(2, 1), a.pixel(2, 1));
  EXPECT_EQ(c.pixel(3, 0), b.pixel(0, 0));
  EXPECT_EQ(c.pixel(7, 1), b.pixel(4, 1));
}

TEST(Color, ParsesHexAndTriples) {
  EXPECT_EQ(parse_color("#ff8000", "c"), (Rgba{255, 128, 0, 255}));
  EXPECT_EQ(parse_color("#01020304", "c"), (Rgba{1, 2, 3, 4}));
  EXPECT_EQ(parse_color("10,20,30", "c"), (Rgba{10, 20, 30, 255}));
  EXPECT_EQ(field_of([] { parse_color("300,0,0", "color"); }), "color");
  EXPECT_EQ(field_of([] { parse_color("#12345", "color"); }), "color");
  EXPECT_EQ(viridis(0.0), (Rgba{68, 1, 84, 255}));
  EXPECT_EQ(viridis(1.0), (Rgba{253, 231, 37, 255}));
}

}  // namespace
}  // namespace throwmap::render
