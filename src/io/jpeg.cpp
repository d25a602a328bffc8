// JPEG through libjpeg-turbo's TurboJPEG API: errors come back as return codes, so no longjmp
// crosses C++ frames. Warnings (a truncated file decodes with grey filler) are errors here:
// a partial image must not pass as a complete one.

#include <turbojpeg.h>

#include <memory>
#include <string>

#include "fieldline/io/image_file.hpp"

namespace fieldline::io {

namespace {
struct TjFree {
  void operator()(void* handle) const { tjDestroy(handle); }
};
using TjHandle = std::unique_ptr<void, TjFree>;

std::string tj_message(void* handle) { return tjGetErrorStr2(handle); }

// Baseline Huffman coding spends at least 2 bits per 8x8 block and component (a DC difference
// and an end-of-block code), so at most 256 pixels per byte; progressive files with end-of-band
// runs can go further, which TJFLAG_LIMITSCANS (at most 500 scans) bounds in time. A header
// claiming more than 2048 pixels per byte of the whole file is refused before the pixels are
// allocated: no real file comes near it (a flat 2000x2000 frame is 63 pixels per byte in colour,
// 85 in grey, with libjpeg-turbo's baseline encoder).
constexpr double kMaxJpegPixelsPerByte = 2048;
}  // namespace

namespace detail {

Image decode_jpeg(const std::uint8_t* bytes, std::size_t size) {
  const TjHandle handle(tjInitDecompress());
  if (!handle) throw ImageFileError("cannot start the JPEG decoder");
  int width = 0, height = 0, subsampling = 0, colourspace = 0;
  if (tjDecompressHeader3(handle.get(), bytes, static_cast<unsigned long>(size), &width, &height, &subsampling,
                          &colourspace) != 0) {
    throw ImageFileError("malformed or truncated JPEG: " + tj_message(handle.get()));
  }
  // TurboJPEG 2.1 reports success with a 0x0 size when the data ends before the frame header.
  if (width == 0 || height == 0) throw ImageFileError("malformed or truncated JPEG: no frame header");
  check_decoded_size(width, height);
  if (colourspace == TJCS_CMYK || colourspace == TJCS_YCCK) {
    throw ImageFileError("unsupported JPEG: CMYK/YCCK colour (only grey and RGB/YCbCr files are read)");
  }
  if (static_cast<double>(width) * height > kMaxJpegPixelsPerByte * static_cast<double>(size)) {
    throw ImageFileError("truncated JPEG: header says " + std::to_string(width) + "x" + std::to_string(height) +
                         ", more pixels than " + std::to_string(size) + " bytes can hold (at most " +
                         std::to_string(static_cast<int>(kMaxJpegPixelsPerByte)) + " per byte)");
  }
  const bool grey = colourspace == TJCS_GRAY;
  Image image(width, height, grey ? PixelFormat::grey8 : PixelFormat::rgb8);
  if (tjDecompress2(handle.get(), bytes, static_cast<unsigned long>(size), image.data(), width,
                    static_cast<int>(image.stride()), height, grey ? TJPF_GRAY : TJPF_RGB,
                    TJFLAG_STOPONWARNING | TJFLAG_LIMITSCANS) != 0) {
    throw ImageFileError("malformed or truncated JPEG: " + tj_message(handle.get()));
  }
  return image;
}

}  // namespace detail

std::vector<std::uint8_t> encode_jpeg(const ImageView& image, int quality) {
  if (quality < 1 || quality > 100) throw ImageFileError("JPEG quality must be in 1..100");
  const Image packed = detail::packed_copy(image);
  if (packed.empty()) throw ImageFileError("cannot encode an empty image as JPEG");
  const TjHandle handle(tjInitCompress());
  if (!handle) throw ImageFileError("cannot start the JPEG encoder");
  const bool grey = packed.format() == PixelFormat::grey8;
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  const int status =
      tjCompress2(handle.get(), packed.data(), packed.width(), static_cast<int>(packed.stride()), packed.height(),
                  grey ? TJPF_GRAY : TJPF_RGB, &buffer, &size, grey ? TJSAMP_GRAY : TJSAMP_420, quality, 0);
  const std::unique_ptr<unsigned char, void (*)(unsigned char*)> owned(buffer, tjFree);
  if (status != 0) throw ImageFileError("JPEG encoding failed: " + tj_message(handle.get()));
  return std::vector<std::uint8_t>(buffer, buffer + size);
}

}  // namespace fieldline::io
