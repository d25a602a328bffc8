#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "fieldline/debug_figures.hpp"
#include "fieldline/io/field_view.hpp"

namespace fieldline {
// In Rgb's namespace, where GoogleTest's comparisons and printing find them.
static bool operator==(Rgb a, Rgb b) { return a.red == b.red && a.green == b.green && a.blue == b.blue; }
static bool operator!=(Rgb a, Rgb b) { return !(a == b); }
static std::ostream& operator<<(std::ostream& out, Rgb c) {
  return out << "rgb(" << int{c.red} << ", " << int{c.green} << ", " << int{c.blue} << ")";
}
}  // namespace fieldline

namespace fieldline::io {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// The figure's palette, as documented by what the figure means (kept in sync with field_view.cpp).
constexpr Rgb kCarpet{20, 110, 40};
constexpr Rgb kMargin{70, 70, 70};
constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kEstimateBlue{30, 90, 255};
constexpr Rgb kUncertainty{140, 190, 255};
constexpr Rgb kTruthGreen{0, 255, 0};
constexpr Rgb kRed{255, 0, 0};
constexpr Rgb kOrange{255, 140, 0};

Rgb colour_at(const Image& image, int x, int y) {
  EXPECT_TRUE(x >= 0 && y >= 0 && x < image.width() && y < image.height()) << x << ", " << y;
  if (x < 0 || y < 0 || x >= image.width() || y >= image.height()) return {};
  const std::uint8_t* p = image.row(y) + 3 * x;
  return {p[0], p[1], p[2]};
}
Rgb colour_at(const Image& image, PixelPoint p) { return colour_at(image, p.x, p.y); }

// Whether `colour` is within `radius` pixels (a square) of `at`: for curves whose rounding may move
// them by a pixel.
bool colour_near(const Image& image, PixelPoint at, int radius, Rgb colour) {
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) {
      const int x = at.x + dx, y = at.y + dy;
      if (x >= 0 && y >= 0 && x < image.width() && y < image.height() && colour_at(image, x, y) == colour) return true;
    }
  return false;
}

bool same_pixels(const Image& a, const Image& b) {
  if (a.width() != b.width() || a.height() != b.height()) return false;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < 3 * a.width(); ++x)
      if (a.row(y)[x] != b.row(y)[x]) return false;
  return true;
}

class FieldViewTest : public ::testing::Test {
 protected:
  FieldModel spl = field_preset("spl");  // 9 x 6 m, carpet +-5.2 x +-3.7 m, lines 0.05 m
  FieldViewOptions options;              // 40 px/m, 0.5 m margin
  FieldViewFrame frame() const {
    FieldViewFrame f;
    f.field = &spl;
    return f;
  }
  PixelPoint pixel(double x, double y) const { return field_to_view_pixel(spl, options, {x, y}); }
};

TEST_F(FieldViewTest, ImageSizeForSplPresetAtScale) {
  // Sides are 2 * round((carpet half size + margin) * scale) + 1 (odd, so the centre is a pixel):
  // 2 * round(5.7 * 40) + 1 = 457 by 2 * round(4.2 * 40) + 1 = 337.
  const Image view = draw_field_view(frame());
  EXPECT_EQ(view.width(), 457);
  EXPECT_EQ(view.height(), 337);
  EXPECT_EQ(view.format(), PixelFormat::rgb8);
  // 20 px/m, no margin: 2 * round(5.2 * 20) + 1 = 209 by 2 * round(3.7 * 20) + 1 = 149.
  const Image small = draw_field_view(frame(), FieldViewOptions{20, 0});
  EXPECT_EQ(small.width(), 209);
  EXPECT_EQ(small.height(), 149);
}

