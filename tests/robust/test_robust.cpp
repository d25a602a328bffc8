#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "fieldline/robust_detector.hpp"
#include "fieldline/truth/scoring.hpp"
#include "fieldline/truth/suite.hpp"
#include "robust_stages.hpp"  // src/robust: the stages' free functions

namespace fieldline {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint8_t kCarpet[3] = {40, 130, 45};
constexpr std::uint8_t kWhite[3] = {230, 232, 228};

// A green carpet; `paint(x, y)` returns the share of white in the pixel (0..1).
template <typename Paint>
Image field_image(int width, int height, Paint paint, double contrast = 1.0) {
  Image image(width, height, PixelFormat::rgb8);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double w = std::clamp(paint(x, y), 0.0, 1.0);
      std::uint8_t* p = image.row(y) + 3 * x;
      for (int c = 0; c < 3; ++c) {
        const double value = kCarpet[c] + w * (kWhite[c] - kCarpet[c]);
        p[c] = static_cast<std::uint8_t>(std::lround(contrast * value));
      }
    }
  }
  return image;
}

// Coverage of pixel [v - 0.5, v + 0.5] by the band [centre - half, centre + half].
double coverage(double v, double centre, double half) {
  return std::max(0.0, std::min(v + 0.5, centre + half) - std::max(v - 0.5, centre - half));
}

// Distance from a point to the line through a and b.
double line_distance(SubpixelPoint p, double ax, double ay, double bx, double by) {
  const double dx = bx - ax, dy = by - ay;
  return std::abs((p.x - ax) * dy - (p.y - ay) * dx) / std::hypot(dx, dy);
}

// With the rejected candidates recorded (stripes.record_rejected), which several tests read.
RobustResult detect(const Image& image, RobustParams params = {}) {
  params.stripes.record_rejected = true;
  RobustDetector detector(params);
  RobustResult result;
  detector.detect(image.view(), result);
  return result;
}

// The rows of a result's segments (their midpoints' y, rounded), sorted.
std::vector<int> segment_rows(const RobustResult& result) {
  std::vector<int> rows;
  for (const RobustSegment& s : result.segments)
    rows.push_back(static_cast<int>(std::lround(0.5 * (s.start.y + s.end.y))));
  std::sort(rows.begin(), rows.end());
  return rows;
}

// Whether a candidate within 1.5 px of row `y` was rejected for `reason`.
// Paints the colour image's rectangle [x0, x1) x [y0, y1) one grey level (a robot, a shadow).
void paint_grey(Image& image, int x0, int x1, int y0, int y1, std::uint8_t level) {
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      std::uint8_t* p = image.row(y) + 3 * x;
      p[0] = p[1] = p[2] = level;
    }
}

bool rejected_near_row(const RobustResult& result, RejectReason reason, double y) {
  for (const RejectedCandidate& r : result.rejected)
    if (r.reason == reason && std::abs(r.at.y - y) < 1.5) return true;
  return false;
}

TEST(Stripes, WidthAndSubPixelCentreOfAHorizontalLine) {
  // A 5 px line with its centre at y = 32.3, anti-aliased: the stripe's edges are the gradient
  // peaks, and its centre their midpoint.
  const Image image = field_image(160, 80, [](int, int y) { return coverage(y, 32.3, 2.5); });
  const RobustResult result = detect(image);
  ASSERT_FALSE(result.candidates.empty());
  for (const LineCandidate& c : result.candidates) {
    EXPECT_NEAR(c.at.y, 32.3, 0.25) << c.at.x;
    EXPECT_NEAR(c.width, 5.0, 0.5);
    EXPECT_NEAR(std::abs(c.dx), 1.0, 0.02);  // the line runs along x
  }
  ASSERT_EQ(result.segments.size(), 1u);
  const RobustSegment& s = result.segments[0];
  EXPECT_NEAR(s.start.y, 32.3, 0.25);
  EXPECT_NEAR(s.end.y, 32.3, 0.25);
  EXPECT_NEAR(s.width, 5.0, 0.5);
  EXPECT_GT(std::abs(s.end.x - s.start.x), 140);  // nearly the whole width
  EXPECT_GT(s.confidence, 0.7);
  EXPECT_LE(s.confidence, 1.0);
}

// The SIMD skips' oracle lines: values within `spread` of 128, each repeated `run` times (equal
// neighbours give equal gradients, the ties of the peak test).
void fill_random_line(std::mt19937& random, int spread, int run, std::vector<std::uint8_t>& y) {
  for (std::size_t k = 0; k < y.size(); ++k)
    y[k] = k % static_cast<std::size_t>(run) == 0
               ? static_cast<std::uint8_t>(128 + static_cast<int>(random() % spread) - spread / 2)
               : y[k - 1];
}

TEST(Stripes, VectorisedPeakSkipMatchesTheScalarLoop) {
  // next_rising_peak tests sixteen positions at a time; the plain loop is its oracle, on random
  // lines (fixed seed) with every span, triggers around and beyond the bytes' range (negative ones
  // take the scalar loop), flat runs (ties between neighbours) and ragged ends.
  std::mt19937 random(17);
  std::vector<std::uint8_t> y(300);
  int hits = 0, beyond_first_block = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const int spread = 1 + static_cast<int>(random() % 255);
    const int run = 1 + static_cast<int>(random() % 3);  // values repeat in runs: equal gradients
    fill_random_line(random, spread, run, y);
    const int span = 1 + static_cast<int>(random() % 4);
    const int trigger = static_cast<int>(random() % 120) - 10 + (trial % 50 == 0 ? 200 : 0);
    const int from = span + 1 + static_cast<int>(random() % 40);
    const int end = from + static_cast<int>(random() % (y.size() - 2 * span - 2 - from));
    const auto gradient = [&](int i) { return int{y[i + span]} - int{y[i - span]}; };
    int expected = from;
    while (expected < end && !(gradient(expected) > trigger && gradient(expected) >= gradient(expected - 1) &&
                               gradient(expected) > gradient(expected + 1)))
      ++expected;
    hits += expected < end;
    beyond_first_block += expected < end && expected >= from + 16;
    // On a copy of exactly the documented extent, y[0, end + span]: the sanitizer build catches
    // a read past it.
    const std::vector<std::uint8_t> exact(y.begin(), y.begin() + end + span + 1);
    ASSERT_EQ(robust::next_rising_peak(exact.data(), from, end, span, trigger), expected)
        << "trial " << trial << " span " << span << " trigger " << trigger;
  }
  EXPECT_GT(hits, 1000);  // both outcomes are exercised
  EXPECT_LT(hits, 3900);
  EXPECT_GT(beyond_first_block, 300);  // and peaks after the first sixteen positions (393)
}

TEST(Stripes, VectorisedFallSkipMatchesTheScalarLoop) {
  // next_fall_or_stronger_rise, the falling-edge search's skip, against the plain loop: random
  // lines (fixed seed), every span, thresholds inside, at and beyond 0..255, ragged ends.
  std::mt19937 random(29);
  std::vector<std::uint8_t> y(300);
  int hits = 0, beyond_first_block = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const int spread = 1 + static_cast<int>(random() % 255);
    fill_random_line(random, spread, 1, y);
    const int span = 1 + static_cast<int>(random() % 4);
    const int fall_trigger = static_cast<int>(random() % 300) - 10;
    const int rise = static_cast<int>(random() % 300) - 10;
    const int from = span + static_cast<int>(random() % 40);
    const int end = from + static_cast<int>(random() % (y.size() - 2 * span - from));
    int expected = from;
    const auto gradient = [&](int j) { return int{y[j + span]} - int{y[j - span]}; };
    while (expected < end && gradient(expected) >= -std::max(0, fall_trigger) &&
           gradient(expected) <= std::max(0, rise))
      ++expected;
    hits += expected < end;
    beyond_first_block += expected < end && expected >= from + 16;
    // On a copy of exactly the documented extent, y[0, end + span).
    const std::vector<std::uint8_t> exact(y.begin(), y.begin() + end + span);
    ASSERT_EQ(robust::next_fall_or_stronger_rise(exact.data(), from, end, span, fall_trigger, rise), expected)
        << "trial " << trial << " span " << span << " fall " << fall_trigger << " rise " << rise;
  }
  EXPECT_GT(beyond_first_block, 200);  // and after the first sixteen positions (310)
  EXPECT_GT(hits, 1000);               // both outcomes are exercised
  EXPECT_LT(hits, 3900);
}

TEST(Stripes, AStripeEndingAtTheSearchLimitIsFoundOnePastItIsTooWide) {
  // find_stripes on one row of a grey image with a vertical stripe of grey 200 on 50, no
  // smoothing. By hand, with edge span 2: the rising edge's peak is at i = 21 (the last of the
  // plateau g = 150 at 18..21 for a step at x = 20) and the falling edge's valley at 21 + w for a
  // stripe of w pixels. A width rule of 10 px (no wide search) puts the search limit at
  // i + ceil(10) + 1 = 32: w = 11 ends there and is found with width 11; w = 12 ends one past it.
  // w = 16 with a notch of 195 at x = 34 has a weak valley (g = -5, above -trigger) exactly at
  // the limit: not a falling edge, so still too wide.
  struct Case {
    int width, notch;
  };
  for (const Case c : {Case{11, -1}, Case{12, -1}, Case{16, 34}}) {
    Image image(64, 8, PixelFormat::grey8, 50);
    for (int y = 0; y < 8; ++y) {
      for (int x = 20; x < 20 + c.width; ++x) image.row(y)[x] = 200;
      if (c.notch >= 0) image.row(y)[c.notch] = 195;
    }
    ScanLineParams scan;
    scan.row_spacing = 4;
    ScanLines lines;
    make_scan_lines(image.view(), scan, lines);
    int row_scan = 0;
    while (lines.vertical[static_cast<std::size_t>(row_scan)]) ++row_scan;
    ASSERT_EQ(lines.begin[static_cast<std::size_t>(row_scan) + 1] - lines.begin[static_cast<std::size_t>(row_scan)],
              64u);
    const int row = lines.start[static_cast<std::size_t>(row_scan)].y;
    StripeParams params;
    params.edge_span = 2;
    params.max_width_by_row.assign(8, 10.0);
    params.record_rejected = true;
    robust::CarpetStats carpet;
    carpet.trigger = 20;
    const std::vector<float> no_boundary;
    const ImageView view = image.view();
    const robust::StripeContext context{&view, &lines, &params, &carpet, &no_boundary, 0.0, nullptr};
    std::vector<LineCandidate> candidates;
    std::vector<RejectedCandidate> rejected;
    robust::find_stripes(context, row_scan, image.row(row), 64, candidates, rejected);
    if (c.width == 11) {
      ASSERT_EQ(candidates.size(), 1u);
      EXPECT_DOUBLE_EQ(candidates[0].width, 11.0);  // parabola offsets of -0.5 at both plateaus
      EXPECT_TRUE(rejected.empty());
    } else {
      EXPECT_TRUE(candidates.empty()) << "width " << c.width;
      ASSERT_EQ(rejected.size(), 1u) << "width " << c.width;
      EXPECT_EQ(rejected[0].reason, RejectReason::too_wide);
    }
  }
}

