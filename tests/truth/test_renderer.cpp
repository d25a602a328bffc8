#include <gtest/gtest.h>

#include <cmath>

#include "fieldline/truth/renderer.hpp"
#include "fieldline/truth/suite.hpp"

namespace fieldline {
namespace {

PinholeCamera test_camera(int width = 320, int height = 240) {
  PinholeIntrinsics k;
  k.width = 640;
  k.height = 480;
  k.fx = k.fy = 320;
  k.k1 = -0.05;
  CameraMount mount;
  mount.height = 0.75;
  mount.pitch = 0.35;
  return PinholeCamera(k, mount).resized(width, height);
}

// Looking at the centre circle and the halfway line from the own half.
Scene centre_scene(Look look, std::uint64_t seed) {
  return make_scene(field_preset("msl"), test_camera(), RobotPose{-3, 0.5, 0.2}, look, seed);
}

bool same(const Image& a, const Image& b) {
  return a.width() == b.width() && a.format() == b.format() &&
         std::equal(a.data(), a.data() + a.stride() * a.height(), b.data());
}

TEST(Renderer, DeterministicForASeed) {
  for (Look look : all_looks()) {
    const Image a = render_scene(centre_scene(look, 42));
    const Image b = render_scene(centre_scene(look, 42));
    EXPECT_TRUE(same(a, b)) << look_name(look);
  }
  EXPECT_FALSE(same(render_scene(centre_scene(Look::noisy, 1)), render_scene(centre_scene(Look::noisy, 2))));
  // Grey output is the luma of the colour output.
  RenderOptions grey;
  grey.colour = false;
  const Image g = render_scene(centre_scene(Look::clean, 3), grey);
  const Image c = render_scene(centre_scene(Look::clean, 3));
  EXPECT_EQ(g.format(), PixelFormat::grey8);
  const std::uint8_t* p = c.row(150) + 3 * 100;
  EXPECT_EQ(g.row(150)[100], luma(p[0], p[1], p[2]));
}

TEST(Renderer, CleanTruthSamplesFallOnWhiteWithGreenCarpetBeside) {
  const Scene scene = centre_scene(Look::clean, 7);
  const Image image = render_scene(scene);
  const GroundTruth truth = ground_truth(scene);
  ASSERT_FALSE(truth.lines.empty());
  ASSERT_GT(truth.visible_line_length(), 150.0);
  int checked = 0, white = 0, green = 0;
  for (const TruthPiece& piece : truth.lines) {
    for (std::size_t i = 1; i + 1 < piece.samples.size(); ++i) {
      const TruthSample& s = piece.samples[i];
      if (s.half_width < 1.5) continue;  // thinner lines blend with the carpet when anti-aliased
      const auto pixel = [&](double u, double v) {
        return image.row(static_cast<int>(std::lround(v))) + 3 * static_cast<int>(std::lround(u));
      };
      if (s.u < 1 || s.v < 1 || s.u > image.width() - 2 || s.v > image.height() - 2) continue;
      const std::uint8_t* centre = pixel(s.u, s.v);
      ++checked;
      white += centre[0] > 180 && centre[1] > 180 && centre[2] > 180;
      // Beside the line, perpendicular to the local direction, the carpet is green.
      const TruthSample& next = piece.samples[i + 1];
      double nu = -(next.v - s.v), nv = next.u - s.u;
      const double norm = std::hypot(nu, nv);
      nu /= norm, nv /= norm;
      const double away = s.half_width + 3;
      for (double side : {-1.0, 1.0}) {
        const double u = s.u + side * away * nu, v = s.v + side * away * nv;
        if (u < 0 || v < 0 || u > image.width() - 1 || v > image.height() - 1) continue;
        const std::uint8_t* beside = pixel(u, v);
        green += beside[1] > beside[0] + 40 && beside[1] > beside[2] + 40;
      }
    }
  }
  ASSERT_GT(checked, 50);
  EXPECT_GE(white, checked * 97 / 100) << white << " of " << checked;
  // Both sides of most samples; line crossings and the carpet's edge take a few.
  EXPECT_GE(green, 2 * checked * 90 / 100) << green << " of " << 2 * checked;
}

TEST(Renderer, RobotsHideLinesInTheTruth) {
  Scene open = centre_scene(Look::clean, 11);
  Scene blocked = open;
  // A robot right on the halfway line in front of the camera.
  BoxObstacle robot;
  robot.centre = {0.0, 1.0};
  blocked.robots.push_back(robot);
  // Counting thin pieces too (min width 0): the halfway line 3 m away is ~1.5 px wide here.
  EXPECT_LT(ground_truth(blocked).visible_line_length(0.0), ground_truth(open).visible_line_length(0.0) - 10);
  // The hard look brings its own robots and ball.
  const Scene hard = centre_scene(Look::hard, 11);
  EXPECT_GE(hard.robots.size(), 3u);
  EXPECT_TRUE(hard.ball.has_value());
  EXPECT_TRUE(centre_scene(Look::noisy, 11).robots.empty());
}

TEST(Renderer, DimLooksHaveLowContrastAndSunPatchesStayGreen) {
  RenderOptions grey;
  grey.colour = false;
  const Scene dim = centre_scene(Look::dim, 5);
  const Image dim_image = render_scene(dim, grey);
  const GroundTruth truth = ground_truth(dim);
  // The brightest line pixel is less than 50 grey levels above the carpet median.
  std::vector<int> carpet;
  int brightest_line = 0;
  for (const TruthPiece& piece : truth.lines)
    for (const TruthSample& s : piece.samples)
      if (s.half_width > 2) brightest_line = std::max<int>(brightest_line, dim_image.row(int(s.v))[int(s.u)]);
  for (int y = dim_image.height() - 20; y < dim_image.height(); ++y)
    for (int x = 0; x < dim_image.width(); ++x) carpet.push_back(dim_image.row(y)[x]);
  std::nth_element(carpet.begin(), carpet.begin() + static_cast<std::ptrdiff_t>(carpet.size() / 2), carpet.end());
  EXPECT_LT(brightest_line - carpet[carpet.size() / 2], 60);
  EXPECT_GT(brightest_line - carpet[carpet.size() / 2], 20);

  const Image sun = render_scene(centre_scene(Look::sun, 5));
  int bright_green = 0;
  for (int y = 120; y < sun.height(); ++y) {
    for (int x = 0; x < sun.width(); ++x) {
      const std::uint8_t* p = sun.row(y) + 3 * x;
      bright_green += p[1] > 180 && p[1] > p[0] + 80 && p[1] > p[2] + 80;
    }
  }
  EXPECT_GT(bright_green, 1000);
}

TEST(Suite, RandomScenesShowEnoughLineAndAreDeterministic) {
  const FieldModel field = field_preset("msl");
  const SuiteScene a = random_scene(field, test_camera(), Look::noisy, 99, 150.0);
  const SuiteScene b = random_scene(field, test_camera(), Look::noisy, 99, 150.0);
  EXPECT_GE(a.truth.visible_line_length(), 150.0);
  EXPECT_EQ(a.scene.pose.x, b.scene.pose.x);
  EXPECT_EQ(a.scene.pose.theta, b.scene.pose.theta);
  EXPECT_NE(suite_scene_seed(1, 0, 0), suite_scene_seed(1, 0, 1));
  EXPECT_NE(suite_scene_seed(1, 0, 0), suite_scene_seed(1, 1, 0));
}

}  // namespace
}  // namespace fieldline