TEST_F(FieldViewTest, FieldCentreIsImageCentreXRightYUp) {
  EXPECT_EQ(pixel(0, 0), (PixelPoint{228, 168}));      // (457 - 1) / 2, (337 - 1) / 2
  EXPECT_EQ(pixel(1, 0), (PixelPoint{268, 168}));      // +x to the right, 40 px per metre
  EXPECT_EQ(pixel(0, 1), (PixelPoint{228, 128}));      // +y up
  EXPECT_EQ(pixel(-5.7, -4.2), (PixelPoint{0, 336}));  // the bottom-left corner of the view
}

TEST_F(FieldViewTest, CarpetIsGreenAndTheMarginIsNot) {
  const Image view = draw_field_view(frame());
  EXPECT_EQ(colour_at(view, pixel(5.0, 0.3)), kCarpet);   // between the goal line (4.5) and the carpet's edge (5.2)
  EXPECT_EQ(colour_at(view, pixel(5.45, 0.3)), kMargin);  // beyond the carpet
  EXPECT_EQ(colour_at(view, pixel(1.0, 3.5)), kCarpet);
  EXPECT_EQ(colour_at(view, pixel(1.0, 3.95)), kMargin);
}

TEST_F(FieldViewTest, LinesAreWhiteAtTheirCentresWithTheFieldsWidth) {
  const Image view = draw_field_view(frame());
  EXPECT_EQ(colour_at(view, pixel(0, 2.0)), kWhite);     // the halfway line, x = 0
  EXPECT_EQ(colour_at(view, pixel(-2.0, 3.0)), kWhite);  // the left touch line, y = 3
  EXPECT_EQ(colour_at(view, pixel(4.5, -1.0)), kWhite);  // the opponent goal line, x = 4.5
  EXPECT_EQ(colour_at(view, pixel(0.1, 2.0)), kCarpet);  // 4 px off the halfway line
  EXPECT_EQ(colour_at(view, pixel(-2.0, 2.9)), kCarpet);
  // At 200 px/m a 0.05 m line is 10 px wide: 4 px off its centre is still line, 7 px is carpet.
  const FieldViewOptions close_up{200, 0.5};
  const Image zoomed = draw_field_view(frame(), close_up);
  const PixelPoint on_line = field_to_view_pixel(spl, close_up, {0, 2.0});
  EXPECT_EQ(colour_at(zoomed, on_line.x + 4, on_line.y), kWhite);
  EXPECT_EQ(colour_at(zoomed, on_line.x - 4, on_line.y), kWhite);
  EXPECT_EQ(colour_at(zoomed, on_line.x + 7, on_line.y), kCarpet);
}

TEST_F(FieldViewTest, CentreCircleIsDrawn) {
  const Image view = draw_field_view(frame());  // SPL centre circle: radius 0.75 m
  EXPECT_EQ(colour_at(view, pixel(0.75, 0)), kWhite);
  EXPECT_EQ(colour_at(view, pixel(0, -0.75)), kWhite);
  const double diagonal = 0.75 / std::sqrt(2.0);
  EXPECT_EQ(colour_at(view, pixel(-diagonal, diagonal)), kWhite);
  EXPECT_EQ(colour_at(view, pixel(0.4, 0.4)), kCarpet);  // inside the circle
}

TEST_F(FieldViewTest, SpotsAreWhiteDisksOfTheirRadius) {
  const FieldModel msl = field_preset("msl");
  FieldViewFrame f;
  f.field = &msl;
  const Image view = draw_field_view(f);
  const FieldSpot* penalty_spot = nullptr;
  for (const FieldSpot& spot : msl.spots)
    if (spot.name == "own penalty spot") penalty_spot = &spot;
  ASSERT_NE(penalty_spot, nullptr);
  ASSERT_NEAR(penalty_spot->radius * options.pixels_per_metre, 3.0, 1e-9);  // 0.075 m at 40 px/m
  const PixelPoint centre = field_to_view_pixel(msl, options, penalty_spot->centre);
  EXPECT_EQ(colour_at(view, centre), kWhite);
  EXPECT_EQ(colour_at(view, centre.x + 2, centre.y + 2), kWhite);
  EXPECT_EQ(colour_at(view, centre.x + 5, centre.y), kCarpet);
}