TEST(Stripes, FloorAndCeilToIntAreTheLibrarys) {
  // By hand: halves, integers, and both sides of zero.
  EXPECT_EQ(robust::floor_to_int(2.0), 2);
  EXPECT_EQ(robust::ceil_to_int(2.0), 2);
  EXPECT_EQ(robust::floor_to_int(2.3), 2);
  EXPECT_EQ(robust::ceil_to_int(2.3), 3);
  EXPECT_EQ(robust::floor_to_int(-0.3), -1);
  EXPECT_EQ(robust::ceil_to_int(-0.3), 0);
  EXPECT_EQ(robust::floor_to_int(-1.0), -1);
  EXPECT_EQ(robust::ceil_to_int(-1.5), -1);
  // And std::floor / std::ceil as the oracle on a sweep through fractions near the integers.
  for (int k = -4000; k <= 4000; ++k) {
    const double x = k * 0.0625 + (k % 3) * 1e-9;
    ASSERT_EQ(robust::floor_to_int(x), static_cast<int>(std::floor(x))) << x;
    ASSERT_EQ(robust::ceil_to_int(x), static_cast<int>(std::ceil(x))) << x;
  }
}

TEST(Smoothing, BoxMeanByHand) {
  // Radius 1 on the first five samples, 0 (unchanged) on the rest; windows are cut at the ends.
  std::vector<std::uint8_t> y = {0, 0, 0, 90, 0, 0, 90, 10};
  const std::vector<std::uint8_t> radius = {1, 1, 1, 1, 1, 0, 0, 0};
  std::vector<std::uint8_t> scratch(y.size());
  robust::smooth_box(y.data(), static_cast<int>(y.size()), radius.data(), scratch.data());
  EXPECT_EQ(y, (std::vector<std::uint8_t>{0, 0, 30, 30, 30, 0, 90, 10}));
  // The last sample of a line with radius 2: the mean of the three samples inside the window.
  std::vector<std::uint8_t> z = {10, 20, 30, 40, 51};
  const std::vector<std::uint8_t> two(z.size(), 2);
  robust::smooth_box(z.data(), 5, two.data(), scratch.data());
  EXPECT_EQ(z, (std::vector<std::uint8_t>{20, 25, 30, 35, 40}));  // (30 + 40 + 51) / 3 = 40.3
}

