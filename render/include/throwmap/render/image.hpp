// A rendered image (RGBA8, rows top to bottom), its size limits and PNG coding (libpng).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "throwmap/render/color.hpp"

namespace throwmap::render {

// Caps on what a caller may ask for: a 4096 x 4096 framebuffer is 64 MiB of RGBA,
// the pixel cap keeps one request well below that.
inline constexpr int kMaxImageSide = 4096;
inline constexpr std::size_t kMaxImagePixels = 4096u * 2304u;

// InputError("width" / "height", ...) unless 1 <= side <= kMaxImageSide and the pixel
// count stays within kMaxImagePixels (reported on "height").
void validate_image_size(int width, int height);

struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  // width * height * 4, row 0 at the top

  Rgba pixel(int x, int y) const;
  void set_pixel(int x, int y, Rgba c);
};

// Panels side by side (heights must match: TM_ASSERT).
Image concat_horizontal(const Image& left, const Image& right);

struct PngOptions {
  bool alpha = false;         // RGB is a quarter smaller and the renders are opaque
  int compression_level = 3;  // zlib 0..9: 3 is about twice as fast as 6 for ~5% more bytes
};
std::string encode_png(const Image& image, const PngOptions& options = {});
// InputError("png", ...) for data that is not a PNG; any PNG comes back as RGBA8.
Image decode_png(const std::string& bytes);

}  // namespace throwmap::render