TEST_F(FieldViewTest, EstimateMarkerIsBlueAtTheEstimate) {
  FieldViewFrame f = frame();
  f.estimate = RobotPose{1.0, -1.0, 0.3};
  const Image view = draw_field_view(f);
  const PixelPoint at = pixel(1.0, -1.0);
  EXPECT_EQ(colour_at(view, at), kEstimateBlue);
  EXPECT_EQ(colour_at(view, at.x - 6, at.y), kEstimateBlue);  // the outline: 0.15 m = 6 px
  EXPECT_EQ(colour_at(view, at.x - 3, at.y), kCarpet);        // inside the outline, behind the heading
  // The heading line runs 1.8 * 6 px along theta = 0.3 rad (up and right in the view).
  const PixelPoint heading{at.x + static_cast<int>(std::lround(9 * std::cos(0.3))),
                           at.y - static_cast<int>(std::lround(9 * std::sin(0.3)))};
  EXPECT_EQ(colour_at(view, heading), kEstimateBlue);
}

TEST_F(FieldViewTest, TruthMarkerIsGreen) {
  FieldViewFrame f = frame();
  f.truth = RobotPose{-2.0, 1.5, 1.0};
  const Image view = draw_field_view(f);
  EXPECT_EQ(colour_at(view, pixel(-2.0, 1.5)), kTruthGreen);
  EXPECT_EQ(colour_at(view, pixel(-2.0 + 0.15, 1.5)), kTruthGreen);  // the outline
}

// The farthest pixel of `colour` from `from`, stepping by (dx, dy) up to `steps` times.
int farthest(const Image& image, PixelPoint from, int dx, int dy, int steps, Rgb colour) {
  int found = -1;
  for (int i = 1; i <= steps; ++i)
    if (colour_at(image, from.x + i * dx, from.y + i * dy) == colour) found = i;
  return found;
}

TEST_F(FieldViewTest, CovarianceEllipseReachesTwoSigmaAlongItsAxes) {
  FieldViewFrame f = frame();
  f.estimate = RobotPose{1.5, 1.0, kPi / 4};                        // heading off both axes, out of the way
  f.covariance = Matrix3{{{0.25, 0, 0}, {0, 0.01, 0}, {0, 0, 0}}};  // sigma 0.5 m along x, 0.1 m along y
  const Image view = draw_field_view(f);
  const PixelPoint at = pixel(1.5, 1.0);
  // 2 sigma: 1 m = 40 px along x, 0.2 m = 8 px along y.
  EXPECT_NEAR(farthest(view, at, 1, 0, 80, kUncertainty), 40, 1);
  EXPECT_NEAR(farthest(view, at, -1, 0, 80, kUncertainty), 40, 1);
  EXPECT_NEAR(farthest(view, at, 0, -1, 40, kUncertainty), 8, 1);
  EXPECT_NEAR(farthest(view, at, 0, 1, 40, kUncertainty), 8, 1);
}

TEST_F(FieldViewTest, CovarianceEllipseFollowsTheEigenvectors) {
  FieldViewFrame f = frame();
  f.estimate = RobotPose{1.5, 1.0, 0};
  // Eigenvalues 0.25 along (1, 1) / sqrt 2 and 0.01 along (-1, 1) / sqrt 2.
  f.covariance = Matrix3{{{0.13, 0.12, 0}, {0.12, 0.13, 0}, {0, 0, 0}}};
  const Image view = draw_field_view(f);
  const PixelPoint at = pixel(1.5, 1.0);
  // 1 m along 45 degrees: 28.3 px right and up.
  EXPECT_TRUE(colour_near(view, {at.x + 28, at.y - 28}, 1, kUncertainty));
  EXPECT_TRUE(colour_near(view, {at.x - 28, at.y + 28}, 1, kUncertainty));
  // Not the axis-aligned ellipse of the diagonal alone (2 sqrt(0.13) m = 29 px along x).
  EXPECT_FALSE(colour_near(view, {at.x + 29, at.y}, 1, kUncertainty));
  EXPECT_FALSE(colour_near(view, {at.x + 20, at.y + 20}, 1, kUncertainty));
}

