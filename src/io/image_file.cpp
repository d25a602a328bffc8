#include "fieldline/io/image_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "byte_source.hpp"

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

namespace {
Image decode(detail::ByteSource& source) {
  std::size_t count = 0;
  const std::uint8_t* start = source.look_ahead(count);
  if (count == 0) throw ImageFileError("file is empty");  // (or became so since its size was read)
  switch (sniff_format(start, count)) {
    case FileFormat::pnm: return detail::decode_pnm(source);
    case FileFormat::png: return detail::decode_png(source);
    case FileFormat::jpeg: return detail::decode_jpeg(source);
    case FileFormat::unknown: break;
  }
  throw ImageFileError("unknown image format (not PGM/PPM, PNG or JPEG by its first bytes)");
}

// Far above any valid image: 64 Mpx of 16-bit RGB PPM is 384 MiB.
constexpr long long kMaxFileBytes = 512LL << 20;

using FileHandle = std::unique_ptr<std::FILE, detail::FileClose>;

// Opens a regular file for reading and gives its size; throws ImageFileError. The file is
// opened first and then examined (fstat), so that what is read is what was checked; without
// blocking, so that a FIFO put in its place cannot stall the open.
FileHandle open_regular_file(const std::string& path, std::size_t& size) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) throw ImageFileError("no such file");
    struct stat info {};
    if (errno == EISDIR || (::stat(path.c_str(), &info) == 0 && S_ISDIR(info.st_mode))) {
      throw ImageFileError("is a directory, not an image file");
    }
    throw ImageFileError(std::string("cannot open: ") + std::strerror(errno));
  }
  FileHandle file(::fdopen(fd, "rb"));
  if (!file) {
    const int error = errno;
    ::close(fd);
    throw ImageFileError(std::string("cannot open: ") + std::strerror(error));
  }
  struct stat info {};
  if (::fstat(fd, &info) != 0) throw ImageFileError(std::string("cannot open: ") + std::strerror(errno));
  if (S_ISDIR(info.st_mode)) throw ImageFileError("is a directory, not an image file");
  if (!S_ISREG(info.st_mode)) throw ImageFileError("is not a regular file");
  if (static_cast<long long>(info.st_size) > kMaxFileBytes) throw ImageFileError("file is larger than 512 MiB");
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);  // a regular file's reads never block anyway
  size = static_cast<std::size_t>(info.st_size);
  return file;
}
}  // namespace

Image decode_image(const std::uint8_t* bytes, std::size_t size) {
  detail::ByteSource source(bytes, size);
  return decode(source);
}

std::vector<std::uint8_t> read_file_bytes(const std::string& path) {
  std::size_t size = 0;
  const FileHandle file = open_regular_file(path, size);
  // Read into a buffer of the file's size: growing a vector as the bytes come would hold up to
  // twice the file at once. A file that shrank since stat() gives what it still holds.
  std::vector<std::uint8_t> bytes(size);
  const std::size_t got = std::fread(bytes.data(), 1, size, file.get());
  if (std::ferror(file.get())) throw ImageFileError("read error");
  bytes.resize(got);
  return bytes;
}

Image read_image(const std::string& path) {
  std::size_t size = 0;
  const FileHandle file = open_regular_file(path, size);
  // ByteSource has its own buffer: the stream's would be a second copy of each byte.
  std::setvbuf(file.get(), nullptr, _IONBF, 0);
  return detail::decode_image_stream(file.get(), size, detail::ByteSource::kFileBufferBytes);
}

namespace detail {

Image decode_image_stream(std::FILE* file, std::size_t size, std::size_t buffer_bytes) {
  ByteSource source(file, size, buffer_bytes);
  try {
    return decode(source);
  } catch (const ImageFileError&) {
    if (source.read_failed()) throw ImageFileError("read error");
    throw;
  }
}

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
