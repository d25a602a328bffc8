// PNG through libpng's simplified API (png_image, libpng >= 1.6): no setjmp/longjmp crosses
// C++ frames, and every colour type, bit depth, palette and interlace is converted by libpng.

#include <png.h>

#include <cstring>
#include <memory>
#include <string>

#include "fieldline/io/image_file.hpp"

namespace fieldline::io {
namespace detail {

namespace {
struct PngImageFree {
  void operator()(png_image* image) const { png_image_free(image); }
};
}  // namespace

namespace {
// libpng's simplified reader stops after the last image row and does not miss a lost IEND
// chunk; a file without one was cut short, so it is refused like any other truncation.
bool has_iend_chunk(const std::uint8_t* bytes, std::size_t size) {
  static constexpr std::uint8_t kIend[8] = {0, 0, 0, 0, 'I', 'E', 'N', 'D'};
  for (std::size_t at = size >= 12 ? size - 12 : 0; at + 12 <= size && at >= 8; --at) {
    if (std::memcmp(bytes + at, kIend, 8) == 0) return true;
    if (at == 8) break;
  }
  return false;
}
}  // namespace

Image decode_png(const std::uint8_t* bytes, std::size_t size) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  const std::unique_ptr<png_image, PngImageFree> guard(&png);
  if (!png_image_begin_read_from_memory(&png, bytes, size)) {
    throw ImageFileError(std::string("malformed or truncated PNG: ") + png.message);
  }
  check_decoded_size(png.width, png.height);
  const bool colour = (png.format & PNG_FORMAT_FLAG_COLOR) != 0;
  // A 16-bit file is read as 16-bit linear samples (libpng's assumption for 16-bit data without
  // a gAMA chunk, which keeps the stored values) and scaled to 8 bit here, like PNM; reading it
  // straight into 8 bit would apply an sRGB curve.
  const bool sixteen_bit = (png.format & PNG_FORMAT_FLAG_LINEAR) != 0;
  png.format = colour ? (sixteen_bit ? PNG_FORMAT_LINEAR_RGB : PNG_FORMAT_RGB)
                      : (sixteen_bit ? PNG_FORMAT_LINEAR_Y : PNG_FORMAT_GRAY);
  Image image(static_cast<int>(png.width), static_cast<int>(png.height), colour ? PixelFormat::rgb8 : PixelFormat::grey8);
  const png_color black{0, 0, 0};  // background for any alpha: composited onto black
  bool ok = false;
  if (sixteen_bit) {
    const std::size_t samples = static_cast<std::size_t>(image.stride()) * image.height();
    std::unique_ptr<std::uint16_t[]> wide(new std::uint16_t[samples]);
    ok = png_image_finish_read(&png, &black, wide.get(), 0, nullptr) != 0;
    for (std::size_t s = 0; ok && s < samples; ++s) {
      image.data()[s] = static_cast<std::uint8_t>((wide[s] * 255u + 32767u) / 65535u);
    }
  } else {
    ok = png_image_finish_read(&png, &black, image.data(), 0, nullptr) != 0;
  }
  if (!ok) throw ImageFileError(std::string("malformed or truncated PNG: ") + png.message);
  if (PNG_IMAGE_FAILED(png)) throw ImageFileError(std::string("malformed or truncated PNG: ") + png.message);
  if (!has_iend_chunk(bytes, size)) throw ImageFileError("malformed or truncated PNG: the IEND chunk is missing");
  return image;
}

}  // namespace detail

std::vector<std::uint8_t> encode_png(const ImageView& image) {
  const Image packed = detail::packed_copy(image);
  if (packed.empty()) throw ImageFileError("cannot encode an empty image as PNG");
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(packed.width());
  png.height = static_cast<png_uint_32>(packed.height());
  png.format = packed.format() == PixelFormat::grey8 ? PNG_FORMAT_GRAY : PNG_FORMAT_RGB;
  png_alloc_size_t size = 0;
  if (!png_image_write_to_memory(&png, nullptr, &size, 0, packed.data(), 0, nullptr)) {
    throw ImageFileError(std::string("PNG encoding failed: ") + png.message);
  }
  std::vector<std::uint8_t> bytes(size);
  if (!png_image_write_to_memory(&png, bytes.data(), &size, 0, packed.data(), 0, nullptr)) {
    throw ImageFileError(std::string("PNG encoding failed: ") + png.message);
  }
  bytes.resize(size);
  return bytes;
}

}  // namespace fieldline::io