TEST_F(FieldViewTest, HeadingWedgeSpansTwoSigma) {
  FieldViewFrame f = frame();
  f.estimate = RobotPose{1.5, 1.0, 0};
  f.covariance = Matrix3{{{0, 0, 0}, {0, 0, 0}, {0, 0, 0.04}}};  // sigma 0.2 rad: the wedge is +-0.4 rad
  const Image view = draw_field_view(f);
  const PixelPoint at = pixel(1.5, 1.0);
  const double radius = 18;  // three marker radii
  const auto ray_end = [&](double angle) {
    return PixelPoint{at.x + static_cast<int>(std::lround(radius * std::cos(angle))),
                      at.y - static_cast<int>(std::lround(radius * std::sin(angle)))};
  };
  EXPECT_TRUE(colour_near(view, ray_end(0.4), 1, kUncertainty));
  EXPECT_TRUE(colour_near(view, ray_end(-0.4), 1, kUncertainty));
  EXPECT_FALSE(colour_near(view, ray_end(0.8), 1, kUncertainty));
  EXPECT_FALSE(colour_near(view, ray_end(-0.8), 1, kUncertainty));
}

TEST_F(FieldViewTest, ObservationIsPlacedWithTheEstimate) {
  FieldViewFrame f = frame();
  f.estimate = RobotPose{1.0, -1.0, kPi / 2};  // facing +y
  f.observations = {{2.0, 0.5}};               // 2 m ahead, 0.5 m left: field (0.5, 1.0)
  const Image view = draw_field_view(f);
  EXPECT_EQ(colour_at(view, pixel(0.5, 1.0)), kRed);
  EXPECT_NE(colour_at(view, pixel(3.0, -0.5)), kRed);  // where it would be without the rotation
  // Without an estimate the observations have no place on the field.
  f.estimate.reset();
  EXPECT_NE(colour_at(draw_field_view(f), pixel(0.5, 1.0)), kRed);
}

TEST_F(FieldViewTest, HypothesesAreOrangeByWeight) {
  FieldViewFrame f = frame();
  f.hypotheses = {{RobotPose{-1.5, -1.5, 0}, 2.0}, {RobotPose{-1.5, 1.5, 0}, 0.2}};
  const Image view = draw_field_view(f);
  const PixelPoint heavy = pixel(-1.5, -1.5), light = pixel(-1.5, 1.5);
  EXPECT_EQ(colour_at(view, heavy), kOrange);  // the heaviest is drawn full bright
  const Rgb dim = colour_at(view, light);
  EXPECT_LT(dim.red, kOrange.red);
  EXPECT_GT(dim.red, 0);
  EXPECT_EQ(dim.blue, 0);
  // Size by weight: the heavy one covers 4 px behind its centre, the light one does not reach 3.
  EXPECT_EQ(colour_at(view, heavy.x - 4, heavy.y), kOrange);
  EXPECT_EQ(colour_at(view, light.x - 3, light.y), kCarpet);
}

