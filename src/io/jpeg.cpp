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
  const bool grey = colourspace == TJCS_GRAY;
  Image image(width, height, grey ? PixelFormat::grey8 : PixelFormat::rgb8);
  if (tjDecompress2(handle.get(), bytes, static_cast<unsigned long>(size), image.data(), width,
                    static_cast<int>(image.stride()), height, grey ? TJPF_GRAY : TJPF_RGB,
                    TJFLAG_STOPONWARNING) != 0) {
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
  const int status = tjCompress2(handle.get(), packed.data(), packed.width(), static_cast<int>(packed.stride()),
                                 packed.height(), grey ? TJPF_GRAY : TJPF_RGB, &buffer, &size,
                                 grey ? TJSAMP_GRAY : TJSAMP_420, quality, 0);
  const std::unique_ptr<unsigned char, void (*)(unsigned char*)> owned(buffer, tjFree);
  if (status != 0) throw ImageFileError("JPEG encoding failed: " + tj_message(handle.get()));
  return std::vector<std::uint8_t>(buffer, buffer + size);
}

}  // namespace fieldline::io
