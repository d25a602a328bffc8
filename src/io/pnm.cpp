// Netpbm grey and colour maps, written from the format's definition (netpbm.sourceforge.net):
// "P5"/"P6" binary, "P2"/"P3" ASCII; header fields separated by whitespace, '#' comments to the
// end of the line; maxval 1..65535, two bytes big-endian per sample when maxval > 255.

#include <string>

#include "byte_source.hpp"
#include "fieldline/io/image_file.hpp"

namespace fieldline::io {
namespace detail {

namespace {

// Reads the header fields and ASCII samples from a ByteSource, after the two-byte magic number.
class PnmReader {
 public:
  explicit PnmReader(ByteSource& source) : source_(source) {}

  // Skips whitespace and comments, then reads an unsigned decimal number.
  long long header_number(const char* what) {
    skip_space_and_comments();
    const int first = source_.peek();
    if (first < 0) throw ImageFileError(std::string("truncated PNM header: missing ") + what);
    if (first < '0' || first > '9') {
      throw ImageFileError(std::string("malformed PNM header: ") + what + " is not a number");
    }
    long long value = 0;
    for (int c = source_.peek(); c >= '0' && c <= '9'; c = source_.peek()) {
      source_.next();
      value = value * 10 + (c - '0');
      if (value > (1LL << 40)) throw ImageFileError(std::string("malformed PNM header: ") + what + " is too large");
    }
    return value;
  }

  // The single whitespace byte between maxval and binary data.
  void end_of_header() {
    const int c = source_.next();
    if (c < 0) throw ImageFileError("truncated PNM: no pixel data");
    if (!is_space(c)) throw ImageFileError("malformed PNM header: no whitespace after maxval");
  }

 private:
  static bool is_space(int c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }
  void skip_space_and_comments() {
    for (int c = source_.peek(); c >= 0; c = source_.peek()) {
      if (is_space(c)) {
        source_.next();
      } else if (c == '#') {
        while (c >= 0 && c != '\n') c = source_.next();
      } else {
        break;
      }
    }
  }

  ByteSource& source_;
};

std::uint8_t scale_to_8bit(long long sample, long long maxval) {
  return static_cast<std::uint8_t>((sample * 255 + maxval / 2) / maxval);
}

}  // namespace

Image decode_pnm(ByteSource& source) {
  std::uint8_t magic[2] = {0, 0};
  source.read(magic, 2);
  const char kind = static_cast<char>(magic[1]);
  const bool ascii = kind == '2' || kind == '3';
  const int channels = (kind == '3' || kind == '6') ? 3 : 1;
  PnmReader reader(source);
  const long long width = reader.header_number("width");
  const long long height = reader.header_number("height");
  const long long maxval = reader.header_number("maxval");
  if (maxval < 1 || maxval > 65535) {
    throw ImageFileError("PNM maxval " + std::to_string(maxval) + " is outside 1..65535");
  }
  check_decoded_size(width, height);
  const std::size_t samples = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * channels;
  const std::string claimed = "header says " + std::to_string(width) + "x" + std::to_string(height);
  // The data must be able to hold what the header claims before anything is allocated for it.
  if (ascii) {
    // Each ASCII sample takes at least one digit and one separator (the last one no separator).
    if (source.remaining() < 2 * samples - 1) {
      throw ImageFileError("truncated PNM: " + claimed + ", needing at least " + std::to_string(2 * samples - 1) +
                           " bytes of ASCII pixel samples, but the file has " + std::to_string(source.remaining()));
    }
  } else {
    reader.end_of_header();
  }
  const std::size_t bytes_per_sample = maxval > 255 ? 2 : 1;
  const std::size_t needed = samples * bytes_per_sample;
  if (!ascii && source.remaining() < needed) {
    throw ImageFileError("truncated PNM: " + claimed + ", needing " + std::to_string(needed) +
                         " bytes of pixel data, but the file has " + std::to_string(source.remaining()));
  }
  Image image(static_cast<int>(width), static_cast<int>(height),
              channels == 3 ? PixelFormat::rgb8 : PixelFormat::grey8);
  std::uint8_t* out = image.data();

  if (ascii) {
    for (std::size_t s = 0; s < samples; ++s) {
      const long long value = reader.header_number("pixel sample (file is truncated or malformed)");
      if (value > maxval)
        throw ImageFileError("PNM sample " + std::to_string(value) + " exceeds maxval " + std::to_string(maxval));
      out[s] = scale_to_8bit(value, maxval);
    }
    return image;
  }

  // Binary samples: the data was checked to be long enough, so an early end is a file that
  // shrank while it was read.
  for (std::size_t s = 0; s < samples; ++s) {
    int value = source.next();
    if (bytes_per_sample == 2 && value >= 0) {
      const int low = source.next();
      value = low < 0 ? -1 : (value << 8 | low);
    }
    if (value < 0) throw ImageFileError("truncated PNM: " + claimed + ", the pixel data ends early");
    if (value > maxval)
      throw ImageFileError("PNM sample " + std::to_string(value) + " exceeds maxval " + std::to_string(maxval));
    out[s] = maxval == 255 ? static_cast<std::uint8_t>(value) : scale_to_8bit(value, maxval);
  }
  return image;
}

}  // namespace detail

std::vector<std::uint8_t> encode_pnm(const ImageView& image) {
  const Image packed = detail::packed_copy(image);
  if (packed.empty()) throw ImageFileError("cannot encode an empty image as PNM");
  const std::string header = std::string(packed.format() == PixelFormat::grey8 ? "P5" : "P6") + "\n" +
                             std::to_string(packed.width()) + " " + std::to_string(packed.height()) + "\n255\n";
  std::vector<std::uint8_t> bytes(header.begin(), header.end());
  bytes.insert(bytes.end(), packed.data(), packed.data() + packed.stride() * packed.height());
  return bytes;
}

}  // namespace fieldline::io