TEST_F(FieldViewTest, NonFinitePosesAndPointsAreSkipped) {
  const Image plain = draw_field_view(frame());
  FieldViewFrame f = frame();
  f.estimate = RobotPose{kNaN, 0, 0};
  f.covariance = Matrix3{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  f.truth = RobotPose{0, kInf, 0};
  f.observations = {{0.5, 0.5}};
  f.hypotheses = {{RobotPose{0, 0, kNaN}, 1.0}, {RobotPose{1e300, -1e300, 0}, 1.0}};
  EXPECT_TRUE(same_pixels(draw_field_view(f), plain));

  f = frame();
  f.estimate = RobotPose{1.0, 1.0, 0};
  const Image estimate_only = draw_field_view(f);
  f.observations = {{kNaN, 0}, {0, -kInf}};
  f.covariance = Matrix3{{{kNaN, 0, 0}, {0, kInf, 0}, {0, 0, kNaN}}};
  EXPECT_TRUE(same_pixels(draw_field_view(f), estimate_only));
}

TEST_F(FieldViewTest, HugeCovarianceFinishesAndDrawsClippedWithinTheImage) {
  // Heading variances 1e6 and 1e4 rad^2: an uncapped wedge of +-2000 rad would alias into a
  // near-circle by chance, one of +-200 rad would not.
  for (const double heading_variance : {1e6, 1e4}) {
    FieldViewFrame f = frame();
    f.estimate = RobotPose{1.5, 1.0, 0};
    // 2 sigma = 2 km along x, 2 cm along y: the ellipse's long sides run across the whole image.
    f.covariance = Matrix3{{{1e6, 0, 0}, {0, 1e-4, 0}, {0, 0, heading_variance}}};
    const Image view = draw_field_view(f);
    ASSERT_EQ(view.width(), 457);
    ASSERT_EQ(view.height(), 337);
    const PixelPoint at = pixel(1.5, 1.0);
    EXPECT_TRUE(colour_near(view, {2, at.y}, 1, kUncertainty));
    EXPECT_TRUE(colour_near(view, {view.width() - 3, at.y}, 1, kUncertainty));
    // The heading's wedge is capped at +-pi: a full circle of three marker radii (18 px), all round.
    for (int i = 0; i < 32; ++i) {
      const double angle = 2 * kPi * (i + 0.5) / 32;  // off the ellipse's row at 0 and pi
      const PixelPoint on_circle{at.x + static_cast<int>(std::lround(18 * std::cos(angle))),
                                 at.y - static_cast<int>(std::lround(18 * std::sin(angle)))};
      EXPECT_TRUE(colour_near(view, on_circle, 1, kUncertainty)) << "at " << angle << " rad";
    }
  }
  // Far beyond any image: still finishes, and the marker is still drawn.
  FieldViewFrame f = frame();
  f.estimate = RobotPose{1.5, 1.0, 0};
  f.covariance = Matrix3{{{1e300, 1e300, 0}, {1e300, 1e300, 0}, {0, 0, 1e300}}};
  EXPECT_EQ(colour_at(draw_field_view(f), pixel(1.5, 1.0)), kEstimateBlue);
}

std::string error_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "(no error)";
}