TEST(Smoothing, BoxMeanMatchesTheRoundedDivision) {
  // The fixed-point interior against sum / n rounded, on random lines with random radius runs.
  std::mt19937 random(5);
  for (int trial = 0; trial < 500; ++trial) {
    const int count = 2 + static_cast<int>(random() % 200);
    std::vector<std::uint8_t> y(static_cast<std::size_t>(count)), radius(static_cast<std::size_t>(count));
    for (std::uint8_t& v : y) v = static_cast<std::uint8_t>(random() % 256);
    for (int i = 0; i < count;) {
      const int run = 1 + static_cast<int>(random() % 30);
      const auto r = static_cast<std::uint8_t>(random() % (robust::kMaxBoxRadius + 1));
      for (int k = i; k < std::min(count, i + run); ++k) radius[static_cast<std::size_t>(k)] = r;
      i += run;
    }
    std::vector<std::uint8_t> expected = y, scratch(y.size());
    for (int i = 0; i < count; ++i) {
      const int r = radius[static_cast<std::size_t>(i)];
      const int lo = std::max(0, i - r), hi = std::min(count - 1, i + r), n = hi - lo + 1;
      int sum = 0;
      for (int k = lo; k <= hi; ++k) sum += y[static_cast<std::size_t>(k)];
      expected[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>((sum + n / 2) / n);
    }
    robust::smooth_box(y.data(), count, radius.data(), scratch.data());
    ASSERT_EQ(y, expected) << "trial " << trial;
  }
}

TEST(Stripes, ColumnsSampledEverySecondRowMeasureWidthsInPixels) {
  const Image image = field_image(160, 80, [](int, int y) { return coverage(y, 40.0, 3.5); });  // 7 px wide
  RobustParams params;
  params.scan.column_step = 2;
  const RobustResult result = detect(image, params);
  ASSERT_EQ(result.segments.size(), 1u);
  EXPECT_NEAR(result.segments[0].start.y, 40.0, 0.6);
  EXPECT_NEAR(result.segments[0].width, 7.0, 1.5);
  params.scan.column_step = 5;
  EXPECT_THROW(validate(params), std::invalid_argument);
}

TEST(Stripes, AWornLineIsOneStripeNotTwo) {
  // A 14 px line near the bottom whose paint is worn in the middle: a 3 px band at 45 % white.
  // Its inner edges are weaker than half its outer ones, so the falling edge at the far side ends
  // the stripe (fall_fraction 0.5). Without that rule the dip ends each stripe early, its worn
  // side is not green, and the line is lost.
  const auto paint = [](int, int y) {
    const double line = coverage(y, 100.0, 7.0);
    return line - 0.55 * coverage(y, 100.0, 1.5);
  };
  const Image image = field_image(200, 140, paint);
  const RobustResult result = detect(image);
  ASSERT_FALSE(result.candidates.empty());
  for (const LineCandidate& c : result.candidates) {
    EXPECT_NEAR(c.at.y, 100.0, 0.5) << c.at.x;
    EXPECT_NEAR(c.width, 14.0, 1.0) << c.at.x;
  }
  RobustParams first_valley;
  first_valley.stripes.fall_fraction = 0;
  first_valley.stripes.box_radius_fraction = 0;  // the box would blur the dip away
  const RobustResult split = detect(image, first_valley);
  EXPECT_TRUE(split.candidates.empty());
  ASSERT_FALSE(split.rejected.empty());
  for (const RejectedCandidate& r : split.rejected) EXPECT_EQ(r.reason, RejectReason::sides_not_green);
}

TEST(Stripes, ScanSignalOfEachFormatByHand) {
  // min(R, G, B) whatever the channel order; luma by BT.601; YUYV through its RGB.
  const std::uint8_t rgb[3] = {200, 90, 30}, bgr[3] = {30, 90, 200};
  EXPECT_EQ(signal_at(rgb, 0, 0, PixelFormat::rgb8, ScanSignal::min_channel), 30);
  EXPECT_EQ(signal_at(bgr, 0, 0, PixelFormat::bgr8, ScanSignal::min_channel), 30);
  EXPECT_EQ(signal_at(rgb, 0, 0, PixelFormat::rgb8, ScanSignal::luma), (77 * 200 + 150 * 90 + 29 * 30 + 128) >> 8);
  EXPECT_EQ(signal_at(bgr, 0, 0, PixelFormat::bgr8, ScanSignal::luma), (77 * 200 + 150 * 90 + 29 * 30 + 128) >> 8);
  const std::uint8_t grey[1] = {77};
  EXPECT_EQ(signal_at(grey, 0, 0, PixelFormat::grey8, ScanSignal::min_channel), 77);
  // Y0 U Y1 V with neutral chroma: grey, so min(R, G, B) is Y itself (within the conversion's rounding).
  const std::uint8_t yuyv[4] = {120, 128, 60, 128};
  EXPECT_NEAR(signal_at(yuyv, 0, 0, PixelFormat::yuyv8, ScanSignal::min_channel), 120, 1);
  EXPECT_NEAR(signal_at(yuyv, 2, 1, PixelFormat::yuyv8, ScanSignal::min_channel), 60, 1);
  EXPECT_EQ(signal_at(yuyv, 2, 1, PixelFormat::yuyv8, ScanSignal::luma), 60);
  // Four bytes per pixel: alpha (here 0 and 255, the extremes) is ignored.
  const std::uint8_t rgba[4] = {200, 90, 30, 0}, bgra[4] = {30, 90, 200, 255};
  EXPECT_EQ(signal_at(rgba, 0, 0, PixelFormat::rgba8, ScanSignal::min_channel), 30);
  EXPECT_EQ(signal_at(bgra, 0, 0, PixelFormat::bgra8, ScanSignal::min_channel), 30);
  EXPECT_EQ(signal_at(rgba, 0, 0, PixelFormat::rgba8, ScanSignal::luma), (77 * 200 + 150 * 90 + 29 * 30 + 128) >> 8);
  EXPECT_EQ(signal_at(bgra, 0, 0, PixelFormat::bgra8, ScanSignal::luma), (77 * 200 + 150 * 90 + 29 * 30 + 128) >> 8);
  // U Y0 V Y1: the same pair as yuyv above, its bytes reordered.
  const std::uint8_t uyvy[4] = {128, 120, 128, 60};
  EXPECT_EQ(signal_at(uyvy, 0, 0, PixelFormat::uyvy8, ScanSignal::min_channel),
            signal_at(yuyv, 0, 0, PixelFormat::yuyv8, ScanSignal::min_channel));
  EXPECT_EQ(signal_at(uyvy, 2, 1, PixelFormat::uyvy8, ScanSignal::min_channel),
            signal_at(yuyv, 2, 1, PixelFormat::yuyv8, ScanSignal::min_channel));
  EXPECT_EQ(signal_at(uyvy, 0, 0, PixelFormat::uyvy8, ScanSignal::luma), 120);
  EXPECT_EQ(signal_at(uyvy, 2, 1, PixelFormat::uyvy8, ScanSignal::luma), 60);
  // Colour: a red pixel's chroma and greenness in every colour format.
  const std::uint8_t red_rgba[4] = {220, 20, 30, 7}, red_bgra[4] = {30, 20, 220, 7};
  const PixelColour c = read_colour(red_rgba, 0, 0, PixelFormat::rgba8);
  EXPECT_EQ(c.chroma, 200);
  EXPECT_EQ(c.greenness, 20 - 220);
  EXPECT_EQ(read_colour(red_bgra, 0, 0, PixelFormat::bgra8).greenness, c.greenness);
  const std::uint8_t yuyv_red[4] = {80, 90, 82, 240}, uyvy_red[4] = {90, 80, 240, 82};
  for (int x = 0; x < 2; ++x) {
    const PixelColour a = read_colour(yuyv_red, 2 * x, x, PixelFormat::yuyv8),
                      b = read_colour(uyvy_red, 2 * x, x, PixelFormat::uyvy8);
    EXPECT_EQ(a.luma, b.luma);
    EXPECT_EQ(a.chroma, b.chroma);
    EXPECT_EQ(a.greenness, b.greenness);
    EXPECT_LT(b.greenness, -50);  // red
  }
}

TEST(Stripes, YuyvMinChannelIsExactlyTheMinimumOfTheConvertedChannels) {
  // clamp(Y + m(U, V)) against min(R, G, B) of yuv_to_rgb, for every chroma pair and a spread of
  // Y; and the vectorised row and column helpers against the per-pixel function.
  for (int u = 0; u < 256; ++u) {
    for (int v = 0; v < 256; ++v) {
      for (int y : {0, 1, 17, 64, 128, 200, 254, 255}) {
        std::uint8_t r, g, b;
        yuv_to_rgb(y, u, v, r, g, b);
        ASSERT_EQ(clamp_byte(y + yuv_min_offset(u, v)), min_channel(r, g, b)) << y << " " << u << " " << v;
      }
    }
  }
  std::mt19937 random(3);
  std::vector<std::uint8_t> row(2 * 64), out(64), u(64), v(64);
  for (std::uint8_t& byte : row) byte = static_cast<std::uint8_t>(random() % 256);
  robust::yuyv_row_min_channel(row.data(), out.data(), 64);
  std::vector<std::int16_t> m(32);
  for (std::size_t pair = 0; pair < 32; ++pair) {
    u[pair] = row[4 * pair + 1];  // Y0 U Y1 V
    v[pair] = row[4 * pair + 3];
  }
  robust::yuv_min_offsets(u.data(), v.data(), m.data(), 32);
  for (int x = 0; x < 64; ++x) {
    const std::uint8_t expected = signal_at(row.data(), 2 * x, x, PixelFormat::yuyv8, ScanSignal::min_channel);
    EXPECT_EQ(out[static_cast<std::size_t>(x)], expected) << x;
    EXPECT_EQ(m[static_cast<std::size_t>(x / 2)], yuv_min_offset(row[static_cast<std::size_t>(4 * (x / 2) + 1)],
                                                                 row[static_cast<std::size_t>(4 * (x / 2) + 3)]));
  }
  // The same bytes read as UYVY, by the row helper and per pixel.
  robust::uyvy_row_min_channel(row.data(), out.data(), 64);
  for (int x = 0; x < 64; ++x) {
    EXPECT_EQ(out[static_cast<std::size_t>(x)],
              signal_at(row.data(), 2 * x, x, PixelFormat::uyvy8, ScanSignal::min_channel))
        << x;
  }
  // And the four-byte helpers against the per-pixel function.
  std::vector<std::uint8_t> row4(4 * 48), out4(48);
  for (std::uint8_t& byte : row4) byte = static_cast<std::uint8_t>(random() % 256);
  robust::row4_min_channel(row4.data(), out4.data(), 48);
  for (int x = 0; x < 48; ++x)
    EXPECT_EQ(out4[x], signal_at(row4.data(), 4 * x, x, PixelFormat::rgba8, ScanSignal::min_channel));
  robust::rgba_row_luma(row4.data(), out4.data(), 48);
  for (int x = 0; x < 48; ++x)
    EXPECT_EQ(out4[x], signal_at(row4.data(), 4 * x, x, PixelFormat::rgba8, ScanSignal::luma));
  robust::bgra_row_luma(row4.data(), out4.data(), 48);
  for (int x = 0; x < 48; ++x)
    EXPECT_EQ(out4[x], signal_at(row4.data(), 4 * x, x, PixelFormat::bgra8, ScanSignal::luma));
}

TEST(Stripes, ALineOnSunlitTexturedGrassIsFoundInMinChannel) {
  // Sun-lit grass whose blades vary in green by +-60 (fixed seed) and a pale line across it,
  // (200, 215, 200): in luma the blades' texture (+-35) drowns the line's contrast (25); in
  // min(R, G, B) the grass is flat at its blue and the line stands 90 above it.
  const auto render = [] {
    std::mt19937 random(11);
    Image image(240, 160, PixelFormat::rgb8);
    for (int y = 0; y < image.height(); ++y) {
      for (int x = 0; x < image.width(); ++x) {
        const double w = coverage(y, 90.0, 3.0);
        const int blade = static_cast<int>(random() % 120) - 60;
        const int r = 150, g = std::clamp(215 + blade, 0, 255), b = 110;
        std::uint8_t* p = image.row(y) + 3 * x;
        p[0] = static_cast<std::uint8_t>(std::lround(r + w * (200 - r)));
        p[1] = static_cast<std::uint8_t>(std::lround(g + w * (215 - g)));
        p[2] = static_cast<std::uint8_t>(std::lround(b + w * (200 - b)));
      }
    }
    return image;
  };
  const Image image = render();
  const RobustResult result = detect(image);
  ASSERT_EQ(result.segments.size(), 1u);
  const RobustSegment& s = result.segments[0];
  EXPECT_NEAR(s.start.y, 90.0, 1.0);
  EXPECT_NEAR(s.end.y, 90.0, 1.0);
  EXPECT_GT(std::abs(s.end.x - s.start.x), 200);
  RobustParams luma;
  luma.stripes.signal = ScanSignal::luma;
  EXPECT_TRUE(detect(image, luma).segments.empty());
}

TEST(Stripes, StepsWideBandsAndGreenStripesAreNotLines) {
  // A bright step (a sun patch's edge), a band wider than any line, and a bright *green* stripe.
  Image image = field_image(160, 120, [](int, int y) { return y >= 100 ? 1.0 : 0.0; });
  for (int y = 10; y < 70; ++y)
    for (int x = 0; x < 160; ++x) {
      std::uint8_t* p = image.row(y) + 3 * x;
      if (y < 20) p[0] = 76, p[1] = 240, p[2] = 80;  // sun-lit carpet: brighter, greener
    }
  const RobustResult result = detect(image);
  EXPECT_TRUE(result.segments.empty());
  bool not_white = false;
  for (const RejectedCandidate& r : result.rejected) not_white = not_white || r.reason == RejectReason::not_white;
  EXPECT_TRUE(not_white);
}

TEST(Stripes, ABrighterBandOfTheCarpetIsNotALineButALineWithSubsampledChromaIs) {
  // Carpet (60, 150, 60): greenness 90, chroma 90. Rows 40..45: a band mowed the other way, the
  // carpet x 1.25 (75, 188, 75): greenness 113, chroma 113, which the chroma test lets through
  // (at most 1.2 x 90 + 8 = 116) and the greenness test does not (at most 1.05 x 90 + 4 = 98.5).
  // Rows 80..82: a thin line as a camera that subsamples chroma shows it, the carpet plus 70 in
  // every channel (130, 220, 130): the carpet's chroma and greenness at a higher luma, a line.
  Image image(200, 120, PixelFormat::rgb8);
  for (int y = 0; y < image.height(); ++y)
    for (int x = 0; x < image.width(); ++x) {
      std::uint8_t* p = image.row(y) + 3 * x;
      const bool band = y >= 40 && y < 46, line = y >= 80 && y < 83;
      p[0] = p[2] = band ? 75 : line ? 130 : 60;
      p[1] = band ? 188 : line ? 220 : 150;
    }
  const auto rows_of = [](const RobustResult& result) {
    for (const RobustSegment& s : result.segments) {
      EXPECT_NEAR(s.start.y, s.end.y, 1.0);
      EXPECT_GT(std::abs(s.end.x - s.start.x), 150);
    }
    return segment_rows(result);
  };
  const RobustResult result = detect(image);
  EXPECT_EQ(rows_of(result), std::vector<int>{81});
  EXPECT_TRUE(rejected_near_row(result, RejectReason::not_white, 42.5));
  // Without the greenness test the band is a line too.
  RobustParams without;
  without.stripes.white_greenness_ratio = 10;
  EXPECT_EQ(rows_of(detect(image, without)), (std::vector<int>{43, 81}));
}

TEST(Stripes, TheGreennessTestComparesWithTheGreenerSide) {
  // A line on the edge of a sun band: the sunlit side below (70, 190, 70), greenness 120, the
  // shaded side above (40, 110, 40), greenness 70, and paint mixed with sunlit grass between
  // (120, 210, 120), greenness 90. It is a line: at most 1.05 x 120 + 4 = 130 against the greener
  // side, although it is greener than the shaded side allows (1.05 x 70 + 4 = 77.5). With shade
  // on both sides the same centre is a brighter band of the carpet, not a line.
  const auto image_with = [](bool sunlit_below) {
    Image image(200, 120, PixelFormat::rgb8);
    for (int y = 0; y < image.height(); ++y)
      for (int x = 0; x < image.width(); ++x) {
        std::uint8_t* p = image.row(y) + 3 * x;
        const bool line = y >= 60 && y < 63, sunlit = sunlit_below && y >= 63;
        p[0] = p[2] = line ? 120 : sunlit ? 70 : 40;
        p[1] = line ? 210 : sunlit ? 190 : 110;
      }
    return image;
  };
  const RobustResult edge = detect(image_with(true));
  ASSERT_EQ(edge.segments.size(), 1u);
  EXPECT_NEAR(0.5 * (edge.segments[0].start.y + edge.segments[0].end.y), 61, 1.0);
  EXPECT_GT(std::abs(edge.segments[0].end.x - edge.segments[0].start.x), 150);
  const RobustResult shaded = detect(image_with(false));
  EXPECT_TRUE(shaded.segments.empty());
  EXPECT_TRUE(rejected_near_row(shaded, RejectReason::not_white, 61));
}

TEST(Stripes, TheChromaTestFollowsATintedLight) {
  // Warm light on a dark carpet: the carpet (36, 48, 24), chroma 24 at luma 42, and white paint
  // (200, 170, 130), chroma 70 at luma 174. Per luma the paint is less colourful than the carpet
  // (70 <= 1.2 x 24 / 42 x 174 + 8 = 127), so it is a line; by the sides' chroma alone it would be
  // too colourful (70 > 1.2 x 24 + 8 = 36.8). A yellow stripe as bright, (230, 160, 40), chroma
  // 190 at luma 167, stays not white (190 > 1.2 x 24 / 42 x 167 + 8 = 122).
  const auto image_with = [](std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    Image image(200, 120, PixelFormat::rgb8);
    for (int y = 0; y < image.height(); ++y)
      for (int x = 0; x < image.width(); ++x) {
        std::uint8_t* p = image.row(y) + 3 * x;
        const bool line = y >= 60 && y < 63;
        p[0] = line ? r : 36;
        p[1] = line ? g : 48;
        p[2] = line ? b : 24;
      }
    return image;
  };
  const Image tinted_paint = image_with(200, 170, 130);
  RobustParams per_luma;
  per_luma.stripes.white_chroma_by_luma = true;
  const RobustResult by_luma = detect(tinted_paint, per_luma);
  ASSERT_EQ(by_luma.segments.size(), 1u);
  EXPECT_NEAR(0.5 * (by_luma.segments[0].start.y + by_luma.segments[0].end.y), 61, 1.0);
  EXPECT_GT(std::abs(by_luma.segments[0].end.x - by_luma.segments[0].start.x), 150);
  const RobustResult by_chroma = detect(tinted_paint);  // the default: the sides' chroma as it is
  EXPECT_TRUE(by_chroma.segments.empty());
  EXPECT_TRUE(rejected_near_row(by_chroma, RejectReason::not_white, 61));
  const RobustResult yellow = detect(image_with(230, 160, 40), per_luma);
  EXPECT_TRUE(yellow.segments.empty());
  EXPECT_TRUE(rejected_near_row(yellow, RejectReason::not_white, 61));
}

// Columns only (the rows' spacing is past the image), `spacing` px apart, the first at spacing / 2.
ScanLines columns_only(int width, int height, int spacing) {
  Image image(width, height, PixelFormat::grey8);
  ScanLineParams params;
  params.column_spacing = spacing;
  params.row_spacing = 1000;
  ScanLines made;
  make_scan_lines(image.view(), params, made);
  return made;
}

// One column, bottom to top, 100 rows: the band tests' candidates lie on it, crossing it at right
// angles (LineCandidate's default direction) unless a test says otherwise.
const ScanLines& band_test_lines() {
  static const ScanLines lines = columns_only(2, 100, 2);
  return lines;
}

// A light-band test's candidate on row 50, numbered by its x (its index when added).

void add_band_test_candidate(std::vector<LineCandidate>& candidates, double width, int contrast) {
  LineCandidate c;
  c.at = {static_cast<double>(candidates.size()), 50.0};
  c.width = width;
  c.contrast = contrast;
  candidates.push_back(c);
}

TEST(Stripes, RejectLightBandsByHand) {
  // Height 100, the linear rule 8 px at the top to 12 at the bottom: at row 50, 8 + 4 x 50 / 99 =
  // 10.02 px, so "wide" is over 0.6 x 10.02 = 6.01 px. Contrasts: eight lines of 100 and four
  // others; the paint's contrast (kLightBandPaintQuantile 0.75: index 0.75 x 11 = 8 of the twelve,
  // sorted) is 100, so "faint" is under 0.5 x 100 = 50.
  StripeParams params;
  params.record_rejected = true;
  std::vector<LineCandidate> candidates;
  const auto add = [&](double width, int contrast) { add_band_test_candidate(candidates, width, contrast); };
  for (int i = 0; i < 4; ++i) add(3, 100);
  add(8, 30);    // wide and faint: a band of light
  add(8, 90);    // wide and bright: a near line
  add(3, 20);    // narrow and faint: a far line
  add(6.0, 49);  // faint, just under "wide"
  add(8, 49);    // wide, just under "faint"
  for (int i = 0; i < 3; ++i) add(3, 100);
  std::vector<int> scratch;
  scratch.reserve(candidates.size());
  std::vector<RejectedCandidate> rejected;
  robust::reject_light_bands(band_test_lines(), 100, params, scratch, candidates, rejected);
  std::vector<double> kept;
  for (const LineCandidate& c : candidates) kept.push_back(c.at.x);
  EXPECT_EQ(kept, (std::vector<double>{0, 1, 2, 3, 5, 6, 7, 9, 10, 11}));  // in their order
  ASSERT_EQ(rejected.size(), 2u);
  EXPECT_EQ(rejected[0].at.x, 4);
  EXPECT_EQ(rejected[1].at.x, 8);
  for (const RejectedCandidate& r : rejected) EXPECT_EQ(r.reason, RejectReason::light_band);
  // Off, and with too few candidates for a quartile: nothing is rejected. The band of light goes
  // back in first, so that "off" has something to keep.
  candidates.push_back(candidates[0]);
  candidates.back().at.x = 4, candidates.back().width = 8, candidates.back().contrast = 30;
  params.light_band_contrast_ratio = 0;
  robust::reject_light_bands(band_test_lines(), 100, params, scratch, candidates, rejected);
  EXPECT_EQ(candidates.size(), 11u);
  EXPECT_EQ(rejected.size(), 2u);
  params.light_band_contrast_ratio = 0.5;
  candidates.resize(robust::kLightBandMinCandidates - 1);
  candidates[0].width = 8, candidates[0].contrast = 1;
  robust::reject_light_bands(band_test_lines(), 100, params, scratch, candidates, rejected);
  EXPECT_EQ(candidates.size(), robust::kLightBandMinCandidates - 1);
}

// "Wide" is across the stripe: 8 px along the column is 8 px across a stripe that crosses it at
// right angles (wide: over 6.01 px at row 50, as above), but 8 x sin 30 = 4 px across one that
// crosses it at 30 degrees (a line seen at a grazing angle), which is kept.
TEST(Stripes, RejectLightBandsMeasuresTheWidthAcrossTheStripe) {
  StripeParams params;
  std::vector<LineCandidate> candidates;
  for (int i = 0; i < 10; ++i) add_band_test_candidate(candidates, 3, 100);
  add_band_test_candidate(candidates, 8, 30);  // index 10: crossing at right angles
  add_band_test_candidate(candidates, 8, 30);  // index 11: at 30 degrees to the column
  candidates[11].dx = std::sin(kPi / 6), candidates[11].dy = std::cos(kPi / 6);
  std::vector<int> scratch;
  std::vector<RejectedCandidate> rejected;
  robust::reject_light_bands(band_test_lines(), 100, params, scratch, candidates, rejected);
  ASSERT_EQ(candidates.size(), 11u);
  EXPECT_EQ(candidates.back().at.x, 11);
}

TEST(Stripes, RejectLightBandsTakesThePaintAtTheUpperQuartile) {
  // Sorted contrasts 20 20 20 40 60 60 100 100 100 140 140 140: the median (index 5) is 60, the
  // upper quartile (index 8) 100, the maximum 140, so "faint" is under 30, 50 or 70. Only at the
  // upper quartile is the wide 40 faint and the wide 60 not.
  StripeParams params;
  params.record_rejected = true;
  std::vector<LineCandidate> candidates;
  const auto add = [&](double width, int contrast) { add_band_test_candidate(candidates, width, contrast); };
  add(8, 40);
  add(8, 60);
  for (const int contrast : {20, 20, 20, 60, 100, 100, 100, 140, 140, 140}) add(3, contrast);
  std::vector<int> scratch;
  std::vector<RejectedCandidate> rejected;
  robust::reject_light_bands(band_test_lines(), 100, params, scratch, candidates, rejected);
  ASSERT_EQ(rejected.size(), 1u);
  EXPECT_EQ(rejected[0].at.x, 0);
  EXPECT_EQ(candidates.size(), 11u);
  EXPECT_EQ(candidates[0].at.x, 1);
}

TEST(Stripes, AWideFaintBandOfLightIsNotALineButABrightLineIs) {
  // The carpet (40, 130, 45); rows 30..32 a line (230, 232, 228); rows 80..87 a band of sunlight,
  // the carpet brighter and washed out (90, 150, 95): less green and less colourful than the
  // carpet, so the colour tests take it for paint mixed with grass. The linear rule allows 12.5 px
  // at row 84 (8 + 6.4 x 84 / 119), so 8 px is wide (over 7.5), and its contrast (about 50) is
  // faint beside the line's (about 190).
  Image image = field_image(200, 120, [](int, int y) { return y >= 30 && y < 33 ? 1.0 : 0.0; });
  for (int y = 80; y < 88; ++y)
    for (int x = 0; x < image.width(); ++x) {
      std::uint8_t* p = image.row(y) + 3 * x;
      p[0] = 90, p[1] = 150, p[2] = 95;
    }
  const RobustResult result = detect(image);
  EXPECT_EQ(segment_rows(result), std::vector<int>{31});
  EXPECT_TRUE(rejected_near_row(result, RejectReason::light_band, 83.5));
  RobustParams off;
  off.stripes.light_band_contrast_ratio = 0;
  EXPECT_EQ(segment_rows(detect(image, off)), (std::vector<int>{31, 84}));
  // Grey input: the band goes too (light_band_grey), and stays without it.
  Image grey;
  to_grey(image.view(), grey);
  const RobustResult grey_result = detect(grey);
  EXPECT_EQ(segment_rows(grey_result), std::vector<int>{31});
  EXPECT_TRUE(rejected_near_row(grey_result, RejectReason::light_band, 83.5));
  RobustParams grey_off;
  grey_off.stripes.light_band_grey = false;
  EXPECT_EQ(segment_rows(detect(grey, grey_off)), (std::vector<int>{31, 84}));
}

TEST(AdaptiveTrigger, SameSegmentsAtFullAndFortyPercentContrast) {
  const auto paint = [](int x, int y) {
    return std::max(coverage(y, 40.0, 2.0), coverage(x, 0.6 * y + 70, 2.0));  // two crossing lines
  };
  const RobustResult full = detect(field_image(200, 120, paint, 1.0));
  const RobustResult dim = detect(field_image(200, 120, paint, 0.4));
  EXPECT_LT(dim.trigger, full.trigger + 1);
  ASSERT_EQ(full.segments.size(), dim.segments.size());
  ASSERT_GE(full.segments.size(), 2u);
  for (std::size_t i = 0; i < full.segments.size(); ++i) {
    EXPECT_NEAR(full.segments[i].start.x, dim.segments[i].start.x, 1.5);
    EXPECT_NEAR(full.segments[i].start.y, dim.segments[i].start.y, 1.5);
    EXPECT_NEAR(full.segments[i].end.x, dim.segments[i].end.x, 1.5);
    EXPECT_NEAR(full.segments[i].end.y, dim.segments[i].end.y, 1.5);
  }
}

// A carpet with seeded sensor noise of `sigma` grey levels (the same on every channel, so that its
// colour stays green) under `paint`'s white lines.
template <typename Paint>
Image noisy_field_image(int width, int height, Paint paint, double sigma, std::uint64_t seed) {
  Image image = field_image(width, height, paint);
  SplitMix64 engine(seed);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const double noise = sigma * engine.normal();
      std::uint8_t* p = image.row(y) + 3 * x;
      for (int c = 0; c < 3; ++c) p[c] = static_cast<std::uint8_t>(std::clamp(std::lround(p[c] + noise), 0L, 255L));
    }
  return image;
}

