// PNG through libpng's simplified API (png_image, libpng >= 1.6): no setjmp/longjmp crosses
// C++ frames, and every colour type, bit depth, palette and interlace is converted by libpng.
// The file reaches libpng through a stdio stream of glibc's fopencookie (musl has it too), the
// simplified API's only way to read from something other than one buffer.

#include <png.h>
#include <stdio.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>

#include "byte_source.hpp"
#include "fieldline/io/image_file.hpp"

namespace fieldline::io {
namespace detail {

namespace {
struct PngImageFree {
  void operator()(png_image* image) const { png_image_free(image); }
};
}  // namespace

namespace {
// libpng's simplified reader is given the file through a stdio stream (fopencookie) that
// reads from the ByteSource and passes on only what decoding needs: the signature, the critical
// chunks (IHDR, PLTE, IDAT, IEND and any unknown critical one, which libpng refuses) and the small
// ancillary chunks that change the pixels (transparency, gamma, chromaticities, sRGB, significant
// bits). Every other ancillary chunk (text, ICC profiles, Exif, unknown ones) is skipped unread.
// Skipping iCCP is the one difference in pixels: fieldline does not colour-manage, and libpng
// reads a profile whole (up to 8 MB) only to decide whether to trust the file's gamma. So an
// invalid profile no longer makes libpng ignore a gAMA chunk after it.
// libpng would otherwise hold each text chunk whole (a 64x64 image with a 20 MiB tEXt chunk
// allocates 21 MB: DecodeMemory.LibpngAloneHoldsATextChunkWhole), against issue 13's bound of 4x the decoded size.
// Skipping ancillary chunks is what the PNG specification allows any decoder (they are "not strictly necessary" to
// display the image).
//
// The walk goes by the chunk lengths, so it also tells whether the file has its IEND chunk:
// libpng's simplified reader stops after the last image row and does not miss a lost one, and a
// file without one was cut short, so it is refused like any other truncation. IEND's bytes inside
// another chunk's data do not count.
class PngChunkFilter {
 public:
  explicit PngChunkFilter(ByteSource& source) : source_(source) {}

  bool saw_iend() const { return saw_iend_; }
  /// Whether the data ended while libpng still read (inside a chunk or before IEND's header):
  /// libpng then reports only "Read Error".
  bool cut_short() const { return cut_short_; }

  // Fills `out` with up to `count` bytes of the filtered stream; 0 at its end.
  std::size_t produce(std::uint8_t* out, std::size_t count) {
    std::size_t done = 0;
    while (done < count) {
      if (pass_through_ == 0 && !next_chunk()) break;
      const std::size_t wanted = std::min(count - done, pass_through_);
      std::size_t got = 0;
      if (pending_at_ < pending_size_) {  // a header already read, still to pass on
        got = std::min(wanted, pending_size_ - pending_at_);
        std::memcpy(out + done, pending_ + pending_at_, got);
        pending_at_ += got;
      } else {
        got = source_.read(out + done, wanted);
        if (got == 0) {  // the file ends inside a chunk
          pass_through_ = 0;
          ended_ = cut_short_ = true;
          break;
        }
      }
      pass_through_ -= got;
      done += got;
      if (pass_through_ == 0 && in_iend_) {
        saw_iend_ = true;
        ended_ = true;
      }
    }
    return done;
  }

 private:
  static constexpr std::uint32_t kMaxKeptAncillaryBytes = 1024;  // tRNS, the largest, has 256

