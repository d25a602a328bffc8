#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include "fieldline/paper_detector.hpp"
#include "support/synthetic.hpp"

namespace fieldline {
namespace {

bool on_row(const Segment& s, int y) { return std::abs(s.start.y - y) <= 1 && std::abs(s.end.y - y) <= 1; }

TEST(PaperDetector, BrightRectangleEdgesAreTheTopSegments) {
  // 320x200, the paper's size: grey 40 background, a 200-grey rectangle x 60..259, y 40..159.
  // Rays from (160, 199) cross its bottom edge (transition at y = 159) and its top edge
  // (transition at y = 39, the first dark pixel), so those rows hold the most collinear points.
  const Image image = test::rectangle_image(320, 200, 60, 40, 259, 159, 40, 200);
  PaperDetector detector;
  PaperResult result;
  detector.detect(image.view(), result);
  EXPECT_EQ(result.origin, (PixelPoint{160, 199}));
  EXPECT_EQ(result.grid_columns, 16);
  EXPECT_EQ(result.grid_rows, 10);
  ASSERT_GE(result.segments.size(), 2u);
  const Segment& first = result.segments[0];
  const Segment& second = result.segments[1];
  EXPECT_TRUE((on_row(first, 159) && on_row(second, 39)) || (on_row(first, 39) && on_row(second, 159)))
      << first.start.x << "," << first.start.y << " " << first.end.x << "," << first.end.y;
  // Every transition lies on the rectangle's outline: rows 39/159 or columns 59/60/259/260.
  for (const ScanPoint& p : result.transitions) {
    const bool on_outline = p.y == 39 || p.y == 159 || p.x == 59 || p.x == 60 || p.x == 259 || p.x == 260;
    EXPECT_TRUE(on_outline) << p.x << "," << p.y;
  }
  // The kept points are sorted and one per cell.
  EXPECT_TRUE(std::is_sorted(result.points.begin(), result.points.end(), [](const ScanPoint& a, const ScanPoint& b) {
    return a.y != b.y ? a.y < b.y : a.x < b.x;
  }));
  // Ranked: counters never increase along the list.
  for (std::size_t s = 1; s < result.segments.size(); ++s) {
    EXPECT_GE(result.segments[s - 1].count, result.segments[s].count);
  }
  EXPECT_GT(result.timing.total_us, 0.0);
  EXPECT_GE(result.timing.total_us, result.timing.scan_us + result.timing.select_us + result.timing.collinear_us - 1.0);
}

TEST(PaperDetector, ColourInputEqualsItsLumaAsGrey) {
  Image colour(64, 48, PixelFormat::rgb8);
  Image grey(64, 48, PixelFormat::grey8);
  for (int y = 0; y < 48; ++y) {
    for (int x = 0; x < 64; ++x) {
      std::uint8_t* p = colour.row(y) + 3 * x;
      p[0] = static_cast<std::uint8_t>(x * 4);
      p[1] = (x > 20 && x < 40) ? 250 : 30;
      p[2] = static_cast<std::uint8_t>(y * 5);
      grey.row(y)[x] = luma(p[0], p[1], p[2]);
    }
  }
  PaperDetector detector;
  PaperResult from_colour, from_grey;
  detector.detect(colour.view(), from_colour);
  detector.detect(grey.view(), from_grey);
  EXPECT_EQ(from_colour.points, from_grey.points);
  EXPECT_EQ(from_colour.segments, from_grey.segments);
  EXPECT_FALSE(from_grey.points.empty());
}

TEST(PaperDetector, DegenerateImagesGiveEmptyResults) {
  PaperDetector detector;
  PaperResult result;
  const std::uint8_t pixel[8] = {0, 255, 0, 255, 0, 255, 0, 255};
  for (const ImageView view :
       {ImageView{nullptr, 0, 0, 0, PixelFormat::grey8}, ImageView{pixel, 1, 1, 1, PixelFormat::grey8},
        ImageView{pixel, 8, 1, 8, PixelFormat::grey8}, ImageView{pixel, 1, 8, 1, PixelFormat::grey8}}) {
    detector.detect(view, result);
    EXPECT_TRUE(result.ray_endpoints.empty());
    EXPECT_TRUE(result.transitions.empty());
    EXPECT_TRUE(result.segments.empty());
    EXPECT_EQ(result.width, view.width);
  }
  // A constant image: rays but no transitions, hence no segments.
  const Image flat(320, 200, PixelFormat::grey8, 128);
  detector.detect(flat.view(), result);
  EXPECT_EQ(result.ray_endpoints.size(), 64u);
  EXPECT_TRUE(result.transitions.empty());
  EXPECT_TRUE(result.segments.empty());
  // A 2x2 image is the smallest that is processed.
  const std::uint8_t tiny[4] = {0, 255, 255, 0};
  detector.detect(ImageView{tiny, 2, 2, 2, PixelFormat::grey8}, result);
  EXPECT_EQ(result.ray_endpoints.size(), 64u);
  EXPECT_FALSE(result.transitions.empty());
}

TEST(PaperDetector, GuardsOnParamsAndViews) {
  PaperParams params;
  params.detection_lines.ray_count = 1;
  EXPECT_THROW(PaperDetector{params}, std::invalid_argument);
  params = {};
  params.selection_grid.cell_size = 0;
  EXPECT_THROW(PaperDetector{params}, std::invalid_argument);
  params = {};
  params.transitions.trigger = 256;
  EXPECT_THROW(PaperDetector{params}, std::invalid_argument);
  PaperDetector detector;
  PaperResult result;
  EXPECT_THROW(detector.detect(ImageView{nullptr, 4, 4, 4, PixelFormat::grey8}, result), std::invalid_argument);
  params = {};
  params.detection_lines.origin = RayOrigin::pixel;
  params.detection_lines.origin_x = 500;
  PaperDetector outside(params);
  const Image image(320, 200, PixelFormat::grey8);
  EXPECT_THROW(outside.detect(image.view(), result), std::invalid_argument);
}

TEST(PaperDetector, UniformNoiseFillsEveryCellAndTheCapBoundsTheSearch) {
  const Image noise = test::noise_image(320, 200, 99);
  PaperParams params;
  PaperDetector detector(params);
  PaperResult result;
  detector.detect(noise.view(), result);
  // 64 rays cannot reach all 160 cells, but far more points are kept than in a field image.
  EXPECT_GT(result.points.size(), 100u);
  EXPECT_LE(result.points.size(), 160u);
  EXPECT_EQ(result.search_points, static_cast<int>(result.points.size()));  // cap 256 not binding
  params.collinearity.max_search_points = 40;
  PaperDetector capped(params);
  capped.detect(noise.view(), result);
  EXPECT_EQ(result.search_points, 40);
}

}  // namespace
}  // namespace fieldline