TEST_F(FieldViewTest, RejectsBadInputsNamingTheField) {
  EXPECT_NE(error_of([&] { draw_field_view(FieldViewFrame{}); }).find("FieldViewFrame::field"), std::string::npos);
  for (const double scale : {0.0, -1.0, kNaN, kInf, 1e6}) {
    const std::string message = error_of([&] { draw_field_view(frame(), FieldViewOptions{scale, 0.5}); });
    EXPECT_NE(message.find("FieldViewOptions::pixels_per_metre"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  for (const double margin : {-0.1, kNaN, kInf}) {
    const std::string message = error_of([&] { draw_field_view(frame(), FieldViewOptions{40, margin}); });
    EXPECT_NE(message.find("FieldViewOptions::margin"), std::string::npos) << message;
  }
  // The side cap: 2 * round(5.7 * 359) + 1 = 4093 px fits 4096; 2 * round(5.7 * 360) + 1 = 4105 does not.
  EXPECT_EQ(draw_field_view(frame(), FieldViewOptions{359, 0.5}).width(), 4093);
  EXPECT_NE(error_of([&] { draw_field_view(frame(), FieldViewOptions{360, 0.5}); }).find("4096"), std::string::npos);
  FieldModel broken = spl;
  broken.carpet_half_width = kNaN;
  FieldViewFrame f;
  f.field = &broken;
  EXPECT_NE(error_of([&] { draw_field_view(f); }).find("FieldModel::carpet_half_width"), std::string::npos);
  EXPECT_NE(error_of([&] { field_to_view_pixel(spl, options, {kNaN, 0}); }).find("not finite"), std::string::npos);
  EXPECT_NE(error_of([&] { field_to_view_pixel(spl, options, {1e300, 0}); }).find("too far"), std::string::npos);
  EXPECT_NE(error_of([&] {
              field_to_view_pixel(spl, FieldViewOptions{kNaN, 0.5}, {0, 0});
            }).find("pixels_per_metre"),
            std::string::npos);
}

// ---- The trajectory plot. --------------------------------------------------------------------------

class TrajectoryPlotTest : public FieldViewTest {
 protected:
  // 20 frames: along y = -1 from x = -3.0 to -2.1, kidnapped at frame 10 to (1.0, 1.5), then along
  // y = 1.5 to x = 1.9. The estimate follows 0.5 m to the left, lost for frames 3 to 5.
  TrajectoryPlot plot() const {
    TrajectoryPlot p;
    p.field = &spl;
    for (int i = 0; i < 20; ++i) {
      const RobotPose truth = i < 10 ? RobotPose{-3.0 + 0.1 * i, -1.0, 0} : RobotPose{1.0 + 0.1 * (i - 10), 1.5, 0};
      p.truth.push_back(truth);
      if (i >= 3 && i <= 5)
        p.estimate.push_back(std::nullopt);
      else
        p.estimate.push_back(RobotPose{truth.x, truth.y + 0.5, 0});
    }
    p.kidnap_frames = {10};
    return p;
  }
};

TEST_F(TrajectoryPlotTest, SameScaleAndOrientationAsTheFieldView) {
  const Image trajectory = draw_trajectory_plot(plot());
  EXPECT_EQ(trajectory.width(), 457);
  EXPECT_EQ(trajectory.height(), 337);
  EXPECT_EQ(colour_at(trajectory, pixel(0, 2.0)), kWhite);  // the halfway line where the field view has it
}

TEST_F(TrajectoryPlotTest, TruePathGreenEstimatedPathBlueWithGaps) {
  const Image trajectory = draw_trajectory_plot(plot());
  EXPECT_EQ(colour_at(trajectory, pixel(-2.75, -1.0)), kTruthGreen);
  EXPECT_EQ(colour_at(trajectory, pixel(1.45, 1.5)), kTruthGreen);
  EXPECT_EQ(colour_at(trajectory, pixel(-2.95, -0.5)), kEstimateBlue);  // frames 0 to 2
  EXPECT_EQ(colour_at(trajectory, pixel(-2.35, -0.5)), kEstimateBlue);  // frames 6 to 9
  EXPECT_EQ(colour_at(trajectory, pixel(-2.6, -0.5)), kCarpet);         // frames 3 to 5: no estimate
}

TEST_F(TrajectoryPlotTest, KidnapIsACrossAndNotPartOfThePath) {
  const Image trajectory = draw_trajectory_plot(plot());
  EXPECT_EQ(colour_at(trajectory, pixel(1.0, 1.5)), kRed);
  const PixelPoint at = pixel(1.0, 1.5);
  EXPECT_EQ(colour_at(trajectory, at.x + 5, at.y + 5), kRed);  // a diagonal arm
  // Halfway between frame 9 and the kidnap frame the true path has nothing: the robot was carried.
  EXPECT_NE(colour_at(trajectory, pixel(-0.55, 0.25)), kTruthGreen);
  TrajectoryPlot out_of_range = plot();
  out_of_range.kidnap_frames = {20};
  EXPECT_NE(error_of([&] { draw_trajectory_plot(out_of_range); }).find("TrajectoryPlot::kidnap_frames"),
            std::string::npos);
  EXPECT_NE(error_of([&] { draw_trajectory_plot(TrajectoryPlot{}); }).find("TrajectoryPlot::field"), std::string::npos);
}

}  // namespace
}  // namespace fieldline::io
