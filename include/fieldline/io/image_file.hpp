#pragma once
// fieldline::io: reading and encoding image files. PGM/PPM (P2, P3, P5, P6, maxval 1..65535,
// scaled to 8 bit), PNG (libpng) and JPEG (libjpeg-turbo). The format is recognised by the
// file's first bytes, never by its name. Grey files decode to grey8, colour files to rgb8
// (alpha is dropped, 16-bit samples are scaled to 8 bit).
//
// Errors throw ImageFileError with a one-line message that says what is wrong but not which
// file: the caller knows the name and prefixes it. Nothing here writes files: the encoders
// return bytes.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "fieldline/image.hpp"

namespace fieldline::io {

class ImageFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class FileFormat : std::uint8_t { unknown, pnm, png, jpeg };

/// Recognises the format from the first bytes ("P2/P3/P5/P6" + whitespace, the PNG signature,
/// the JPEG SOI marker FF D8 FF).
FileFormat sniff_format(const std::uint8_t* bytes, std::size_t size);

/// Decodes a complete file held in memory. Throws ImageFileError for empty, unknown, truncated
/// or malformed data, and for sizes of zero or over the caps in image.hpp.
Image decode_image(const std::uint8_t* bytes, std::size_t size);

/// Reads and decodes `path`. Throws ImageFileError for a missing file, a directory, an
/// unreadable file, or any decode error. The file is read through a buffer of 64 KiB and never
/// held whole, so decoding from a path allocates what decoding from memory does, plus the buffer.
Image read_image(const std::string& path);

/// Reads a whole regular file (at most 512 MiB) into memory. Throws ImageFileError.
std::vector<std::uint8_t> read_file_bytes(const std::string& path);

/// Encoders, for figures and test data. Colour is stored as RGB; bgr8, rgba8 and bgra8 are
/// reordered (alpha dropped), yuyv8 and uyvy8 converted.
std::vector<std::uint8_t> encode_png(const ImageView& image);
/// The same into `bytes` (resized to the file; its capacity is reused, so a caller encoding frame
/// after frame allocates once).
void encode_png(const ImageView& image, std::vector<std::uint8_t>& bytes);
/// quality 1..100.
std::vector<std::uint8_t> encode_jpeg(const ImageView& image, int quality = 90);
/// Binary PGM (grey8) or PPM (colour), maxval 255.
std::vector<std::uint8_t> encode_pnm(const ImageView& image);

namespace detail {
class ByteSource;  // src/io/byte_source.hpp
Image decode_pnm(ByteSource& source);
Image decode_png(ByteSource& source);
Image decode_jpeg(ByteSource& source);
/// read_image's decoding: `size` bytes of `file` from its position, read `buffer_bytes` at a time
/// (64 KiB for read_image; the fuzz target reads its inputs so too, through fmemopen, with small
/// buffers).
Image decode_image_stream(std::FILE* file, std::size_t size, std::size_t buffer_bytes = 64 << 10);
/// Throws ImageFileError if width x height is zero or over the caps.
void check_decoded_size(long long width, long long height);
/// A packed copy for the encoders: grey8 stays grey8, every other format becomes rgb8 (alpha
/// dropped, YUV converted).
Image packed_copy(const ImageView& image);
}  // namespace detail

}  // namespace fieldline::io
