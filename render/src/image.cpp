#include "throwmap/render/image.hpp"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <cstring>

#include "throwmap/error.hpp"

namespace throwmap::render {

void validate_image_size(int width, int height) {
  const std::string cap = std::to_string(kMaxImageSide);
  if (width < 1 || width > kMaxImageSide) throw InputError("width", "must be 1.." + cap + " pixels");
  if (height < 1 || height > kMaxImageSide) throw InputError("height", "must be 1.." + cap + " pixels");
  if (static_cast<std::size_t>(width) * static_cast<std::size_t>(height) > kMaxImagePixels)
    throw InputError("height", "width x height must not exceed " + std::to_string(kMaxImagePixels) + " pixels");
}

Rgba Image::pixel(int x, int y) const {
  TM_ASSERT(x >= 0 && y >= 0 && x < width && y < height);
  const std::uint8_t* p = rgba.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + x) * 4;
  return {p[0], p[1], p[2], p[3]};
}

void Image::set_pixel(int x, int y, Rgba c) {
  TM_ASSERT(x >= 0 && y >= 0 && x < width && y < height);
  std::uint8_t* p = rgba.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + x) * 4;
  p[0] = c.r, p[1] = c.g, p[2] = c.b, p[3] = c.a;
}

Image concat_horizontal(const Image& left, const Image& right) {
  TM_ASSERT(left.height == right.height);
  Image out;
  out.width = left.width + right.width;
  out.height = left.height;
  out.rgba.resize(static_cast<std::size_t>(out.width) * out.height * 4);
  const std::size_t lrow = static_cast<std::size_t>(left.width) * 4, rrow = static_cast<std::size_t>(right.width) * 4;
  for (int y = 0; y < out.height; ++y) {
    std::uint8_t* dst = out.rgba.data() + static_cast<std::size_t>(y) * (lrow + rrow);
    std::memcpy(dst, left.rgba.data() + y * lrow, lrow);
    std::memcpy(dst + lrow, right.rgba.data() + y * rrow, rrow);
  }
  return out;
}

namespace {

void png_append(png_structp png, png_bytep data, png_size_t n) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), n);
}

struct ReadCursor {
  const std::string* bytes;
  std::size_t pos;
};

void png_read_from(png_structp png, png_bytep out, png_size_t n) {
  auto* c = static_cast<ReadCursor*>(png_get_io_ptr(png));
  if (c->pos + n > c->bytes->size()) png_error(png, "truncated PNG data");
  std::memcpy(out, c->bytes->data() + c->pos, n);
  c->pos += n;
}

// libpng reports errors by longjmp (the error function must not return); C++ exceptions
// must not cross its C frames, so the message is kept and thrown after the jump.
struct PngErrorSink {
  char message[256] = {};
};

[[noreturn]] void png_fail(png_structp png, png_const_charp msg) {
  auto* sink = static_cast<PngErrorSink*>(png_get_error_ptr(png));
  std::snprintf(sink->message, sizeof sink->message, "%s", msg);
  png_longjmp(png, 1);
}
void png_warn(png_structp, png_const_charp) {}

}  // namespace

std::string encode_png(const Image& image, const PngOptions& options) {
  TM_ASSERT(image.width > 0 && image.height > 0 &&
            image.rgba.size() == static_cast<std::size_t>(image.width) * image.height * 4);
  std::string out;
  PngErrorSink sink;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, png_fail, png_warn);
  TM_ASSERT(png != nullptr);
  png_infop info = png_create_info_struct(png);
  TM_ASSERT(info != nullptr);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    ::throwmap::invariant_failed("libpng encodes a valid image", __FILE__, __LINE__);
  }
  {
    png_set_write_fn(png, &out, png_append, nullptr);
    png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
                 options.alpha ? PNG_COLOR_TYPE_RGBA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, options.compression_level);
    // The Sub filter alone: most of the adaptive filter's gain on renders, at a fraction of its time.
    png_set_filter(png, 0, PNG_FILTER_SUB);
    png_write_info(png, info);
    if (!options.alpha) png_set_filler(png, 0, PNG_FILLER_AFTER);  // drops the 4th byte of each pixel
    const std::size_t row = static_cast<std::size_t>(image.width) * 4;
    for (int y = 0; y < image.height; ++y)
      png_write_row(png, const_cast<png_bytep>(image.rgba.data() + static_cast<std::size_t>(y) * row));
    png_write_end(png, nullptr);
  }
  png_destroy_write_struct(&png, &info);
  return out;
}

Image decode_png(const std::string& bytes) {
  if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0)
    throw InputError("png", "not a PNG (bad signature)");
  PngErrorSink sink;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &sink, png_fail, png_warn);
  TM_ASSERT(png != nullptr);
  png_infop info = png_create_info_struct(png);
  TM_ASSERT(info != nullptr);
  Image image;
  ReadCursor cursor{&bytes, 0};
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw InputError("png", sink.message);
  }
  {
    png_set_read_fn(png, &cursor, png_read_from);
    png_read_info(png, info);
    png_set_expand(png);
    png_set_strip_16(png);
    png_set_gray_to_rgb(png);
    png_set_filler(png, 0xff, PNG_FILLER_AFTER);
    png_read_update_info(png, info);
    image.width = static_cast<int>(png_get_image_width(png, info));
    image.height = static_cast<int>(png_get_image_height(png, info));
    if (image.width < 1 || image.height < 1 || image.width > kMaxImageSide || image.height > kMaxImageSide ||
        static_cast<std::size_t>(image.width) * image.height > kMaxImagePixels)
      png_error(png, "image larger than the render limits");
    image.rgba.resize(static_cast<std::size_t>(image.width) * image.height * 4);
    const std::size_t row = static_cast<std::size_t>(image.width) * 4;
    for (int y = 0; y < image.height; ++y) png_read_row(png, image.rgba.data() + y * row, nullptr);
    png_read_end(png, nullptr);
  }
  png_destroy_read_struct(&png, &info, nullptr);
  return image;
}

}  // namespace throwmap::render
