#include "fieldline/image.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace fieldline {

int bytes_per_pixel(PixelFormat format) {
  const int bpp = detail::bytes_per_pixel_or_zero(format);
  if (bpp > 0) return bpp;
  // A value outside the enum (a cast from a corrupt integer) is refused, not guessed.
  throw std::invalid_argument("unknown pixel format " + std::to_string(static_cast<int>(format)));
}

namespace {
void check_size(int width, int height) {
  if (width < 0 || height < 0) {
    throw std::invalid_argument("image size " + std::to_string(width) + "x" + std::to_string(height) + " is negative");
  }
  if (width > kMaxImageSide || height > kMaxImageSide || std::int64_t{width} * height > kMaxImagePixels) {
    throw std::invalid_argument("image size " + std::to_string(width) + "x" + std::to_string(height) +
                                " exceeds the cap of " + std::to_string(kMaxImageSide) + " px per side and " +
                                std::to_string(kMaxImagePixels) + " pixels");
  }
}
}  // namespace

void validate_image(const ImageView& view) {
  check_size(view.width, view.height);
  bytes_per_pixel(view.format);  // throws for a format outside the enum
  if (view.empty()) return;
  if (view.data == nullptr) throw std::invalid_argument("image data is null");
  if ((view.format == PixelFormat::yuyv8 || view.format == PixelFormat::uyvy8) && view.width % 2 != 0) {
    throw std::invalid_argument(std::string(view.format == PixelFormat::yuyv8 ? "a yuyv8" : "a uyvy8") +
                                " image needs an even width, got " + std::to_string(view.width));
  }
  if (view.stride < static_cast<std::ptrdiff_t>(view.width) * bytes_per_pixel(view.format)) {
    throw std::invalid_argument("image stride " + std::to_string(view.stride) + " is shorter than a row of " +
                                std::to_string(view.width) + " pixels");
  }
}

Image::Image(int width, int height, PixelFormat format, std::uint8_t fill) {
  resize(width, height, format);
  // A 0xN image has no buffer: memset on its null data() would be undefined behaviour.
  if (!pixels_.empty()) std::memset(pixels_.data(), fill, pixels_.size());
}

void Image::resize(int width, int height, PixelFormat format) {
  check_size(width, height);
  const int bpp = bytes_per_pixel(format);  // throws before anything changes
  width_ = width;
  height_ = height;
  format_ = format;
  pixels_.resize(static_cast<std::size_t>(width) * height * bpp);
}

void to_grey(const ImageView& source, Image& grey) {
  validate_image(source);
  grey.resize(source.width, source.height, PixelFormat::grey8);
  for (int y = 0; y < source.height; ++y) {
    const std::uint8_t* in = source.row(y);
    std::uint8_t* out = grey.row(y);
    switch (source.format) {
      case PixelFormat::grey8: std::memcpy(out, in, static_cast<std::size_t>(source.width)); break;
      case PixelFormat::rgb8:
        for (int x = 0; x < source.width; ++x, in += 3) out[x] = luma(in[0], in[1], in[2]);
        break;
      case PixelFormat::bgr8:
        for (int x = 0; x < source.width; ++x, in += 3) out[x] = luma(in[2], in[1], in[0]);
        break;
      case PixelFormat::rgba8:
        for (int x = 0; x < source.width; ++x, in += 4) out[x] = luma(in[0], in[1], in[2]);
        break;
      case PixelFormat::bgra8:
        for (int x = 0; x < source.width; ++x, in += 4) out[x] = luma(in[2], in[1], in[0]);
        break;
      case PixelFormat::yuyv8:
        for (int x = 0; x < source.width; ++x) out[x] = in[2 * x];
        break;
      case PixelFormat::uyvy8:
        for (int x = 0; x < source.width; ++x) out[x] = in[2 * x + 1];
        break;
    }
  }
}

void to_yuyv(const ImageView& source, Image& yuyv) {
  validate_image(source);
  if (source.format != PixelFormat::rgb8 && source.format != PixelFormat::bgr8) {
    throw std::invalid_argument("to_yuyv needs an rgb8 or bgr8 image");
  }
  if (source.width % 2 != 0)
    throw std::invalid_argument("to_yuyv needs an even width, got " + std::to_string(source.width));
  const int red = source.format == PixelFormat::rgb8 ? 0 : 2;
  yuyv.resize(source.width, source.height, PixelFormat::yuyv8);
  const auto byte = [](double value) { return static_cast<std::uint8_t>(std::lround(std::clamp(value, 0.0, 255.0))); };
  for (int y = 0; y < source.height; ++y) {
    const std::uint8_t* in = source.row(y);
    std::uint8_t* out = yuyv.row(y);
    for (int x = 0; x < source.width; x += 2, in += 6, out += 4) {
      double u = 0, v = 0;
      for (int k = 0; k < 2; ++k) {
        const int r = in[3 * k + red], g = in[3 * k + 1], b = in[3 * k + 2 - red];
        out[2 * k] = luma(static_cast<std::uint8_t>(r), static_cast<std::uint8_t>(g), static_cast<std::uint8_t>(b));
        u += 128 - 0.168736 * r - 0.331264 * g + 0.5 * b;
        v += 128 + 0.5 * r - 0.418688 * g - 0.081312 * b;
      }
      out[1] = byte(u / 2);
      out[3] = byte(v / 2);
    }
  }
}

}  // namespace fieldline