TEST(AdaptiveTrigger, RisesWithTheCarpetsNoise) {
  // Sensor noise of sd 12 on the carpet. After the smoothing ([1 2 1]: sd x sqrt(6) / 4 = 0.61)
  // the gradient over 2 x edge_span samples has sd ~ sqrt(2) x 0.61 x 12 = 10.4 grey levels; the
  // robust sigma is that, and the trigger 2.5 x it = 26 (the box mean lowers it near the bottom):
  // well above trigger_min (10), where a clean carpet's trigger stays.
  const auto paint = [](int x, int y) { return std::max(coverage(y, 40.0, 2.0), coverage(x, 0.6 * y + 70, 2.0)); };
  const RobustResult clean = detect(field_image(200, 120, paint));
  const RobustResult noisy = detect(noisy_field_image(200, 120, paint, 12, 7));
  EXPECT_EQ(clean.trigger, RobustParams{}.stripes.trigger_min);
  EXPECT_GE(noisy.trigger, 18);
  EXPECT_LE(noisy.trigger, 30);
  // Both lines are still found, and nothing else: at the fixed trigger_min the noise makes stripes.
  ASSERT_GE(noisy.segments.size(), 2u);
  for (const RobustSegment& s : noisy.segments) {
    const bool horizontal = std::abs(s.start.y - 40) < 2 && std::abs(s.end.y - 40) < 2;
    const bool sloped = line_distance(s.start, 70, 0, 142, 120) < 2 && line_distance(s.end, 70, 0, 142, 120) < 2;
    EXPECT_TRUE(horizontal || sloped) << s.start.x << "," << s.start.y << " " << s.end.x << "," << s.end.y;
  }
  RobustParams fixed;
  fixed.stripes.trigger_max = fixed.stripes.trigger_min;
  EXPECT_GT(detect(noisy_field_image(200, 120, paint, 12, 7), fixed).candidates.size(), 2 * noisy.candidates.size());
}

