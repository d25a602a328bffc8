// Frames 2..N of the same size must not touch the heap: a replaced global operator new counts
// every allocation made while counting is switched on.

#include <gtest/gtest.h>

#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"
#include "support/synthetic.hpp"

#include "support/allocation_counter.hpp"

namespace fieldline {
namespace {

TEST(NoAllocation, CountingWorks) {
  counting = true;
  allocations = 0;
  auto* probe = new int(3);
  counting = false;
  delete probe;
  EXPECT_EQ(allocations.load(), 1);
}

TEST(NoAllocation, PaperModeFramesAfterTheFirstAllocateNothing) {
  // Frames differ (noise, rectangles, colour) but share a size. Buffers grow to the largest
  // frame seen, so the warm-up shows the detector each kind once; then nothing may allocate.
  std::vector<Image> frames;
  frames.push_back(test::noise_image(320, 200, 1));
  for (int i = 0; i < 10; ++i) frames.push_back(test::rectangle_image(320, 200, 20 + i, 30, 250 - i, 150, 40, 220));
  frames.push_back(test::noise_image(320, 200, 2));
  PaperDetector detector;
  PaperResult result;
  for (const Image& frame : frames) detector.detect(frame.view(), result);
  Image colour(320, 200, PixelFormat::rgb8, 90);
  detector.detect(colour.view(), result);  // sizes the grey buffer too
  counting = true;
  allocations = 0;
  for (int round = 0; round < 3; ++round) {
    for (const Image& frame : frames) detector.detect(frame.view(), result);
    detector.detect(colour.view(), result);
  }
  counting = false;
  EXPECT_EQ(allocations.load(), 0);
}

TEST(NoAllocation, RobustModeFramesAfterTheFirstAllocateNothing) {
  // Green frames with white lines at several positions, and a noisy one; colour and grey.
  std::vector<Image> frames;
  for (int i = 0; i < 6; ++i) {
    Image frame(320, 200, PixelFormat::rgb8);
    for (int y = 0; y < 200; ++y)
      for (int x = 0; x < 320; ++x) {
        std::uint8_t* p = frame.row(y) + 3 * x;
        const bool line = std::abs(y - (40 + 20 * i)) <= 2 || std::abs(x - (50 + 30 * i) - y / 3) <= 2;
        p[0] = line ? 230 : 40, p[1] = line ? 230 : 130, p[2] = line ? 230 : 45;
      }
    frames.push_back(std::move(frame));
  }
  Image noise = test::noise_image(320, 200, 5);
  RobustDetector detector;
  RobustResult result;
  for (const Image& frame : frames) detector.detect(frame.view(), result);
  detector.detect(noise.view(), result);
  for (const Image& frame : frames) detector.detect(frame.view(), result);  // back to colour
  counting = true;
  allocations = 0;
  for (int round = 0; round < 3; ++round) {
    for (const Image& frame : frames) detector.detect(frame.view(), result);
  }
  counting = false;
  EXPECT_EQ(allocations.load(), 0);
}

}  // namespace
}  // namespace fieldline
