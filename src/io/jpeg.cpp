// JPEG decoding through libjpeg-turbo's libjpeg API, encoding through its TurboJPEG API.
//
// The decoder reads the file through a source manager over a ByteSource, a buffer at a time, so
// a file is never held whole: from a path, a progressive file (whose coefficients libjpeg keeps,
// two bytes per sample) would otherwise add its own bytes to three times the decoded size, past
// issue 13's bound of 4x, and metadata segments of any size would come on top. TurboJPEG takes
// one buffer only. What TurboJPEG's decoder did is kept: warnings are errors (a truncated file
// decodes with grey filler, and a partial image must not pass as a complete one), at most 500
// progressive scans (its TJFLAG_LIMITSCANS), the same DCT and upsampling.
//
// libjpeg reports errors by calling error_exit, which must not return: it longjmps back to the
// setjmp of the call that failed. The functions that call setjmp hold only trivially
// destructible locals and no C++ frame lies between them and libjpeg, so the jump skips no
// destructor.

// clang-format off
#include <cstddef>  // jpeglib.h uses size_t and FILE without including their headers
#include <cstdio>
#include <jpeglib.h>
#include <jerror.h>  // WARNMS, JWRN_JPEG_EOF
// clang-format on
#include <turbojpeg.h>

#include <algorithm>
#include <csetjmp>
#include <limits>
#include <memory>
#include <string>

#include "byte_source.hpp"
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
// runs can go further, which the scan limit bounds in time. A header claiming more than 2048
// pixels per byte of the whole file is refused before the pixels are allocated: no real file
// comes near it (a flat 2000x2000 frame is 63 pixels per byte in colour, 85 in grey, with
// libjpeg-turbo's baseline encoder).
constexpr double kMaxJpegPixelsPerByte = 2048;
constexpr int kMaxProgressiveScans = 500;  // TurboJPEG's TJFLAG_LIMITSCANS

struct ErrorManager {
  jpeg_error_mgr library;  // first: libjpeg sees a jpeg_error_mgr*
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

[[noreturn]] void fail(j_common_ptr info) {
  auto* errors = reinterpret_cast<ErrorManager*>(info->err);
  (*info->err->format_message)(info, errors->message);
  std::longjmp(errors->jump, 1);
}
void warn_or_trace(j_common_ptr info, int level) {
  if (level < 0) fail(info);  // a warning (corrupt or truncated data) is an error
}
void print_nothing(j_common_ptr) {}  // a library never prints

void limit_scans(j_common_ptr info) {
  auto* decompress = reinterpret_cast<j_decompress_ptr>(info);
  if (info->is_decompressor && decompress->input_scan_number > kMaxProgressiveScans) {
    auto* errors = reinterpret_cast<ErrorManager*>(info->err);
    std::snprintf(errors->message, sizeof errors->message, "progressive JPEG has more than %d scans",
                  kMaxProgressiveScans);
    std::longjmp(errors->jump, 1);
  }
}

struct SourceManager {
  jpeg_source_mgr library;  // first: libjpeg sees a jpeg_source_mgr*
  detail::ByteSource* source;
};

void start_source(j_decompress_ptr) {}
void end_source(j_decompress_ptr) {}
boolean fill_buffer(j_decompress_ptr info) {
  auto* manager = reinterpret_cast<SourceManager*>(info->src);
  std::size_t taken = 0;
  const std::uint8_t* bytes = manager->source->take(std::numeric_limits<std::size_t>::max(), taken);
  if (taken == 0) {
    // The data ends early. The warning is an error here (warn_or_trace), so WARNMS does not
    // return; the end-of-image marker after it is what libjpeg's own sources give, should a
    // warning ever be let through.
    static const JOCTET kEndOfImage[2] = {0xFF, JPEG_EOI};
    WARNMS(info, JWRN_JPEG_EOF);
    manager->library.next_input_byte = kEndOfImage;
    manager->library.bytes_in_buffer = 2;
    return TRUE;
  }
  manager->library.next_input_byte = bytes;
  manager->library.bytes_in_buffer = taken;
  return TRUE;
}
void skip_bytes(j_decompress_ptr info, long count) {
  if (count <= 0) return;
  jpeg_source_mgr& library = *info->src;
  auto left = static_cast<std::size_t>(count);
  while (left > library.bytes_in_buffer) {
    left -= library.bytes_in_buffer;
    library.bytes_in_buffer = 0;
    fill_buffer(info);
  }
  library.next_input_byte += left;
  library.bytes_in_buffer -= left;
}

// One decompression: libjpeg's state, with its error, source and progress managers.
class JpegDecoder {
 public:
  explicit JpegDecoder(detail::ByteSource& source) {
    info_.err = jpeg_std_error(&errors_.library);
    errors_.library.error_exit = fail;
    errors_.library.emit_message = warn_or_trace;
    errors_.library.output_message = print_nothing;
    errors_.message[0] = '\0';
    source_.library.init_source = start_source;
    source_.library.fill_input_buffer = fill_buffer;
    source_.library.skip_input_data = skip_bytes;
    source_.library.resync_to_restart = jpeg_resync_to_restart;
    source_.library.term_source = end_source;
    source_.library.next_input_byte = nullptr;
    source_.library.bytes_in_buffer = 0;
    source_.source = &source;
    progress_.progress_monitor = limit_scans;
  }
  ~JpegDecoder() {
    if (created_) jpeg_destroy_decompress(&info_);
  }
  JpegDecoder(const JpegDecoder&) = delete;
  JpegDecoder& operator=(const JpegDecoder&) = delete;

