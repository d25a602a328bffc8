// PNG through libpng's simplified API (png_image, libpng >= 1.6): no setjmp/longjmp crosses
// C++ frames, and every colour type, bit depth, palette and interlace is converted by libpng.

#include <png.h>

#include <cmath>
#include <cstdint>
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
// chunk; a file without one was cut short, so it is refused like any other truncation. The
// chunks are walked by their lengths (length, type, data, CRC), so that IEND's bytes inside
// another chunk's data do not count.
bool has_iend_chunk(const std::uint8_t* bytes, std::size_t size) {
  std::size_t at = 8;  // after the signature
  while (size - at >= 12) {
    const std::uint32_t length = static_cast<std::uint32_t>(bytes[at]) << 24 |
                                 static_cast<std::uint32_t>(bytes[at + 1]) << 16 |
                                 static_cast<std::uint32_t>(bytes[at + 2]) << 8 | bytes[at + 3];
    if (length > 0x7FFFFFFFu) return false;  // PNG's limit on a chunk length
    if (std::memcmp(bytes + at + 4, "IEND", 4) == 0) return true;
    if (length > size - at - 12) return false;  // the chunk runs past the end of the data
    at += 12 + static_cast<std::size_t>(length);
  }
  return false;
}

// Deflate cannot expand data by more than 1032:1 (RFC 1951: a 258-byte match costs at least
// two bits), and each PNG row holds a filter byte plus at least one bit per pixel. A header
// claiming more raw data than 1032 times the whole file can hold is refused before the pixels
// are allocated.
constexpr double kMaxDeflateRatio = 1032;
bool data_can_hold(std::uint32_t width, std::uint32_t height, std::size_t size) {
  const double min_raw_bytes = static_cast<double>(height) * (1.0 + std::ceil(width / 8.0));
  return min_raw_bytes <= kMaxDeflateRatio * static_cast<double>(size);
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
  if (!data_can_hold(png.width, png.height, size)) {
    throw ImageFileError("truncated PNG: header says " + std::to_string(png.width) + "x" + std::to_string(png.height) +
                         ", more than " + std::to_string(size) + " bytes can hold at deflate's largest ratio (1032:1)");
  }
  const bool colour = (png.format & PNG_FORMAT_FLAG_COLOR) != 0;
  // A 16-bit file is read as 16-bit linear samples (libpng's assumption for 16-bit data without
  // a gAMA chunk, which keeps the stored values) and scaled to 8 bit here, like PNM; reading it
  // straight into 8 bit would apply an sRGB curve.
  const bool sixteen_bit = (png.format & PNG_FORMAT_FLAG_LINEAR) != 0;
  png.format = colour ? (sixteen_bit ? PNG_FORMAT_LINEAR_RGB : PNG_FORMAT_RGB)
                      : (sixteen_bit ? PNG_FORMAT_LINEAR_Y : PNG_FORMAT_GRAY);
  Image image(static_cast<int>(png.width), static_cast<int>(png.height),
              colour ? PixelFormat::rgb8 : PixelFormat::grey8);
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
  std::vector<std::uint8_t> bytes;
  encode_png(image, bytes);
  return bytes;
}

void encode_png(const ImageView& image, std::vector<std::uint8_t>& bytes) {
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
  bytes.resize(size);
  if (!png_image_write_to_memory(&png, bytes.data(), &size, 0, packed.data(), 0, nullptr)) {
    throw ImageFileError(std::string("PNG encoding failed: ") + png.message);
  }
  bytes.resize(size);
}

}  // namespace fieldline::io
