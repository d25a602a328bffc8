// Image file bytes -> decode_image -> both detectors (paper and robust, grey and colour). The
// same bytes are also decoded as read_image decodes a file, a buffer at a time (through
// fmemopen, with a buffer of 16 to 64 bytes so that every reader meets its boundaries), and the
// two must agree: the same pixels or the same refusal. Where a reference decoder also reads the
// file (libpng from memory, without fieldline's chunk filter; TurboJPEG, which fieldline used
// before it read files a buffer at a time), the pixels must be its pixels. Where only one of them
// decodes, nothing is compared: fieldline reads some files the references refuse (JPEG sampling
// factors TurboJPEG cannot name) and refuses some they read (a truncated JPEG, which TurboJPEG
// fills with grey, is refused before), and a PNG with an iCCP chunk is left out, as its profile
// is skipped on purpose (src/io/png.cpp).
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <png.h>
#include <turbojpeg.h>

#include "fieldline/io/image_file.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"
#include "fuzz_support.hpp"

namespace {
struct FileClose {
  void operator()(std::FILE* file) const { std::fclose(file); }
};

// The decoded image, or the refusal's message in `refusal`.
bool same_pixels(const fieldline::Image& a, const std::uint8_t* b) {
  return std::memcmp(a.data(), b, static_cast<std::size_t>(a.stride()) * static_cast<std::size_t>(a.height())) == 0;
}

// libpng's simplified reader on the whole file in memory, into the format fieldline decodes to.
// True if it gives the same pixels or does not decode the file.
bool png_reference(const std::uint8_t* data, std::size_t size, const fieldline::Image& image) {
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  const std::unique_ptr<png_image, void (*)(png_image*)> guard(&png, [](png_image* p) { png_image_free(p); });
  if (!png_image_begin_read_from_memory(&png, data, size)) return true;
  const bool colour = (png.format & PNG_FORMAT_FLAG_COLOR) != 0;
  png.flags |= PNG_IMAGE_FLAG_16BIT_sRGB;  // 16-bit samples without a colour chunk are sRGB, not linear
  png.format = colour ? PNG_FORMAT_RGB : PNG_FORMAT_GRAY;
  if (png.width != static_cast<png_uint_32>(image.width()) || png.height != static_cast<png_uint_32>(image.height())) {
    return false;
  }
  const png_color black{0, 0, 0};
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(image.stride()) * static_cast<std::size_t>(image.height()));
  if (png_image_finish_read(&png, &black, pixels.data(), 0, nullptr) == 0) return true;
  return same_pixels(image, pixels.data());
}

// TurboJPEG on the whole file, as fieldline called it before; true if it gives the same pixels or
// does not decode the file.
bool jpeg_reference(const std::uint8_t* data, std::size_t size, const fieldline::Image& image) {
  tjhandle handle = tjInitDecompress();
  std::vector<std::uint8_t> pixels(static_cast<std::size_t>(image.stride()) * static_cast<std::size_t>(image.height()));
  const bool grey = image.format() == fieldline::PixelFormat::grey8;
  const bool decoded = tjDecompress2(handle, data, static_cast<unsigned long>(size), pixels.data(), image.width(),
                                     static_cast<int>(image.stride()), image.height(), grey ? TJPF_GRAY : TJPF_RGB,
                                     TJFLAG_STOPONWARNING | TJFLAG_LIMITSCANS) == 0;
  tjDestroy(handle);
  return !decoded || same_pixels(image, pixels.data());
}

bool has_icc_profile(const std::uint8_t* data, std::size_t size) {
  for (std::size_t i = 0; i + 4 <= size; ++i) {
    if (std::memcmp(data + i, "iCCP", 4) == 0) return true;
  }
  return false;
}

template <typename Decode>
fieldline::Image decode_or_refuse(const char* stage, Decode decode, std::string& refusal) {
  try {
    return decode();
  } catch (const fieldline::io::ImageFileError& error) {
    refusal = error.what();  // a clear refusal (exit 3 in the command)
  } catch (const std::exception& error) {
    fieldline::fuzz::unexpected(stage, error);
  }
  return {};
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldline;
  std::string refusal, stream_refusal;
  Image image = decode_or_refuse(
      "decode", [&] { return io::decode_image(data, size); }, refusal);
  if (size > 0) {  // fmemopen refuses an empty buffer
    const std::unique_ptr<std::FILE, FileClose> file(fmemopen(const_cast<std::uint8_t*>(data), size, "rb"));
    if (!file) std::abort();
    const std::size_t buffer_bytes = 16 + fuzz::hash(data, size) % 49;  // 16 (the least) to 64
    const Image streamed = decode_or_refuse(
        "decode a stream", [&] { return io::detail::decode_image_stream(file.get(), size, buffer_bytes); },
        stream_refusal);
    const bool same = refusal == stream_refusal && streamed.width() == image.width() &&
                      streamed.height() == image.height() && streamed.format() == image.format() &&
                      (image.empty() || std::memcmp(streamed.data(), image.data(),
                                                    static_cast<std::size_t>(image.stride()) *
                                                        static_cast<std::size_t>(image.height())) == 0);
    if (!same) {
      std::fprintf(stderr, "decode: from memory \"%s\", from a stream of %zu-byte reads \"%s\"\n", refusal.c_str(),
                   buffer_bytes, stream_refusal.c_str());
      std::abort();
    }
  }
  if (!refusal.empty()) return 0;
  const io::FileFormat format = io::sniff_format(data, size);
  const bool as_reference = format == io::FileFormat::jpeg ? jpeg_reference(data, size, image)
                            : format == io::FileFormat::png
                                ? has_icc_profile(data, size) || png_reference(data, size, image)
                                : true;
  if (!as_reference) {
    std::fprintf(stderr, "decode: pixels differ from the reference decoder's\n");
    std::abort();
  }
  // Detection time grows with the pixels; the readers' caps are tested above, the detectors here.
  if (static_cast<long long>(image.width()) * image.height() > (1 << 20)) return 0;
  try {
    static PaperDetector paper;
    static PaperResult paper_result;
    paper.detect(image.view(), paper_result);
    RobustDetector robust;
    RobustResult robust_result;
    robust.detect(image.view(), robust_result);
  } catch (const std::exception& error) {
    fuzz::unexpected("detect", error);
  }
  return 0;
}