  static bool is_letter(std::uint8_t c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

  bool kept(const std::uint8_t* type, std::uint32_t length) const {
    // What libpng refuses reaches it, so that it still refuses it: a chunk before IHDR, a chunk
    // name that is not four letters.
    if (!seen_ihdr_) return true;
    if (!is_letter(type[0]) || !is_letter(type[1]) || !is_letter(type[2]) || !is_letter(type[3])) return true;
    if ((type[0] & 0x20) == 0) return true;  // critical
    for (const char* name : {"tRNS", "gAMA", "cHRM", "sRGB", "sBIT"}) {
      if (std::memcmp(type, name, 4) == 0) return length <= kMaxKeptAncillaryBytes;
    }
    return false;
  }

  // Reads chunk headers until one is to be passed on (or the stream ends); sets it pending.
  bool next_chunk() {
    if (ended_) return false;
    if (!signature_done_) {
      signature_done_ = true;
      pending_size_ = source_.read(pending_, 8);
      pending_at_ = 0;
      pass_through_ = pending_size_;
      return pass_through_ > 0;
    }
    for (;;) {
      pending_size_ = source_.read(pending_, 8);
      pending_at_ = 0;
      if (pending_size_ < 8) {  // a partial header (or none): passed on for libpng to refuse
        ended_ = cut_short_ = true;
        pass_through_ = pending_size_;
        return pass_through_ > 0;
      }
      const std::uint32_t length = static_cast<std::uint32_t>(pending_[0]) << 24 |
                                   static_cast<std::uint32_t>(pending_[1]) << 16 |
                                   static_cast<std::uint32_t>(pending_[2]) << 8 | pending_[3];
      if (length > 0x7FFFFFFFu) {  // PNG's limit on a chunk length: libpng refuses the header
        ended_ = true;
        pass_through_ = 8;
        return true;
      }
      if (kept(pending_ + 4, length)) {
        in_iend_ = std::memcmp(pending_ + 4, "IEND", 4) == 0;
        seen_ihdr_ = true;  // the first chunk is IHDR, or libpng refuses the file at it
        pass_through_ = 8 + static_cast<std::size_t>(length) + 4;  // header, data, CRC
        return true;
      }
      if (source_.skip(static_cast<std::size_t>(length) + 4) < static_cast<std::size_t>(length) + 4) {
        ended_ = cut_short_ = true;
        return false;
      }
    }
  }

  ByteSource& source_;
  std::uint8_t pending_[8] = {};
  std::size_t pending_size_ = 0, pending_at_ = 0;
  std::size_t pass_through_ = 0;  // bytes of the current chunk still to pass on, header included
  bool signature_done_ = false, seen_ihdr_ = false, in_iend_ = false, saw_iend_ = false, ended_ = false;
  bool cut_short_ = false;
};

ssize_t read_filtered(void* cookie, char* out, std::size_t count) {
  return static_cast<ssize_t>(
      static_cast<PngChunkFilter*>(cookie)->produce(reinterpret_cast<std::uint8_t*>(out), count));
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

Image decode_png(ByteSource& source) {
  PngChunkFilter filter(source);
  cookie_io_functions_t functions{};
  functions.read = read_filtered;
  const std::unique_ptr<std::FILE, FileClose> stream(fopencookie(&filter, "r", functions));
  if (!stream) throw ImageFileError("cannot start the PNG decoder");
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  const std::unique_ptr<png_image, PngImageFree> guard(&png);
  // libpng says "Read Error" when the stream ends: the file was cut short, which is said so.
  const auto failure = [&] {
    return ImageFileError(filter.cut_short() ? std::string("truncated PNG: the file ends inside a chunk")
                                             : std::string("malformed or truncated PNG: ") + png.message);
  };
  if (!png_image_begin_read_from_stdio(&png, stream.get())) throw failure();
  check_decoded_size(png.width, png.height);
  if (!data_can_hold(png.width, png.height, source.size())) {
    throw ImageFileError("truncated PNG: header says " + std::to_string(png.width) + "x" + std::to_string(png.height) +
                         ", more than " + std::to_string(source.size()) +
                         " bytes can hold at deflate's largest ratio (1032:1)");
  }
  const bool colour = (png.format & PNG_FORMAT_FLAG_COLOR) != 0;
  // Every file is read straight into 8-bit sRGB, as fieldline's other readers give it. libpng
  // takes 16-bit data without a gAMA or sRGB chunk to be linear unless told otherwise; told, it
  // keeps the stored values (scaled to 8 bits as PNM's are), and a 16-bit file with an sRGB chunk
  // is not linearised first. The flag is set after the header read, which resets the struct.
  png.flags |= PNG_IMAGE_FLAG_16BIT_sRGB;
  png.format = colour ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY;
  Image image(static_cast<int>(png.width), static_cast<int>(png.height),
              colour ? PixelFormat::rgb8 : PixelFormat::grey8);
  const png_color black{0, 0, 0};  // background for any alpha: composited onto black
  const bool ok = png_image_finish_read(&png, &black, image.data(), 0, nullptr) != 0;
  if (!ok || PNG_IMAGE_FAILED(png)) throw failure();
  // The rest of the file, walked to its IEND chunk (the stream's own buffer is bypassed).
  std::uint8_t rest[4096];
  while (filter.produce(rest, sizeof rest) > 0) {
  }
  if (!filter.saw_iend()) throw ImageFileError("malformed or truncated PNG: the IEND chunk is missing");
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
