#include <gtest/gtest.h>

#include <stdexcept>

#include "fieldline/transitions.hpp"

namespace fieldline {
namespace {

TEST(GreyStep, PaperPseudocodeIsTheAbsoluteDifference) {
  EXPECT_EQ(grey_step(100, 30), 70);
  EXPECT_EQ(grey_step(30, 100), 70);
  EXPECT_EQ(grey_step(7, 7), 0);
  EXPECT_EQ(grey_step(0, 255), 255);
}

// One horizontal ray over a 6x1 image, pixels in order x = 0..5.
DetectionLines single_row_ray(int width) {
  DetectionLines lines;
  lines.width = width;
  lines.height = 1;
  lines.origin = {0, 0};
  lines.endpoints = {{width - 1, 0}};
  lines.ray_begin = {0, static_cast<std::uint32_t>(width)};
  for (int x = 0; x < width; ++x) lines.pixels.push_back({x, 0});
  return lines;
}

TEST(Transitions, StrictlyGreaterThanTheTriggerAndTheCurrentPixelIsThePoint) {
  // Steps: 50 (equal to the trigger: no), 51 (yes, at x = 2), 0, 51 down (yes, at x = 4), 1.
  const std::uint8_t row[6] = {0, 50, 101, 101, 50, 51};
  const ImageView grey{row, 6, 1, 6, PixelFormat::grey8};
  const DetectionLines lines = single_row_ray(6);
  std::vector<ScanPoint> points;
  find_transitions(grey, lines, TransitionParams{50}, points);
  const std::vector<ScanPoint> expected = {{2, 0, 0}, {4, 0, 0}};
  EXPECT_EQ(points, expected);

  find_transitions(grey, lines, TransitionParams{49}, points);  // now the step of 50 counts too
  EXPECT_EQ(points, (std::vector<ScanPoint>{{1, 0, 0}, {2, 0, 0}, {4, 0, 0}}));

  find_transitions(grey, lines, TransitionParams{255}, points);  // nothing exceeds 255
  EXPECT_TRUE(points.empty());
  find_transitions(grey, lines, TransitionParams{0}, points);  // every change counts
  EXPECT_EQ(points.size(), 4u);
}

TEST(Transitions, RaysInIndexOrderAndTheOriginPixelIsNeverAPoint) {
  // 3x3 image, bright centre column; rays from the origin (1, 2) right and left along the bottom.
  const std::uint8_t pixels[9] = {0, 200, 0, 0, 200, 0, 0, 200, 0};
  const ImageView grey{pixels, 3, 3, 3, PixelFormat::grey8};
  DetectionLines lines;
  lines.width = 3;
  lines.height = 3;
  lines.origin = {1, 2};
  lines.endpoints = {{2, 2}, {0, 2}};
  lines.pixels = {{1, 2}, {2, 2}, {1, 2}, {0, 2}};
  lines.ray_begin = {0, 2, 4};
  std::vector<ScanPoint> points;
  find_transitions(grey, lines, TransitionParams{50}, points);
  EXPECT_EQ(points, (std::vector<ScanPoint>{{2, 2, 0}, {0, 2, 1}}));
}

TEST(Transitions, Guards) {
  EXPECT_THROW(validate(TransitionParams{-1}), std::invalid_argument);
  EXPECT_THROW(validate(TransitionParams{256}), std::invalid_argument);
  EXPECT_NO_THROW(validate(TransitionParams{0}));
  EXPECT_NO_THROW(validate(TransitionParams{255}));
  const std::uint8_t grey[6] = {};
  std::vector<ScanPoint> points;
  EXPECT_THROW(find_transitions(ImageView{grey, 5, 1, 5, PixelFormat::grey8}, single_row_ray(6), {}, points),
               std::invalid_argument);
  // Offsets built for one layout refuse another (here: another stride).
  RayOffsets offsets;
  const DetectionLines lines = single_row_ray(6);
  make_ray_offsets(lines, ImageView{grey, 6, 1, 6, PixelFormat::grey8}, offsets);
  EXPECT_THROW(find_transitions(ImageView{grey, 6, 1, 8, PixelFormat::grey8}, lines, offsets, {}, points),
               std::invalid_argument);
}

TEST(Transitions, ColourIsReadThroughLumaOnTheRaysOnly) {
  // RGB pixels whose lumas are 0, 50, 101, 101, 50, 51 (see the grey test above): pure grey
  // values (v, v, v) have luma v, and a padded stride must not matter.
  std::uint8_t rgb[24] = {};
  const int values[6] = {0, 50, 101, 101, 50, 51};
  for (int x = 0; x < 6; ++x) rgb[3 * x] = rgb[3 * x + 1] = rgb[3 * x + 2] = static_cast<std::uint8_t>(values[x]);
  std::vector<ScanPoint> points;
  find_transitions(ImageView{rgb, 6, 1, 24, PixelFormat::rgb8}, single_row_ray(6), TransitionParams{50}, points);
  EXPECT_EQ(points, (std::vector<ScanPoint>{{2, 0, 0}, {4, 0, 0}}));
  // Pure red 255 has luma 77; next to black that is a step of 77 in RGB, and in BGR order the
  // same bytes read as pure blue, luma 29: below the trigger.
  std::uint8_t red[6] = {0, 0, 0, 255, 0, 0};
  find_transitions(ImageView{red, 2, 1, 6, PixelFormat::rgb8}, single_row_ray(2), TransitionParams{50}, points);
  EXPECT_EQ(points.size(), 1u);
  find_transitions(ImageView{red, 2, 1, 6, PixelFormat::bgr8}, single_row_ray(2), TransitionParams{50}, points);
  EXPECT_TRUE(points.empty());
}

}  // namespace
}  // namespace fieldline