TEST(Stripes, AThinSharpLineTakesItsDirectionFromTheNeighbouringStripes) {
  // A 4 px line without anti-aliasing, 7 degrees off the rows (y = 120 - 0.125 x), under sensor
  // noise of sd 6: its edges are staircases with a step every 8 px, and the 3x3 gradient at an
  // edge pixel (the scale a 4 px stripe gets) leans towards the rows: almost every candidate is
  // 5 to 9 degrees off. The stripe centres on the neighbouring columns (5 px apart) follow the
  // line to about a pixel, so where both chords agree (stripes.neighbour_angle_deg, 5) the chord
  // between them is within 5 degrees.
  const auto paint = [](int x, int y) { return std::abs(y - (120 - 0.125 * x)) <= 2.0 ? 1.0 : 0.0; };
  const Image image = noisy_field_image(320, 200, paint, 6, 11);
  const double true_angle = std::atan2(-0.125, 1.0);
  const auto off_by_deg = [&](const LineCandidate& c) {
    const double d = std::abs(std::remainder(std::atan2(c.dy, c.dx) - true_angle, kPi));
    return d * 180 / kPi;
  };
  const auto share_within = [&](const RobustResult& r, double degrees) {
    int on_line = 0, aligned = 0;
    for (const LineCandidate& c : r.candidates) {
      if (line_distance(c.at, 0, 120, 320, 80) > 3) continue;
      ++on_line;
      aligned += off_by_deg(c) <= degrees;
    }
    EXPECT_GE(on_line, 25);  // about one per column
    return on_line ? static_cast<double>(aligned) / on_line : 0.0;
  };
  const RobustResult result = detect(image);
  EXPECT_GE(share_within(result, 5.0), 0.3);  // 0.34 (5 degrees of chord agreement at 5 px spacing)
  // And the whole line is one segment.
  ASSERT_FALSE(result.segments.empty());
  const RobustSegment& s = result.segments.front();
  EXPECT_LT(line_distance(s.start, 0, 120, 320, 80), 1.5);
  EXPECT_LT(line_distance(s.end, 0, 120, 320, 80), 1.5);
  EXPECT_GT(std::abs(s.end.x - s.start.x), 0.9 * 320);
  // From the gradient alone, far fewer of them are that close (the test of the feature itself).
  RobustParams gradient_only;
  gradient_only.stripes.neighbour_directions = false;
  EXPECT_LT(share_within(detect(image, gradient_only), 5.0), 0.15);  // 0.08
}

TEST(RobustDetector, SegmentsEndInsideTheImage) {
  // A line across the whole image and one leaving through the bottom: grouping.extend_px and the
  // fit would carry their ends past the border.
  const Image image = field_image(
      200, 120, [](int x, int y) { return std::max(coverage(y, 30.0, 2.0), coverage(x, 0.5 * y + 100, 2.0)); });
  RobustParams params;
  params.grouping.extend_px = 20;
  const RobustResult result = detect(image, params);
  ASSERT_GE(result.segments.size(), 2u);
  bool reaches_left = false, reaches_bottom = false;
  for (const RobustSegment& s : result.segments) {
    for (const SubpixelPoint& p : {s.start, s.end}) {
      EXPECT_GE(p.x, 0.0);
      EXPECT_LE(p.x, 199.0);
      EXPECT_GE(p.y, 0.0);
      EXPECT_LE(p.y, 119.0);
      reaches_left = reaches_left || p.x < 0.5;
      reaches_bottom = reaches_bottom || p.y > 118.5;
    }
  }
  // Cut at the border, not short of it.
  EXPECT_TRUE(reaches_left);
  EXPECT_TRUE(reaches_bottom);
}

// Hand-computed cuts in a 20 x 20 image (pixel centres 0..19): through a border, through two, and
// three segments with no part inside (one beyond the right border, one parallel to the bottom
// border below it, one on y = x + 20 passing 0.71 px outside the corner at (0, 19)), which are
// dropped, the rest keeping their order.
TEST(Grouping, ClipToImageCutsAtTheBordersAndDropsWhatIsWhollyOutside) {
  const auto segment = [](double x0, double y0, double x1, double y1, int support) {
    RobustSegment s;
    s.start = {x0, y0};
    s.end = {x1, y1};
    s.support = support;
    return s;
  };
  std::vector<RobustSegment> segments = {segment(-5, 5, 25, 5, 1), segment(30, 5, 40, 5, 2),
                                         segment(5, -5, 5, 25, 3), segment(-10, 10, 30, 50, 4),
                                         segment(4, 4, 8, 9, 5),   segment(5, 25, 10, 25, 6)};
  robust::clip_to_image(segments, 20, 20);
  ASSERT_EQ(segments.size(), 3u);
  const auto expect_at = [](const RobustSegment& s, double x0, double y0, double x1, double y1) {
    EXPECT_DOUBLE_EQ(s.start.x, x0);
    EXPECT_DOUBLE_EQ(s.start.y, y0);
    EXPECT_DOUBLE_EQ(s.end.x, x1);
    EXPECT_DOUBLE_EQ(s.end.y, y1);
  };
  EXPECT_EQ(segments[0].support, 1);
  expect_at(segments[0], 0, 5, 19, 5);
  EXPECT_EQ(segments[1].support, 3);
  expect_at(segments[1], 5, 0, 5, 19);
  EXPECT_EQ(segments[2].support, 5);
  expect_at(segments[2], 4, 4, 8, 9);  // wholly inside: untouched
}

// Highest support first, ties in their order (told apart by start.x); from `first` on, entries are
// inserted into the ordered head.
TEST(Grouping, InsertBySupportIsStable) {
  const auto order = [](std::vector<int> supports, std::size_t first) {
    std::vector<RobustSegment> segments(supports.size());
    for (std::size_t i = 0; i < supports.size(); ++i) {
      segments[i].support = supports[i];
      segments[i].start.x = static_cast<double>(i);
    }
    robust::insert_by_support(segments, first);
    std::vector<int> tags;
    for (const RobustSegment& s : segments) tags.push_back(static_cast<int>(s.start.x));
    return tags;
  };
  EXPECT_EQ(order({5, 9, 9, 2, 7}, 1), (std::vector<int>{1, 2, 4, 0, 3}));
  EXPECT_EQ(order({9, 5, 2, 7, 5}, 3), (std::vector<int>{0, 3, 1, 4, 2}));
  EXPECT_EQ(order({}, 0), (std::vector<int>{}));
}

TEST(RobustDetector, RejectionsAreRecordedOnlyWhenAsked) {
  const Image image =
      field_image(160, 100, [](int, int y) { return std::max(coverage(y, 60.0, 20.0), coverage(y, 30.0, 2.0)); });
  RobustParams quiet;
  RobustDetector detector(quiet);
  RobustResult result;
  detector.detect(image.view(), result);
  EXPECT_FALSE(result.candidates.empty());
  EXPECT_TRUE(result.rejected.empty());
  EXPECT_FALSE(detect(image).rejected.empty());  // the test helper records them: the wide band
}

TEST(Stripes, ACameraModelsWidthsReplaceTheLinearRule) {
  // A 14 px band at row 60 of 120: the linear rule allows 8 + (14.4 - 8) x 60 / 119 = 11.2 px
  // there, so it is too wide; a camera model that allows 20 px at every row takes it, and one that
  // allows 6 px rejects the 8 px line at row 20, which the linear rule (8.6 px there) takes.
  const Image image =
      field_image(160, 120, [](int, int y) { return std::max(coverage(y, 60.0, 7.0), coverage(y, 20.0, 4.0)); });
  const auto widths_at = [](const RobustResult& r, double row) {
    std::vector<double> widths;
    for (const LineCandidate& c : r.candidates)
      if (std::abs(c.at.y - row) < 1) widths.push_back(c.width);
    return widths;
  };
  RobustParams rule_only;  // the linear rule alone, not the frame's own widths
  rule_only.stripes.wide_search_factor = 1;
  const RobustResult linear = detect(image, rule_only);
  EXPECT_TRUE(widths_at(linear, 60).empty());
  ASSERT_FALSE(widths_at(linear, 20).empty());
  RobustParams wide;
  wide.stripes.max_width_by_row.assign(120, 20.0f);
  const std::vector<double> wide_widths = widths_at(detect(image, wide), 60);
  ASSERT_FALSE(wide_widths.empty());
  for (double w : wide_widths) EXPECT_NEAR(w, 14.0, 1.0);
  RobustParams narrow;
  narrow.stripes.max_width_by_row.assign(120, 6.0f);
  EXPECT_TRUE(widths_at(detect(image, narrow), 20).empty());
}

TEST(Stripes, TheFramesOwnWidthsAdmitANearLineTheLinearRuleCallsTooWide) {
  // Lines across the image widening toward the bottom as a low camera sees them: 3, 6 and 10 px
  // at rows 20, 45 and 70, and 22 px at row 100, where the linear rule allows 8 + (14.4 - 8) x
  // 100 / 119 = 13.4 px. The frame's fit through its widths admits the near line.
  const auto paint = [](int, int y) {
    return std::max({coverage(y, 20.0, 1.5), coverage(y, 45.0, 3.0), coverage(y, 70.0, 5.0), coverage(y, 100.0, 11.0)});
  };
  const Image image = field_image(200, 120, paint);
  const auto on_row = [](const RobustResult& r, double row) {
    for (const RobustSegment& s : r.segments)
      if (std::abs(s.start.y - row) < 1.5 && std::abs(s.end.y - row) < 1.5 && std::abs(s.end.x - s.start.x) > 150)
        return &s;
    return static_cast<const RobustSegment*>(nullptr);
  };
  const RobustResult own = detect(image);
  for (double row : {20.0, 45.0, 70.0}) EXPECT_NE(on_row(own, row), nullptr) << row;
  const RobustSegment* near = on_row(own, 100);
  ASSERT_NE(near, nullptr);
  EXPECT_NEAR(near->width, 22.0, 1.0);
  RobustParams rule_only;
  rule_only.stripes.wide_search_factor = 1;
  EXPECT_EQ(on_row(detect(image, rule_only), 100), nullptr);
}