  const jpeg_decompress_struct& info() const { return info_; }
  std::string message() const { return errors_.message; }

  // Each step returns false on an error, whose text message() gives.
  bool read_header() {
    if (setjmp(errors_.jump) != 0) return false;
    jpeg_create_decompress(&info_);
    created_ = true;
    info_.src = &source_.library;
    info_.progress = &progress_;
    jpeg_read_header(&info_, TRUE);  // TRUE: a stream of tables only is an error
    return true;
  }
  bool read_pixels(std::uint8_t* out, std::size_t stride, bool grey) {
    if (setjmp(errors_.jump) != 0) return false;
    info_.out_color_space = grey ? JCS_GRAYSCALE : JCS_RGB;
    jpeg_start_decompress(&info_);
    JSAMPROW rows[16];
    while (info_.output_scanline < info_.output_height) {
      const JDIMENSION count = std::min<JDIMENSION>(16, info_.output_height - info_.output_scanline);
      for (JDIMENSION r = 0; r < count; ++r) rows[r] = out + stride * (info_.output_scanline + r);
      jpeg_read_scanlines(&info_, rows, count);
    }
    jpeg_finish_decompress(&info_);  // to the end-of-image marker: a file cut after the pixels fails
    return true;
  }

 private:
  jpeg_decompress_struct info_{};
  ErrorManager errors_{};
  SourceManager source_{};
  jpeg_progress_mgr progress_{};
  bool created_ = false;
};
}  // namespace

namespace detail {

Image decode_jpeg(ByteSource& source) {
  JpegDecoder decoder(source);
  if (!decoder.read_header()) throw ImageFileError("malformed or truncated JPEG: " + decoder.message());
  const jpeg_decompress_struct& info = decoder.info();
  const long long width = info.image_width, height = info.image_height;
  check_decoded_size(width, height);
  if (info.jpeg_color_space == JCS_CMYK || info.jpeg_color_space == JCS_YCCK) {
    throw ImageFileError("unsupported JPEG: CMYK/YCCK colour (only grey and RGB/YCbCr files are read)");
  }
  if (static_cast<double>(width) * static_cast<double>(height) >
      kMaxJpegPixelsPerByte * static_cast<double>(source.size())) {
    throw ImageFileError("truncated JPEG: header says " + std::to_string(width) + "x" + std::to_string(height) +
                         ", more pixels than " + std::to_string(source.size()) + " bytes can hold (at most " +
                         std::to_string(static_cast<int>(kMaxJpegPixelsPerByte)) + " per byte)");
  }
  const bool grey = info.jpeg_color_space == JCS_GRAYSCALE;
  Image image(static_cast<int>(width), static_cast<int>(height), grey ? PixelFormat::grey8 : PixelFormat::rgb8);
  if (!decoder.read_pixels(image.data(), image.stride(), grey)) {
    throw ImageFileError("malformed or truncated JPEG: " + decoder.message());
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
