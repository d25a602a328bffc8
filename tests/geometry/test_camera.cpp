#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "fieldline/geometry/camera.hpp"
#include "fieldline/image.hpp"

namespace fieldline {
namespace {

constexpr double kPi = 3.14159265358979323846;

PinholeCamera simple_camera() {
  // 1 m high, looking 45 degrees down, no distortion, f = 100 px, principal point (50, 50).
  PinholeIntrinsics k;
  k.width = 101;
  k.height = 101;
  k.fx = k.fy = 100;
  k.cx = k.cy = 50;
  CameraMount mount;
  mount.height = 1.0;
  mount.pitch = kPi / 4;
  return PinholeCamera(k, mount);
}

TEST(PinholeCamera, HandComputedProjections) {
  const PinholeCamera camera = simple_camera();
  const RobotPose origin{};
  // The optical axis meets the ground 1 m ahead.
  Projection p = camera.project(origin, FieldPoint{1.0, 0.0});
  ASSERT_TRUE(p.visible);
  EXPECT_NEAR(p.pixel.u, 50, 1e-9);
  EXPECT_NEAR(p.pixel.v, 50, 1e-9);
  // (1, 0.5): relative (1, 0.5, -1); camera X = -0.5, Y = 0, Z = sqrt(2) -> u = 50 - 100 * 0.5 / sqrt(2).
  p = camera.project(origin, FieldPoint{1.0, 0.5});
  EXPECT_NEAR(p.pixel.u, 50 - 50 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(p.pixel.v, 50, 1e-9);
  // (2, 0): X = 0, Y = -1/sqrt(2), Z = 3/sqrt(2) -> v = 50 - 100 / 3.
  p = camera.project(origin, FieldPoint{2.0, 0.0});
  EXPECT_NEAR(p.pixel.u, 50, 1e-9);
  EXPECT_NEAR(p.pixel.v, 50 - 100.0 / 3, 1e-9);
  // Behind the robot: not visible.
  EXPECT_FALSE(camera.project(origin, FieldPoint{-1.0, 0.0}).visible);
  // The robot moved to (3, 1) and turned left by 90 degrees: (3, 2) is now 1 m ahead.
  p = camera.project(RobotPose{3, 1, kPi / 2}, FieldPoint{3.0, 2.0});
  EXPECT_NEAR(p.pixel.u, 50, 1e-9);
  EXPECT_NEAR(p.pixel.v, 50, 1e-9);
}

TEST(PinholeCamera, PixelToGroundAndHorizon) {
  const PinholeCamera camera = simple_camera();
  const auto ground = camera.pixel_to_ground(RobotPose{}, ImagePoint{50, 50});
  ASSERT_TRUE(ground);
  EXPECT_NEAR(ground->x, 1.0, 1e-9);
  EXPECT_NEAR(ground->y, 0.0, 1e-9);
  // 45 degrees down: a pixel 100 px (f tan 45) above the centre looks at the horizon; one
  // 110 px above looks above it and sees no ground, one 90 px above sees far ground.
  EXPECT_FALSE(camera.pixel_to_ground(RobotPose{}, ImagePoint{50, -60}));
  const auto far = camera.pixel_to_ground(RobotPose{}, ImagePoint{50, -40});
  ASSERT_TRUE(far);
  EXPECT_NEAR(far->x, 1.0 / std::tan(kPi / 4 - std::atan(0.9)), 1e-9);
}

TEST(PinholeCamera, OpenCvDistortionFormula) {
  PinholeIntrinsics k;
  k.k1 = -0.2, k.k2 = 0.05, k.p1 = 0.001, k.p2 = -0.002, k.k3 = 0.01;
  const PinholeCamera camera(k, CameraMount{});
  // x = 0.1, y = 0.2: r2 = 0.05, radial = 1 - 0.01 + 0.000125 + 0.00000125 = 0.99012625
  // x'' = 0.099012625 + 2*0.001*0.02 + (-0.002)*(0.05 + 0.02) = 0.099012625 + 0.00004 - 0.00014
  // y'' = 0.19802525 + 0.001*(0.05 + 0.08) + 2*(-0.002)*0.02 = 0.19802525 + 0.00013 - 0.00008
  const auto [xd, yd] = camera.distort(0.1, 0.2);
  EXPECT_NEAR(xd, 0.098912625, 1e-12);
  EXPECT_NEAR(yd, 0.19807525, 1e-12);
  const auto [x, y] = camera.undistort(xd, yd);
  EXPECT_NEAR(x, 0.1, 1e-10);
  EXPECT_NEAR(y, 0.2, 1e-10);
}

TEST(PinholeCamera, RoundTripWithDistortionOverTheWholeGroundImage) {
  PinholeIntrinsics k;  // 640x480, f = 320: 90 degrees across
  k.fx = k.fy = 320;
  k.k1 = -0.05;
  k.k2 = 0.01;
  CameraMount mount;
  mount.height = 0.75;
  mount.pitch = 0.35;
  mount.roll = 0.02;
  mount.yaw = -0.1;
  mount.x_offset = 0.1;
  const PinholeCamera camera(k, mount);
  const RobotPose pose{-2, 1.5, 0.7};
  int checked = 0;
  for (int v = 0; v < 480; v += 20) {
    for (int u = 0; u < 640; u += 20) {
      const auto ground = camera.pixel_to_ground(pose, ImagePoint{double(u), double(v)});
      if (!ground) continue;
      const Projection back = camera.project(pose, *ground);
      ASSERT_TRUE(back.visible) << u << "," << v;
      EXPECT_NEAR(back.pixel.u, u, 1e-6);
      EXPECT_NEAR(back.pixel.v, v, 1e-6);
      ++checked;
    }
  }
  EXPECT_GT(checked, 300);
}

TEST(PinholeCamera, ResizedKeepsTheViewAndGuardsHold) {
  const PinholeCamera camera = simple_camera();
  const PinholeCamera bigger = camera.resized(202, 202);
  const Projection a = camera.project(RobotPose{}, FieldPoint{2.0, 0.3});
  const Projection b = bigger.project(RobotPose{}, FieldPoint{2.0, 0.3});
  EXPECT_NEAR(b.pixel.u + 0.5, 2 * (a.pixel.u + 0.5), 1e-9);
  EXPECT_NEAR(b.pixel.v + 0.5, 2 * (a.pixel.v + 0.5), 1e-9);
  PinholeIntrinsics k;
  k.fx = 0;
  EXPECT_THROW(PinholeCamera(k, CameraMount{}), std::invalid_argument);
  k = {};
  k.k1 = std::nan("");
  EXPECT_THROW(PinholeCamera(k, CameraMount{}), std::invalid_argument);
  CameraMount below;
  below.height = -0.1;
  EXPECT_THROW(PinholeCamera(PinholeIntrinsics{}, below), std::invalid_argument);
}

TEST(PinholeCamera, ASizeOverTheImageCapIsRefused) {
  PinholeIntrinsics k;
  k.width = 1;
  k.height = kMaxImageSide;
  EXPECT_EQ(expected_stripe_widths(PinholeCamera(k, CameraMount{}), 0.125).size(), std::size_t(kMaxImageSide));
  k.height = kMaxImageSide + 1;  // expected_stripe_widths would allocate and project per row
  EXPECT_THROW(PinholeCamera(k, CameraMount{}), std::invalid_argument);
  k.height = 480;
  k.width = 2147483647;
  EXPECT_THROW(PinholeCamera(k, CameraMount{}), std::invalid_argument);
}

TEST(PinholeCamera, ExpectedStripeWidthsPerRow) {
  const PinholeCamera camera = simple_camera();
  const std::vector<float> widths = expected_stripe_widths(camera, 0.125);
  ASSERT_EQ(widths.size(), 101u);
  // Row 50 sees the ground 1 m ahead. A 0.125 m line across the view spans
  // 100 * 0.125 / sqrt(2) = 8.84 px horizontally (more than the 5.88 px of one along the view,
  // at (1.125, 0): v = 50 - 100 * 0.0884 / 1.5026); times the slack 2.5, plus 2 px.
  EXPECT_NEAR(widths[50], 8.8388 * 2.5 + 2, 0.01);
  // Nearer rows are wider.
  for (std::size_t v = 1; v < widths.size(); ++v) EXPECT_GE(widths[v], widths[v - 1]) << v;
  // Pitched 0.2 rad down, the horizon is at v = 50 - 100 tan 0.2 = 29.7: rows 0..29 see no ground
  // and take the value of row 30, the highest that does.
  PinholeIntrinsics k = camera.intrinsics();
  CameraMount mount = camera.mount();
  mount.pitch = 0.2;
  const std::vector<float> level = expected_stripe_widths(PinholeCamera(k, mount), 0.125);
  EXPECT_EQ(level[0], level[30]);
  EXPECT_EQ(level[29], level[30]);
  EXPECT_LT(level[30], level[31]);
}

TEST(OmniCamera, TableInterpolationAndRoundTrip) {
  OmniCalibration c;
  c.centre_u = 100;
  c.centre_v = 100;
  c.width = c.height = 201;
  c.pixel_radius = {0, 50, 80, 95};
  c.ground_distance = {0, 1, 3, 7};
  c.rotation = kPi / 2;  // forward is up in the image
  const OmniCamera camera(c);
  EXPECT_DOUBLE_EQ(*camera.distance_at_radius(65), 2.0);
  EXPECT_DOUBLE_EQ(*camera.radius_at_distance(5), 87.5);
  EXPECT_FALSE(camera.distance_at_radius(96));
  // 1 m straight ahead is 50 px above the centre.
  const Projection ahead = camera.project(RobotPose{}, FieldPoint{1, 0});
  EXPECT_TRUE(ahead.visible);
  EXPECT_NEAR(ahead.pixel.u, 100, 1e-9);
  EXPECT_NEAR(ahead.pixel.v, 50, 1e-9);
  const RobotPose pose{1, -2, 0.4};
  for (const FieldPoint p : {FieldPoint{2, -1}, FieldPoint{-1, -3}, FieldPoint{4, 1}}) {
    const Projection q = camera.project(pose, p);
    ASSERT_TRUE(q.visible);
    const auto back = camera.pixel_to_ground(pose, q.pixel);
    ASSERT_TRUE(back);
    EXPECT_NEAR(back->x, p.x, 1e-9);
    EXPECT_NEAR(back->y, p.y, 1e-9);
  }
  c.ground_distance = {0, 1, 1, 7};
  EXPECT_THROW(OmniCamera{c}, std::invalid_argument);
  c.ground_distance = {0, 1};
  EXPECT_THROW(OmniCamera{c}, std::invalid_argument);
}

}  // namespace
}  // namespace fieldline