TEST(Stripes, TheFramesOwnWidthsStillRejectABandTooWideForItsRow) {
  // The same narrow lines (3, 6, 8 px at rows 20, 70, 100) and a 26 px white band at row 40:
  // within wide_search_factor x the rule there (3 x 10.2 px), so it is measured, but the frame's
  // fit gives about 4.5 px at row 40, and 1.5 x that is far below 26.
  const auto paint = [](int, int y) {
    return std::max({coverage(y, 20.0, 1.5), coverage(y, 40.0, 13.0), coverage(y, 70.0, 3.0), coverage(y, 100.0, 4.0)});
  };
  const RobustResult result = detect(field_image(200, 120, paint));
  for (const LineCandidate& c : result.candidates) EXPECT_GT(std::abs(c.at.y - 40), 10) << c.at.x << "," << c.at.y;
  bool too_wide = false;
  for (const RejectedCandidate& r : result.rejected)
    too_wide = too_wide || (r.reason == RejectReason::too_wide && std::abs(r.at.y - 40) < 2);
  EXPECT_TRUE(too_wide);
  EXPECT_GE(result.segments.size(), 3u);
}

TEST(Stripes, TheFramesWidthFitTakesWidthsAcrossTheLine) {
  // band_test_lines' column (bottom to top). Four stripes 8 px along it, crossing it at 30
  // degrees (4 px across), in each of five row bands: the fit is 4 px across at every row (no
  // slope; 8 px if it took the widths along), and width_fit_slack 1.5 admits up to 6 px across.
  // Each wide stripe is in a band of those four, where it does not move the upper quartile.
  StripeParams params;
  params.record_rejected = true;
  std::vector<LineCandidate> candidates, wide;
  const auto stripe = [](double row, double width, double sine) {
    LineCandidate c;
    c.at = {1.0, row};
    c.width = width;
    c.dx = sine;  // |scan (0, -1) x direction| = |dx|
    c.dy = std::sqrt(1 - sine * sine);
    return c;
  };
  for (double row : {10.0, 30.0, 50.0, 70.0, 90.0})
    for (int i = 0; i < 4; ++i) candidates.push_back(stripe(row, 8, 0.5));
  wide.push_back(stripe(30, 10, 0.5));   // 10 px along, at 30 degrees: 5 px across, a line
  wide.push_back(stripe(50, 10, 1));     // 10 px across: too wide
  wide.push_back(stripe(70, 40, 0.05));  // grazing: the sine's floor 0.2 makes it 8 px, too wide
  wide.push_back(stripe(90, 29, 0.2));   // 5.8 px across at the floor: a line
  robust::WidthFitScratch scratch;
  std::vector<RejectedCandidate> rejected;
  // One scan line: no stripe has a neighbour to confirm it, so the fit takes all of them.
  robust::admit_wide_stripes(band_test_lines(), wide, 100, params, scratch, candidates, rejected);
  ASSERT_EQ(candidates.size(), 22u);
  EXPECT_EQ(candidates[20].at.y, 30);
  EXPECT_EQ(candidates[21].at.y, 90);
  ASSERT_EQ(rejected.size(), 2u);
  EXPECT_EQ(rejected[0].at.y, 50);
  EXPECT_EQ(rejected[1].at.y, 70);
  for (const RejectedCandidate& r : rejected) EXPECT_EQ(r.reason, RejectReason::too_wide);
}

// The width fit's neighbour test. Ten columns 4 px apart (x = 2, 6, ..., 38; scan lines 0 to 9),
// 100 rows; the fit is told the frame is 2000 rows high, so that every stripe here falls in its
// first band of rows (125 rows) and the fit is that band's upper-quartile width across.
const ScanLines& neighbour_test_lines() {
  static const ScanLines lines = columns_only(40, 100, 4);
  return lines;
}

LineCandidate stripe_on_column(int scan, double row, double width, double dx = 1, double dy = 0) {
  LineCandidate c;
  c.at = {2.0 + 4 * scan, row};
  c.scan = scan;
  c.width = width;
  const double norm = std::hypot(dx, dy);
  c.dx = dx / norm;
  c.dy = dy / norm;
  return c;
}

// Sixteen isolated noise stripes, 2 px, on scan lines 6 and 8 (x = 26 and 34; 7 and 9 hold no
// stripe, and a test's stripe on 5 is too far from them or too wide to confirm them), plus `line`;
// whether the wide stripes `wide` are admitted, in order. "Column k" below is scan line k.
std::vector<bool> admitted_beside_noise(std::vector<LineCandidate> line, const std::vector<LineCandidate>& wide,
                                        const ScanLines& lines = neighbour_test_lines()) {
  StripeParams params;
  params.record_rejected = true;
  std::vector<LineCandidate> candidates = std::move(line);
  for (int i = 0; i < 8; ++i) {
    candidates.push_back(stripe_on_column(6, 12 + 5 * i, 2));
    candidates.push_back(stripe_on_column(8, 14.5 + 5 * i, 2));
  }
  const std::size_t before = candidates.size();
  robust::WidthFitScratch scratch;
  std::vector<RejectedCandidate> rejected;
  robust::admit_wide_stripes(lines, wide, 2000, params, scratch, candidates, rejected);
  std::vector<bool> admitted;
  for (const LineCandidate& w : wide) {
    bool found = false;
    for (std::size_t k = before; k < candidates.size(); ++k)
      found = found || (candidates[k].at.x == w.at.x && candidates[k].at.y == w.at.y);
    admitted.push_back(found);
  }
  EXPECT_EQ(candidates.size() - before + rejected.size(), wide.size());
  return admitted;
}

TEST(Stripes, TheWidthFitTakesOnlyStripesANeighbourConfirms) {
  // A line across columns 0 to 3 at row 30, 6 px wide, and a wide stripe of it on column 4, 8 px;
  // a 12 px stripe on column 5, far from the others. Confirmed: the line's four and the 8 px one
  // (its neighbour on column 3 is 4 px away, on its direction, width ratio 1.33), so the fit is
  // the upper quartile of {6, 6, 6, 6, 8}, index 0.75 x 4 = 3: 6 px; width_fit_slack 1.5 admits up
  // to 9 px. With the noise stripes in the fit (22 stripes, index 0.75 x 21 = 15 of the sorted
  // widths: a noise stripe's 2 px) it would admit only 3 px, and the line would be rejected.
  std::vector<LineCandidate> line;
  for (int scan = 0; scan < 4; ++scan) line.push_back(stripe_on_column(scan, 30, 6));
  const std::vector<bool> admitted =
      admitted_beside_noise(line, {stripe_on_column(4, 30, 8), stripe_on_column(5, 45, 12)});
  EXPECT_TRUE(admitted[0]);
  EXPECT_FALSE(admitted[1]);
}

TEST(Stripes, ANeighbourConfirmsOnlyAlongTheStripesDirection) {
  // A staircase: the stripes step down 6 rows per column. Said to run across the columns
  // (horizontal), each lies 6 px off its neighbour's direction, over the 2 + 0.25 x 6 + 0.15 x 7.2
  // = 4.6 px allowed: nothing is confirmed, the fit takes all stripes (noise's 2 px) and the 8 px
  // stripe is rejected. Said to run along the staircase, (4, 6): confirmed, 6 x sine 0.55 = 3.3 px
  // across, the 8 px stripe 4.4 px across, under 1.5 x 3.3 = 5.0: admitted.
  for (const bool along : {false, true}) {
    const double dy = along ? 6 : 0;
    std::vector<LineCandidate> line;
    for (int scan = 0; scan < 4; ++scan) line.push_back(stripe_on_column(scan, 30 + 6 * scan, 6, 4, dy));
    EXPECT_EQ(admitted_beside_noise(line, {stripe_on_column(4, 54, 8, 4, dy)})[0], along) << "along " << along;
  }
}

TEST(Stripes, ANeighbourConfirmsOnlyASimilarWidth) {
  // The line's widths alternate 6 and 2.5 px (ratio 2.4, over kNeighbourWidthRatio 2), and the
  // 8 px stripe's neighbour is a 2.5 (ratio 3.2): nothing is confirmed, the fit takes all stripes
  // and the 8 px stripe is rejected. (Confirmed, the fit would be the quartile of {2.5, 2.5, 6, 6,
  // 8}: 6 px, admitting it.) Alternating 6 and 4 px (ratio 1.5), the 8 px stripe beside a 4 (ratio
  // 2): all confirmed, the quartile of {4, 4, 6, 6, 8} is 6 px, and 8 is admitted.
  for (const double other : {2.5, 4.0}) {
    std::vector<LineCandidate> line;
    for (int scan = 0; scan < 4; ++scan) line.push_back(stripe_on_column(scan, 30, scan % 2 == 0 ? 6 : other));
    EXPECT_EQ(admitted_beside_noise(line, {stripe_on_column(4, 30, 8)})[0], other == 4.0) << "other " << other;
  }
}

TEST(Stripes, ANeighbourIsAScanLineOfTheSameOrientation) {
  // neighbour_test_lines' ten columns, then rows from y = 95 up: scan line 10 is row 95, next to
  // column 9 (x = 38) in the scan lines' order. A line's two stripes on columns 8 and 9 at row 95
  // confirm each other, two samples: no band. The 8 px stripe on row 95 at x = 36, crossing it
  // upright, is 2 px from column 9's stripe, on its direction, ratio 1.33: if a row could confirm
  // from a column, three samples would fill a band, the fit would be 6 px and admit it. It cannot:
  // the fit takes all stripes (the noise's 2 px) and rejects it.
  static const ScanLines lines = [] {
    Image image(40, 100, PixelFormat::grey8);
    ScanLineParams params;
    params.column_spacing = 4;
    params.row_spacing = 8;
    ScanLines made;
    make_scan_lines(image.view(), params, made);
    return made;
  }();
  ASSERT_FALSE(lines.vertical[10]);
  ASSERT_EQ(lines.start[10].y, 95);
  std::vector<LineCandidate> line{stripe_on_column(8, 95, 6), stripe_on_column(9, 95, 6)};
  LineCandidate upright = stripe_on_column(0, 95, 8, 0, 1);
  upright.at.x = 36;
  upright.scan = 10;
  EXPECT_FALSE(admitted_beside_noise(line, {upright}, lines)[0]);
}

