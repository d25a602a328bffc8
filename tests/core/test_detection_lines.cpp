#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "fieldline/detection_lines.hpp"

namespace fieldline {
namespace {

std::vector<PixelPoint> line(PixelPoint a, PixelPoint b) {
  std::vector<PixelPoint> pixels;
  append_bresenham(a, b, pixels);
  return pixels;
}

TEST(Bresenham, HandComputedShallowLine) {
  // dx = 5, dy = -2, err starts at 3; traced by hand step by step.
  const std::vector<PixelPoint> expected = {{0, 0}, {1, 0}, {2, 1}, {3, 1}, {4, 2}, {5, 2}};
  EXPECT_EQ(line({0, 0}, {5, 2}), expected);
}

TEST(Bresenham, HandComputedSteepLineUpwardsAndLeft) {
  // From (2, 5) to (0, 0): dx = 2, dy = -5, sx = -1, sy = -1, err = -3.
  // e2=-6: x stays (-6 < -5), y -> 4, err = -1;  e2=-2: x -> 1, err = -6; y -> 3, err = -4;
  // e2=-8: y -> 2, err = -2;  e2=-4: x -> 0, err = -7; y -> 1, err = -5;  e2=-10: y -> 0.
  const std::vector<PixelPoint> expected = {{2, 5}, {2, 4}, {1, 3}, {1, 2}, {0, 1}, {0, 0}};
  EXPECT_EQ(line({2, 5}, {0, 0}), expected);
}

TEST(Bresenham, DegenerateAndAxisLines) {
  EXPECT_EQ(line({3, 3}, {3, 3}), (std::vector<PixelPoint>{{3, 3}}));
  EXPECT_EQ(line({0, 2}, {0, 0}), (std::vector<PixelPoint>{{0, 2}, {0, 1}, {0, 0}}));
  EXPECT_EQ(line({2, 0}, {0, 0}), (std::vector<PixelPoint>{{2, 0}, {1, 0}, {0, 0}}));
  EXPECT_EQ(line({0, 0}, {2, 2}), (std::vector<PixelPoint>{{0, 0}, {1, 1}, {2, 2}}));
}

TEST(Bresenham, EveryOctantHasMaxSpanPlusOnePixelsEndingAtTheTarget) {
  for (int dx = -7; dx <= 7; ++dx) {
    for (int dy = -7; dy <= 7; ++dy) {
      const auto pixels = line({10, 10}, {10 + dx, 10 + dy});
      ASSERT_EQ(pixels.size(), static_cast<std::size_t>(std::max(std::abs(dx), std::abs(dy)) + 1));
      EXPECT_EQ(pixels.front(), (PixelPoint{10, 10}));
      EXPECT_EQ(pixels.back(), (PixelPoint{10 + dx, 10 + dy}));
      for (std::size_t i = 1; i < pixels.size(); ++i) {  // 8-connected steps
        EXPECT_LE(std::abs(pixels[i].x - pixels[i - 1].x), 1);
        EXPECT_LE(std::abs(pixels[i].y - pixels[i - 1].y), 1);
      }
    }
  }
}

TEST(DetectionLines, PaperSettingOriginAndEndpoints) {
  DetectionLines lines;
  make_detection_lines(320, 200, DetectionLineParams{}, lines);
  EXPECT_EQ(lines.origin, (PixelPoint{160, 199}));
  ASSERT_EQ(lines.ray_count(), 64);
  ASSERT_EQ(lines.ray_begin.size(), 65u);
  // theta_0 = 0: straight right along the bottom row.
  EXPECT_EQ(lines.endpoints[0], (PixelPoint{319, 199}));
  // theta_63 = pi: straight left along the bottom row (sin(pi) ~ 1e-16 does not move it).
  EXPECT_EQ(lines.endpoints[63], (PixelPoint{0, 199}));
  // Ray 0 is the bottom row from x = 160 to 319: 160 pixels, origin first.
  EXPECT_EQ(lines.ray_begin[1] - lines.ray_begin[0], 160u);
  EXPECT_EQ(lines.pixels[lines.ray_begin[0]], (PixelPoint{160, 199}));
  // theta_16 = 16 pi / 63 = 0.79787 rad: t_x = 159 / cos = 227.4 < t_y = 199 / sin = 278.6, so
  // it leaves through the right border at y = 199 - 159 * tan(0.79787) = 199 - 163.01 = 35.99 -> 36.
  EXPECT_EQ(lines.endpoints[16], (PixelPoint{319, 36}));
  // theta_31 = 31 pi / 63, just right of vertical: x = 160 + 199 / tan(1.5459) = 164.97 -> 165.
  EXPECT_EQ(lines.endpoints[31], (PixelPoint{165, 0}));
  EXPECT_EQ(lines.endpoints[32], (PixelPoint{155, 0}));
}

TEST(DetectionLines, VerticalRayAndRoundingOfTheExitPoint) {
  EXPECT_EQ(ray_endpoint(320, 200, {160, 199}, std::acos(-1.0) / 2), (PixelPoint{160, 0}));
  // Origin (0, 3) in a 4x4 image: leaving the top at x = 0.6 rounds to 1, at x = 0.4 to 0.
  EXPECT_EQ(ray_endpoint(4, 4, {0, 3}, std::atan2(3.0, 0.6)), (PixelPoint{1, 0}));
  EXPECT_EQ(ray_endpoint(4, 4, {0, 3}, std::atan2(3.0, 0.4)), (PixelPoint{0, 0}));
}

TEST(DetectionLines, CentreOriginSpansTheFullCircle) {
  DetectionLineParams params;
  params.origin = RayOrigin::centre;
  params.ray_count = 4;
  DetectionLines lines;
  make_detection_lines(320, 200, params, lines);
  EXPECT_EQ(lines.origin, (PixelPoint{160, 100}));
  const std::vector<PixelPoint> expected = {{319, 100}, {160, 0}, {0, 100}, {160, 199}};
  EXPECT_EQ(lines.endpoints, expected);
}

TEST(DetectionLines, PixelOriginMustLieInsideTheImage) {
  DetectionLineParams params;
  params.origin = RayOrigin::pixel;
  params.origin_x = 10;
  params.origin_y = 5;
  DetectionLines lines;
  make_detection_lines(20, 10, params, lines);
  EXPECT_EQ(lines.origin, (PixelPoint{10, 5}));
  params.origin_x = 20;
  EXPECT_THROW(make_detection_lines(20, 10, params, lines), std::invalid_argument);
  params.origin_x = -1;
  EXPECT_THROW(validate(params), std::invalid_argument);
}

TEST(DetectionLines, RayCountGuards) {
  DetectionLineParams params;
  params.ray_count = 1;
  EXPECT_THROW(validate(params), std::invalid_argument);
  params.ray_count = kMaxRayCount + 1;
  EXPECT_THROW(validate(params), std::invalid_argument);
  params.ray_count = 2;
  EXPECT_NO_THROW(validate(params));
  DetectionLines lines;
  EXPECT_THROW(make_detection_lines(0, 5, params, lines), std::invalid_argument);
}

}  // namespace
}  // namespace fieldline
