// Image file bytes -> decode_image -> both detectors (paper and robust, grey and colour). The
// same bytes are also decoded as read_image decodes a file, a buffer at a time (through
// fmemopen, with a buffer of 16 to 64 bytes so that every reader meets its boundaries), and the
// two must agree: the same pixels or the same refusal.
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "fieldline/io/image_file.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"
#include "fuzz_support.hpp"

namespace {
struct FileClose {
  void operator()(std::FILE* file) const { std::fclose(file); }
};

// The decoded image, or the refusal's message in `refusal`.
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
