// Frames 2..N of the same size must not touch the heap: a replaced global operator new counts
// every allocation made while counting is switched on. Both detectors, in every pixel format:
// grey8, rgb8, bgr8, yuyv8, rgba8, bgra8 and uyvy8.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"
#include "support/synthetic.hpp"

#include "support/allocation_counter.hpp"

namespace fieldline {
namespace {

constexpr PixelFormat kAllFormats[] = {PixelFormat::grey8, PixelFormat::rgb8,  PixelFormat::bgr8, PixelFormat::yuyv8,
                                       PixelFormat::rgba8, PixelFormat::bgra8, PixelFormat::uyvy8};

// `frames` (rgb8), each in every pixel format.
std::vector<Image> in_every_format(const std::vector<Image>& frames) {
  std::vector<Image> out;
  for (const Image& frame : frames)
    for (PixelFormat format : kAllFormats) out.push_back(test::in_format(frame, format));
  return out;
}

// The warm-up shows the detector every frame once; then three rounds of them must not allocate.
// Returns the allocations counted, and the formats seen (so that the test can check it covered all).
template <typename Detector, typename Result>
long long allocations_after_warm_up(Detector& detector, Result& result, const std::vector<Image>& frames,
                                    std::vector<PixelFormat>& formats) {
  for (const Image& frame : frames) detector.detect(frame.view(), result);
  counting = true;
  allocations = 0;
  for (int round = 0; round < 3; ++round) {
    for (const Image& frame : frames) detector.detect(frame.view(), result);
  }
  counting = false;
  formats.clear();
  for (const Image& frame : frames)
    if (std::find(formats.begin(), formats.end(), frame.format()) == formats.end()) formats.push_back(frame.format());
  return allocations.load();
}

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
  // And a ring (the centre circle seen from above): chains of chords, an ellipse hypothesis, its
  // growth by single chords and the arc pieces size the features stage's buffers.
  Image ring(320, 200, PixelFormat::rgb8);
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 320; ++x) {
      std::uint8_t* p = ring.row(y) + 3 * x;
      const double u = (x - 160.0) / 110, v = (y - 100.0) / 70;
      const bool line = std::abs(std::sqrt(u * u + v * v) - 1) * 80 <= 2;
      p[0] = line ? 230 : 40, p[1] = line ? 230 : 130, p[2] = line ? 230 : 45;
    }
  Image noise = test::noise_image(320, 200, 5);
  RobustDetector detector;
  RobustResult result;
  detector.detect(ring.view(), result);
  ASSERT_EQ(result.features.ellipses.size(), 1u);  // else the features stage's buffers go untested
  frames.push_back(std::move(ring));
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

// Colour frames with white lines on green at several positions (they have segments, candidates
// and a boundary, which size most buffers), and a noisy one.
std::vector<Image> line_frames() {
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
  const Image noise = test::noise_image(320, 200, 7);
  Image colour_noise(320, 200, PixelFormat::rgb8);
  for (int y = 0; y < 200; ++y)
    for (int x = 0; x < 320; ++x)
      for (int c = 0; c < 3; ++c) colour_noise.row(y)[3 * x + c] = noise.row(y)[(x + 97 * c) % 320];
  frames.push_back(std::move(colour_noise));
  return frames;
}

TEST(NoAllocation, PaperModeInEveryPixelFormat) {
  PaperDetector detector;
  PaperResult result;
  std::vector<PixelFormat> formats;
  EXPECT_EQ(allocations_after_warm_up(detector, result, in_every_format(line_frames()), formats), 0);
  EXPECT_EQ(formats.size(), std::size(kAllFormats));
}

TEST(NoAllocation, RobustModeInEveryPixelFormat) {
  // The default, and with the rejected candidates recorded (the CLI's setting).
  for (const bool record : {false, true}) {
    RobustParams params;
    params.stripes.record_rejected = record;
    RobustDetector detector(params);
    RobustResult result;
    std::vector<PixelFormat> formats;
    EXPECT_EQ(allocations_after_warm_up(detector, result, in_every_format(line_frames()), formats), 0) << record;
    EXPECT_EQ(formats.size(), std::size(kAllFormats));
    if (record) {
      EXPECT_FALSE(result.rejected.empty());
    }
  }
}

TEST(NoAllocation, EachFormatOnItsOwn) {
  // A detector that only ever sees one format (a camera's) allocates nothing after its first frames.
  for (PixelFormat format : kAllFormats) {
    std::vector<Image> frames;
    for (const Image& frame : line_frames()) frames.push_back(test::in_format(frame, format));
    std::vector<PixelFormat> formats;
    PaperDetector paper;
    PaperResult paper_result;
    EXPECT_EQ(allocations_after_warm_up(paper, paper_result, frames, formats), 0) << "paper, format " << int(format);
    RobustDetector robust;
    RobustResult robust_result;
    EXPECT_EQ(allocations_after_warm_up(robust, robust_result, frames, formats), 0) << "robust, format " << int(format);
    EXPECT_EQ(formats, std::vector<PixelFormat>{format});
  }
}

}  // namespace
}  // namespace fieldline
