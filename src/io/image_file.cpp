#include "fieldline/io/image_file.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace fieldline::io {

FileFormat sniff_format(const std::uint8_t* bytes, std::size_t size) {
  static constexpr std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (size >= 8 && std::memcmp(bytes, kPngSignature, 8) == 0) return FileFormat::png;
  if (size >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) return FileFormat::jpeg;
  if (size >= 3 && bytes[0] == 'P' && std::strchr("2356", bytes[1]) != nullptr && bytes[1] != 0 &&
      std::strchr(" \t\r\n#", bytes[2]) != nullptr && bytes[2] != 0) {
    return FileFormat::pnm;
  }
  return FileFormat::unknown;
}

Image decode_image(const std::uint8_t* bytes, std::size_t size) {
  if (size == 0) throw ImageFileError("file is empty");
  switch (sniff_format(bytes, size)) {
    case FileFormat::pnm: return detail::decode_pnm(bytes, size);
    case FileFormat::png: return detail::decode_png(bytes, size);
    case FileFormat::jpeg: return detail::decode_jpeg(bytes, size);
    case FileFormat::unknown: break;
  }
  throw ImageFileError("unknown image format (not PGM/PPM, PNG or JPEG by its first bytes)");
}

std::vector<std::uint8_t> read_file_bytes(const std::string& path) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    throw ImageFileError(errno == ENOENT ? "no such file" : std::string("cannot open: ") + std::strerror(errno));
  }
  if (S_ISDIR(info.st_mode)) throw ImageFileError("is a directory, not an image file");
  if (!S_ISREG(info.st_mode)) throw ImageFileError("is not a regular file");
  // Far above any valid image: 64 Mpx of 16-bit RGB PPM is 384 MiB.
  constexpr long long kMaxFileBytes = 512LL << 20;
  if (static_cast<long long>(info.st_size) > kMaxFileBytes) throw ImageFileError("file is larger than 512 MiB");
  std::ifstream file(path, std::ios::binary);
  if (!file) throw ImageFileError(std::string("cannot open: ") + std::strerror(errno));
  // Read into a buffer of the file's size: growing a vector as the bytes come would hold up to
  // twice the file at once. A file that shrank since stat() gives what it still holds.
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(info.st_size));
  file.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (file.bad()) throw ImageFileError("read error");
  bytes.resize(static_cast<std::size_t>(file.gcount()));
  return bytes;
}

Image read_image(const std::string& path) {
  const std::vector<std::uint8_t> bytes = read_file_bytes(path);
  return decode_image(bytes.data(), bytes.size());
}

namespace detail {

void check_decoded_size(long long width, long long height) {
  if (width <= 0 || height <= 0) {
    throw ImageFileError("image has zero width or height (" + std::to_string(width) + "x" + std::to_string(height) +
                         ")");
  }
  if (width > kMaxImageSide || height > kMaxImageSide || width * height > kMaxImagePixels) {
    throw ImageFileError("image size " + std::to_string(width) + "x" + std::to_string(height) + " exceeds the cap of " +
                         std::to_string(kMaxImageSide) + " px per side and " + std::to_string(kMaxImagePixels) +
                         " pixels");
  }
}

Image packed_copy(const ImageView& image) {
  validate_image(image);
  const PixelFormat format = image.format == PixelFormat::grey8 ? PixelFormat::grey8 : PixelFormat::rgb8;
  Image packed(image.width, image.height, format);
  for (int y = 0; y < image.height; ++y) {
    const std::uint8_t* in = image.row(y);
    std::uint8_t* out = packed.row(y);
    switch (image.format) {
      case PixelFormat::grey8:
      case PixelFormat::rgb8: std::memcpy(out, in, static_cast<std::size_t>(packed.stride())); break;
      case PixelFormat::bgr8:
      case PixelFormat::rgba8:
      case PixelFormat::bgra8: {
        const int bpp = bytes_per_pixel(image.format);
        const int red = image.format == PixelFormat::rgba8 ? 0 : 2;  // alpha dropped
        for (int x = 0; x < image.width; ++x) {
          out[3 * x] = in[bpp * x + red];
          out[3 * x + 1] = in[bpp * x + 1];
          out[3 * x + 2] = in[bpp * x + 2 - red];
        }
        break;
      }
      case PixelFormat::yuyv8:
      case PixelFormat::uyvy8: {
        const int y_at = image.format == PixelFormat::yuyv8 ? 0 : 1;  // Y0 U Y1 V or U Y0 V Y1
        const int u_at = 1 - y_at, v_at = 3 - y_at;
        for (int x = 0; x < image.width; ++x) {
          const std::uint8_t* pair = in + 4 * (x / 2);
          yuv_to_rgb(in[2 * x + y_at], pair[u_at], pair[v_at], out[3 * x], out[3 * x + 1], out[3 * x + 2]);
        }
        break;
      }
    }
  }
  return packed;
}

}  // namespace detail
}  // namespace fieldline::io
