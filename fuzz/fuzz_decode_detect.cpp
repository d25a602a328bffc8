// Image file bytes -> decode_image -> both detectors (paper and robust, grey and colour).
#include <cstdint>

#include "fieldline/io/image_file.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldline;
  Image image;
  try {
    image = io::decode_image(data, size);
  } catch (const io::ImageFileError&) {
    return 0;  // a clear refusal (exit 3 in the command)
  } catch (const std::exception& error) {
    fuzz::unexpected("decode", error);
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