TEST(Stripes, ANeighboursOffsetMayGrowWithItsDistance) {
  // A staircase of 4 rows per column, said to run across the columns: each stripe is 4 px off its
  // neighbour's line, 5.66 px away. The line's stripes (6 px) may be 2 + 0.25 x 6 = 3.5 px off
  // plus 0.15 x 5.66 = 0.85 for the distance: 4.35, so they are confirmed, and the 8 px stripe
  // (allowed 4 + 0.85) too: the fit is 6 px and admits it. Without the distance's share only the
  // 8 px stripe (4 <= 4) would be, a band of one: the fit would take all stripes and reject it.
  std::vector<LineCandidate> line;
  for (int scan = 0; scan < 4; ++scan) line.push_back(stripe_on_column(scan, 30 + 4 * scan, 6));
  EXPECT_TRUE(admitted_beside_noise(line, {stripe_on_column(4, 46, 8)})[0]);
}

TEST(Stripes, ANeighbourConfirmsOnlyWithinItsReach) {
  // A steep line, along (4, rise) per column: the neighbours are hypot(4, rise) apart, against a
  // reach of kNeighbourReach 3 x the 4 px between columns = 12 px. The stripes are 20 px along the
  // columns, the wide one 27 px; across (x sine 4 / hypot(4, rise)) at rise 11 (sine 0.342) they
  // are 6.8 and 9.2 px. Rise 11 (11.7 px apart): confirmed, the fit 6.8 px admits up to 10.3:
  // admitted. Rise 13 (13.6 px apart): nothing confirmed, the noise's 2 px sets the fit: rejected.
  for (const double rise : {11.0, 13.0}) {
    std::vector<LineCandidate> line;
    for (int scan = 0; scan < 4; ++scan) line.push_back(stripe_on_column(scan, 10 + rise * scan, 20, 4, rise));
    EXPECT_EQ(admitted_beside_noise(line, {stripe_on_column(4, 10 + 4 * rise, 27, 4, rise)})[0], rise < 12)
        << "rise " << rise;
  }
}

TEST(Grouping, TwoCrossingLines) {
  // y = 0.5 x + 20 and y = -0.8 x + 150, 5 px wide, crossing near (100, 70).
  const Image image = field_image(200, 140, [](int x, int y) {
    const double a = std::abs(y - (0.5 * x + 20)) / std::sqrt(1.25);
    const double b = std::abs(y - (-0.8 * x + 150)) / std::sqrt(1.64);
    return (a <= 2.5 || b <= 2.5) ? 1.0 : 0.0;
  });
  const RobustResult result = detect(image);
  int on_a = 0, on_b = 0;
  double length_a = 0, length_b = 0;
  for (const RobustSegment& s : result.segments) {
    const double length = std::hypot(s.end.x - s.start.x, s.end.y - s.start.y);
    if (line_distance(s.start, 0, 20, 200, 120) < 2 && line_distance(s.end, 0, 20, 200, 120) < 2) {
      ++on_a, length_a += length;
    } else if (line_distance(s.start, 0, 150, 100, 70) < 2 && line_distance(s.end, 0, 150, 100, 70) < 2) {
      ++on_b, length_b += length;
    } else {
      ADD_FAILURE() << "segment off both lines: " << s.start.x << "," << s.start.y << " " << s.end.x << "," << s.end.y;
    }
  }
  EXPECT_GE(on_a, 1);
  EXPECT_GE(on_b, 1);
  EXPECT_LE(on_a + on_b, 4);  // the crossing may split a line, nothing more
  EXPECT_GT(length_a, 170);   // of 224 px
  EXPECT_GT(length_b, 140);   // of ~178 px inside the image
}

TEST(Grouping, TJunction) {
  // A horizontal line across and a vertical one ending on it from below.
  const Image image = field_image(200, 140, [](int x, int y) {
    return (std::abs(y - 40) <= 2 || (std::abs(x - 100) <= 2 && y >= 40)) ? 1.0 : 0.0;
  });
  const RobustResult result = detect(image);
  bool horizontal = false, vertical = false;
  for (const RobustSegment& s : result.segments) {
    if (std::abs(s.start.y - 40) < 1.5 && std::abs(s.end.y - 40) < 1.5 && std::abs(s.end.x - s.start.x) > 150)
      horizontal = true;
    if (std::abs(s.start.x - 100) < 1.5 && std::abs(s.end.x - 100) < 1.5 && std::abs(s.end.y - s.start.y) > 70) {
      vertical = true;
      EXPECT_GT(std::min(s.start.y, s.end.y), 30);  // it does not run on past the junction
    }
  }
  EXPECT_TRUE(horizontal);
  EXPECT_TRUE(vertical);
}

TEST(Grouping, LineInterruptedByARobotIsMergedAcrossTheGap) {
  // A horizontal line with a dark robot (50 px wide, wider than grouping.max_gap_px) on it.
  Image image = field_image(240, 100, [](int, int y) { return std::abs(y - 50) <= 2 ? 1.0 : 0.0; });
  paint_grey(image, 95, 145, 20, 60, 25);
  const RobustResult merged = detect(image);
  ASSERT_EQ(merged.segments.size(), 1u);
  EXPECT_LT(std::min(merged.segments[0].start.x, merged.segments[0].end.x), 20);
  EXPECT_GT(std::max(merged.segments[0].start.x, merged.segments[0].end.x), 220);
  RobustParams no_merge;
  no_merge.grouping.merge_gap_px = 0;
  EXPECT_EQ(detect(image, no_merge).segments.size(), 2u);
}

TEST(Grouping, ACircleGivesShortChordsOnIt) {
  // A circle of radius 60 px, 5 px wide: every segment is a short chord; its middle lies on the
  // circle (no long false chords), its ends within the end extension (grouping.extend_px) of it.
  const Image image = field_image(
      200, 160, [](int x, int y) { return std::abs(std::hypot(x - 100.0, y - 80.0) - 60.0) <= 2.5 ? 1.0 : 0.0; });
  const RobustResult result = detect(image);
  ASSERT_GE(result.segments.size(), 4u);
  double total = 0;
  for (const RobustSegment& s : result.segments) {
    const SubpixelPoint middle{(s.start.x + s.end.x) / 2, (s.start.y + s.end.y) / 2};
    EXPECT_NEAR(std::hypot(middle.x - 100, middle.y - 80), 60.0, 3.0) << middle.x << "," << middle.y;
    for (const SubpixelPoint& p : {s.start, s.end}) {
      EXPECT_NEAR(std::hypot(p.x - 100, p.y - 80), 60.0, 5.0) << p.x << "," << p.y;
    }
    total += std::hypot(s.end.x - s.start.x, s.end.y - s.start.y);
  }
  EXPECT_GT(total, 0.5 * 2 * 3.14159 * 60);  // more than half of the circumference
}

TEST(RobustDetector, YuyvInputGivesTheSameSegmentsAsRgb) {
  const Image rgb = field_image(160, 100, [](int x, int y) { return coverage(y, 0.3 * x + 30, 2.5); });
  Image yuyv;
  to_yuyv(rgb.view(), yuyv);
  const RobustResult a = detect(rgb), b = detect(yuyv);
  ASSERT_EQ(a.segments.size(), 1u);
  ASSERT_EQ(b.segments.size(), 1u);
  EXPECT_NEAR(a.segments[0].start.y, b.segments[0].start.y, 1.0);
  EXPECT_NEAR(a.segments[0].end.y, b.segments[0].end.y, 1.0);
}

TEST(RobustDetector, FieldBoundaryIgnoresWhatIsAboveTheCarpet) {
  // The top 30 rows are a grey hall with a white stripe (a wall marking): not the field.
  Image image = field_image(200, 120, [](int, int y) { return std::abs(y - 80) <= 2 ? 1.0 : 0.0; });
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 200; ++x) {
      std::uint8_t* p = image.row(y) + 3 * x;
      const bool stripe = y >= 12 && y <= 16;
      p[0] = p[1] = p[2] = stripe ? 240 : 110;
    }
  const RobustResult result = detect(image);
  ASSERT_FALSE(result.field_boundary.empty());
  for (const SubpixelPoint& p : result.field_boundary) EXPECT_NEAR(p.y, 30, 4);
  ASSERT_EQ(result.segments.size(), 1u);
  EXPECT_NEAR(result.segments[0].start.y, 80, 1);
  bool above = false;
  for (const RejectedCandidate& r : result.rejected) above = above || r.reason == RejectReason::above_field_boundary;
  EXPECT_TRUE(above);
}

// The colour samples are a sixtieth of the height apart (4 to 8 rows): at 640x480 every 8 rows,
// and the boundary lies within those 8 rows above the carpet's top (row 106 here), never below it.
// The samples from the bottom row, 479, every 8 rows: the last on the carpet is row 111, so the
// boundary is the row above the 8 it stands for, 104. Every 16 rows it would be 96.
TEST(RobustDetector, FieldBoundaryWithinOneColourStepOfTheCarpetsTop) {
  Image image = field_image(640, 480, [](int, int y) { return std::abs(y - 300) <= 3 ? 1.0 : 0.0; });
  paint_grey(image, 0, 640, 0, 106, 110);
  const RobustResult result = detect(image);
  ASSERT_FALSE(result.field_boundary.empty());
  for (const SubpixelPoint& p : result.field_boundary) EXPECT_EQ(p.y, 104) << p.x;
  ASSERT_EQ(result.segments.size(), 1u);
}

TEST(RobustDetector, AShadowedStripOfCarpetDoesNotEndTheFieldInColour) {
  // A line at row 30 beyond a shadowed strip of carpet at rows 70..89 (dark and colourless: not
  // green, not white). 20 rows are 0.17 of the height: longer than grey input's run
  // (grey_run_fraction 0.08, 9 rows) and shorter than colour's (run_fraction 0.25, 30 rows). In
  // colour the boundary goes past the strip and the line is found; with colour's run at 0.08
  // the strip ends the carpet and the line is above the boundary. Grey input keeps the
  // short run: its carpet ends at the strip.
  Image image = field_image(200, 120, [](int, int y) { return std::abs(y - 30) <= 2 ? 1.0 : 0.0; });
  paint_grey(image, 0, 200, 70, 90, 30);
  const RobustResult colour = detect(image);
  ASSERT_EQ(colour.segments.size(), 1u);
  EXPECT_NEAR(colour.segments[0].start.y, 30, 1);
  for (const SubpixelPoint& p : colour.field_boundary) EXPECT_LT(p.y, 20) << p.x;
  RobustParams short_run;
  short_run.boundary.run_fraction = 0.08;
  const RobustResult cut = detect(image, short_run);
  EXPECT_TRUE(cut.segments.empty());
  ASSERT_FALSE(cut.field_boundary.empty());
  for (const SubpixelPoint& p : cut.field_boundary) EXPECT_GT(p.y, 85) << p.x;
  Image grey;
  to_grey(image.view(), grey);
  const RobustResult grey_result = detect(grey);
  ASSERT_FALSE(grey_result.field_boundary.empty());
  for (const SubpixelPoint& p : grey_result.field_boundary) EXPECT_GT(p.y, 85) << p.x;
  EXPECT_TRUE(grey_result.segments.empty());
}

