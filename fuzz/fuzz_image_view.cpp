// Raw ImageViews: width, height, stride and format from the first bytes, pixels from the rest.
// A view the buffer cannot hold is the caller's bug (not checkable), so it is skipped; every
// other view must be either refused by validate_image (std::invalid_argument) or detected.
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldline;
  if (size < 7) return 0;
  const int width = data[0] | (data[1] & 0x3) << 8;   // 0..1023
  const int height = data[2] | (data[3] & 0x3) << 8;  // 0..1023
  const int padding = data[4] % 16;
  const auto format = static_cast<PixelFormat>(data[5] % 8);  // 0..6: grey8 .. uyvy8, 7 = outside the enum
  const std::uint8_t* pixels = data + 7;
  const std::size_t bytes = size - 7;
  int bpp = 3;
  try {
    bpp = bytes_per_pixel(format);
  } catch (const std::invalid_argument&) {
    bpp = 3;  // validate_image must refuse it below
  }
  const std::ptrdiff_t stride = static_cast<std::ptrdiff_t>(width) * bpp + padding - (data[6] & 1 ? 1 : 0);
  if (width > 0 && height > 0 &&
      static_cast<long long>(height - 1) * stride + static_cast<long long>(width) * bpp >
          static_cast<long long>(bytes)) {
    return 0;
  }
  // Raw fields, not ImageView::from: its stride 0 means packed, and a zero stride must be refused.
  const ImageView view{bytes > 0 ? pixels : nullptr, width, height, stride, format};
  try {
    validate_image(view);
  } catch (const std::invalid_argument&) {
    return 0;
  } catch (const std::exception& error) {
    fuzz::unexpected("validate_image", error);
  }
  try {
    static PaperDetector paper;
    static PaperResult paper_result;
    paper.detect(view, paper_result);
    static RobustDetector robust;
    static RobustResult robust_result;
    robust.detect(view, robust_result);
  } catch (const std::invalid_argument&) {
    // Documented refusals for a valid view (e.g. a format a mode does not read).
  } catch (const std::exception& error) {
    fuzz::unexpected("detect", error);
  }
  return 0;
}
