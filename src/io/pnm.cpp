// Netpbm grey and colour maps, written from the format's definition (netpbm.sourceforge.net):
// "P5"/"P6" binary, "P2"/"P3" ASCII; header fields separated by whitespace, '#' comments to the
// end of the line; maxval 1..65535, two bytes big-endian per sample when maxval > 255.

#include <string>

#include "fieldline/io/image_file.hpp"

namespace fieldline::io {
namespace detail {

namespace {

class PnmReader {
 public:
  PnmReader(const std::uint8_t* bytes, std::size_t size) : bytes_(bytes), size_(size) {}

  // Skips whitespace and comments, then reads an unsigned decimal number.
  long long header_number(const char* what) {
    skip_space_and_comments();
    if (pos_ >= size_) throw ImageFileError(std::string("truncated PNM header: missing ") + what);
    if (bytes_[pos_] < '0' || bytes_[pos_] > '9') {
      throw ImageFileError(std::string("malformed PNM header: ") + what + " is not a number");
    }
    long long value = 0;
    while (pos_ < size_ && bytes_[pos_] >= '0' && bytes_[pos_] <= '9') {
      value = value * 10 + (bytes_[pos_++] - '0');
      if (value > (1LL << 40)) throw ImageFileError(std::string("malformed PNM header: ") + what + " is too large");
    }
    return value;
  }

  // The single whitespace byte between maxval and binary data.
  void end_of_header() {
    if (pos_ >= size_) throw ImageFileError("truncated PNM: no pixel data");
    if (!is_space(bytes_[pos_])) throw ImageFileError("malformed PNM header: no whitespace after maxval");
    ++pos_;
  }

  std::size_t remaining() const { return size_ - pos_; }
  const std::uint8_t* here() const { return bytes_ + pos_; }
  void skip(std::size_t n) { pos_ += n; }

 private:
  static bool is_space(std::uint8_t c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
  }
  void skip_space_and_comments() {
    while (pos_ < size_) {
      if (is_space(bytes_[pos_])) {
        ++pos_;
      } else if (bytes_[pos_] == '#') {
        while (pos_ < size_ && bytes_[pos_] != '\n') ++pos_;
      } else {
        break;
      }
    }
  }

  const std::uint8_t* bytes_;
  std::size_t size_;
  std::size_t pos_ = 2;  // after the magic number
};

std::uint8_t scale_to_8bit(long long sample, long long maxval) {
  return static_cast<std::uint8_t>((sample * 255 + maxval / 2) / maxval);
}

}  // namespace

Image decode_pnm(const std::uint8_t* bytes, std::size_t size) {
  const char kind = static_cast<char>(bytes[1]);
  const bool ascii = kind == '2' || kind == '3';
  const int channels = (kind == '3' || kind == '6') ? 3 : 1;
  PnmReader reader(bytes, size);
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
    if (reader.remaining() < 2 * samples - 1) {
      throw ImageFileError("truncated PNM: " + claimed + ", needing at least " + std::to_string(2 * samples - 1) +
                           " bytes of ASCII pixel samples, but the file has " + std::to_string(reader.remaining()));
    }
  } else {
    reader.end_of_header();
  }
  const std::size_t bytes_per_sample = maxval > 255 ? 2 : 1;
  const std::size_t needed = samples * bytes_per_sample;
  if (!ascii && reader.remaining() < needed) {
    throw ImageFileError("truncated PNM: " + claimed + ", needing " + std::to_string(needed) +
                         " bytes of pixel data, but the file has " + std::to_string(reader.remaining()));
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

  const std::uint8_t* in = reader.here();
  for (std::size_t s = 0; s < samples; ++s) {
    const long long value = bytes_per_sample == 2 ? (in[2 * s] << 8 | in[2 * s + 1]) : in[s];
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