TEST(RobustDetector, AFewColumnsGreenToTheTopDoNotLiftTheBoundary) {
  // A grey hall above row 30 and, at x 100..107, a green goal net up to the top of the image: one
  // or two columns see green to the top. With boundary.outlier_columns their tops take their
  // neighbours' median; without it the hull rises to the top of the image there.
  Image image = field_image(200, 120, [](int, int y) { return std::abs(y - 80) <= 2 ? 1.0 : 0.0; });
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 200; ++x) {
      std::uint8_t* p = image.row(y) + 3 * x;
      if (x >= 100 && x < 108) {
        p[0] = kCarpet[0], p[1] = kCarpet[1], p[2] = kCarpet[2];
      } else {
        p[0] = p[1] = p[2] = 110;
      }
    }
  RobustParams robust_boundary;
  robust_boundary.boundary.outlier_columns = 3;
  const RobustResult fixed = detect(image, robust_boundary);
  ASSERT_FALSE(fixed.field_boundary.empty());
  for (const SubpixelPoint& p : fixed.field_boundary) EXPECT_NEAR(p.y, 30, 4) << p.x;
  RobustParams plain;
  plain.boundary.outlier_columns = 0;
  const RobustResult lifted = detect(image, plain);
  double highest = 1e9;
  for (const SubpixelPoint& p : lifted.field_boundary) highest = std::min(highest, p.y);
  EXPECT_LT(highest, 10);  // the failure the parameter fixes
}

TEST(FieldBoundary, GreyCarpetBandIsTheLowerHalfsMedianAndThreeStepSigmas) {
  // Two columns of 8 samples alternating 90 and 94: the lower halves hold 90, 94, 90, 94 each,
  // whose median is 90 (the lower of the two middle values); every step is 4, so sigma is
  // 1.4826 x 4 / sqrt(2) = 4.19 and the tolerance round(3 x 4.19) = 13.
  std::vector<PixelColour> samples(16);
  for (int i = 0; i < 16; ++i) samples[static_cast<std::size_t>(i)].luma = i % 2 ? 94 : 90;
  std::vector<std::uint32_t> histogram(256);
  const robust::GreyCarpetBand band = robust::grey_carpet_band(samples.data(), 2, 8, 3.0, histogram.data());
  EXPECT_EQ(band.level, 90);
  EXPECT_EQ(band.tolerance, 13);
  // A flat carpet has no steps: the floor kMinGreyCarpetSigma (2) gives 3 x 2 = 6.
  for (PixelColour& c : samples) c.luma = 70;
  const robust::GreyCarpetBand flat = robust::grey_carpet_band(samples.data(), 2, 8, 3.0, histogram.data());
  EXPECT_EQ(flat.level, 70);
  EXPECT_EQ(flat.tolerance, 6);
}

TEST(FieldBoundary, GreyColumnFollowsTheCarpetAndEndsAtARunOfDarkerSamples) {
  const auto column = [](std::initializer_list<int> levels) {
    std::vector<PixelColour> c;
    for (int level : levels) {
      PixelColour p;
      p.luma = static_cast<std::uint8_t>(level);
      c.push_back(p);
    }
    return c;
  };
  const robust::GreyCarpetBand band{100, 10};
  // 105 moves the level to 101; 230 is a line; 98 is carpet; two darker samples are not a run of
  // three; the carpet's last sample is index 6, before three darker ones.
  const std::vector<PixelColour> a = column({100, 105, 230, 98, 60, 60, 100, 60, 60, 60, 100});
  EXPECT_EQ(robust::column_boundary_grey(a.data(), static_cast<int>(a.size()), 3, band), 6);
  // The level follows a slow gradient: moving a quarter of the way each sample, it lags a ramp
  // of 2 per sample by at most 0.75 x (lag + 2), i.e. 6, within the tolerance. A ramp of 8 per
  // sample (an edge, not lighting) leaves it behind: 108 is carpet (level 102), 116 is not.
  const std::vector<PixelColour> slow = column({100, 102, 104, 106, 108, 110, 112, 114, 116, 118, 120, 122, 124});
  EXPECT_EQ(robust::column_boundary_grey(slow.data(), static_cast<int>(slow.size()), 3, band), 12);
  const std::vector<PixelColour> fast = column({100, 108, 116, 124, 132, 140, 148});
  EXPECT_EQ(robust::column_boundary_grey(fast.data(), static_cast<int>(fast.size()), 3, band), 1);
  // Brighter samples are lines, up to twice the run: six of them end the carpet, five do not.
  const std::vector<PixelColour> six = column({100, 230, 230, 230, 230, 230, 230, 100});
  EXPECT_EQ(robust::column_boundary_grey(six.data(), static_cast<int>(six.size()), 3, band), 0);
  const std::vector<PixelColour> five = column({100, 230, 230, 230, 230, 230, 100});
  EXPECT_EQ(robust::column_boundary_grey(five.data(), static_cast<int>(five.size()), 3, band), 6);
}

TEST(RobustDetector, GreyInputHasAFieldBoundaryToo) {
  // Grey input: a carpet of level 90 with sensor noise (sd 4) and a lighting gradient (+24 from
  // top to bottom), a line at row 110; above row 50 a hall of 20 px tiles of seeded grey levels
  // and a white wall marking across it at rows 20..24. Every column of the boundary is within a
  // few px of row 50, and the wall marking gives no segment; without boundary.grey it does.
  const int width = 240, height = 160;
  Image image(width, height, PixelFormat::grey8);
  std::mt19937 rng(17);
  std::normal_distribution<double> noise(0.0, 4.0);
  std::uniform_int_distribution<int> tile_level(20, 240);
  std::vector<int> tiles(static_cast<std::size_t>((width / 20) * 3));
  for (int& t : tiles) t = tile_level(rng);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      double v;
      if (y < 50) {
        v = y >= 20 && y <= 24 ? 235 : tiles[static_cast<std::size_t>((y / 20) * (width / 20) + x / 20)];
      } else {
        const double carpet = 90 + 24.0 * y / height;
        v = carpet + coverage(y, 110, 2.5) * (225 - carpet) + noise(rng);
      }
      image.row(y)[x] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  const RobustResult result = detect(image);
  ASSERT_FALSE(result.field_boundary.empty());
  for (const SubpixelPoint& p : result.field_boundary) EXPECT_NEAR(p.y, 50, 6) << p.x;
  ASSERT_EQ(result.segments.size(), 1u);
  EXPECT_NEAR(result.segments[0].start.y, 110, 1);
  RobustParams no_grey_boundary;
  no_grey_boundary.boundary.grey = false;
  const RobustResult plain = detect(image, no_grey_boundary);
  EXPECT_TRUE(plain.field_boundary.empty());
  bool wall_marking = false;
  for (const RobustSegment& s : plain.segments) wall_marking = wall_marking || std::abs(s.start.y - 22) < 4;
  EXPECT_TRUE(wall_marking);  // the failure the grey boundary fixes
}

TEST(RobustDetector, RenderedScenesMeetPrecisionAndRecallFloors) {
  // Three fixed-seed scenes per look at 320x200 from the standard suite's camera.
  PinholeIntrinsics k;
  k.fx = k.fy = 320;
  k.k1 = -0.05;
  k.k2 = 0.01;
  CameraMount mount;
  mount.height = 0.75;
  mount.pitch = 0.349;
  const PinholeCamera camera = PinholeCamera(k, mount).resized(320, 200);
  const FieldModel field = field_preset("msl");
  RobustDetector detector;
  RobustResult result;
  for (Look look : all_looks()) {
    Score score;
    for (int i = 0; i < 3; ++i) {
      const SuiteScene scene =
          random_scene(field, camera, look, suite_scene_seed(2026, static_cast<int>(look), i), 100);
      detector.detect(render_scene(scene.scene).view(), result);
      std::vector<DetectedSegment> segments;
      for (const RobustSegment& s : result.segments) segments.push_back({s.start.x, s.start.y, s.end.x, s.end.y});
      score += score_segments(scene.truth, segments);
    }
    EXPECT_GE(score.precision(), 0.95) << look_name(look);
    EXPECT_GE(score.recall(), 0.80) << look_name(look);
  }
}

TEST(RobustParams, Guards) {
  RobustParams p;
  EXPECT_NO_THROW(validate(p));
  p.grouping.min_support = 1;
  EXPECT_THROW(RobustDetector{p}, std::invalid_argument);
  // One bad field at a time, the message naming it.
  const std::vector<std::pair<const char*, void (*)(RobustParams&)>> bad = {
      {"stripes.trigger_max", [](RobustParams& q) { q.stripes.trigger_max = 5; }},  // below trigger_min
      {"stripes.noise_factor", [](RobustParams& q) { q.stripes.noise_factor = std::nan(""); }},
      {"scan.column_spacing", [](RobustParams& q) { q.scan.column_spacing = -1; }},
      {"boundary.run_fraction", [](RobustParams& q) { q.boundary.run_fraction = 0; }},
      {"boundary.grey_run_fraction", [](RobustParams& q) { q.boundary.grey_run_fraction = 0; }},
      {"grouping.angle_deg", [](RobustParams& q) { q.grouping.angle_deg = 0; }},
      {"stripes.fall_fraction", [](RobustParams& q) { q.stripes.fall_fraction = 1.5; }},
      {"stripes.direction_scale_max", [](RobustParams& q) { q.stripes.direction_scale_max = 0; }},
      {"stripes.box_radius_fraction", [](RobustParams& q) { q.stripes.box_radius_fraction = -0.1; }},
      {"stripes.box_radius_max", [](RobustParams& q) { q.stripes.box_radius_max = 9; }},
  };
  for (const auto& [field, spoil] : bad) {
    RobustParams q;
    spoil(q);
    try {
      validate(q);
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(field), std::string::npos) << error.what();
    }
  }
  // Degenerate images: empty results, no throw; unreadable views throw.
  RobustDetector detector;
  RobustResult result;
  const std::uint8_t pixels[12] = {};
  detector.detect(ImageView{pixels, 2, 2, 6, PixelFormat::rgb8}, result);
  EXPECT_TRUE(result.segments.empty());
  EXPECT_THROW(detector.detect(ImageView{nullptr, 20, 20, 60, PixelFormat::rgb8}, result), std::invalid_argument);
  EXPECT_THROW(detector.detect(ImageView{pixels, 3, 2, 6, PixelFormat::yuyv8}, result), std::invalid_argument);
}

}  // namespace
}  // namespace fieldline
