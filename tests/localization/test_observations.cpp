#include <gtest/gtest.h>

#include <cmath>

#include "fieldline/localization/observations.hpp"

namespace fieldline {
namespace {

PinholeCamera forward_camera() {
  PinholeIntrinsics intrinsics;  // 640x480, f = 500, no distortion
  CameraMount mount;
  mount.height = 0.7;
  mount.pitch = 0.4;
  return PinholeCamera(intrinsics, mount);
}

TEST(Observations, SegmentSamplesLandOnTheGroundLineTheyImage) {
  const PinholeCamera camera = forward_camera();
  const RobotPose robot{};
  // The image of the ground line x = 3 m (robot frame), from y = -1 to y = 1.
  const Projection a = camera.project(robot, FieldPoint{3.0, 1.0});
  const Projection b = camera.project(robot, FieldPoint{3.0, -1.0});
  ASSERT_TRUE(a.visible && b.visible);
  std::vector<GroundObservation> out;
  observations_from_segments({{a.pixel, b.pixel}}, camera, {}, out);
  ASSERT_GE(out.size(), 10u);
  for (const GroundObservation& o : out) {
    EXPECT_NEAR(o.point.x, 3.0, 1e-6);
    EXPECT_LE(std::abs(o.point.y), 1.0 + 1e-6);
  }
  EXPECT_NEAR(out.front().point.y, 1.0, 1e-6);  // endpoints included
  EXPECT_NEAR(out.back().point.y, -1.0, 1e-6);
}

TEST(Observations, SigmaGrowsWithDistanceAsThePixelFootprintDoes) {
  const PinholeCamera camera = forward_camera();
  ObservationParams params;
  params.min_sigma = 0.001;
  params.range_sigma_fraction = 0;
  // The formula against the projection itself: one pixel down the image's centre column.
  for (double range : {1.0, 3.0, 6.0}) {
    const Projection p = camera.project(RobotPose{}, FieldPoint{range, 0});
    const auto moved = camera.pixel_to_ground(RobotPose{}, {p.pixel.u, p.pixel.v - 1});
    ASSERT_TRUE(moved);
    const double numeric = moved->x - range;
    const double sigma = pinhole_ground_sigma(range, 0.7, 500, params);
    EXPECT_NEAR(sigma, numeric, 0.1 * numeric + 0.001) << range;
  }
  EXPECT_LT(pinhole_ground_sigma(1, 0.7, 500, params), pinhole_ground_sigma(5, 0.7, 500, params));
}

TEST(Observations, HorizonRangeAndSigmaCutOff) {
  const PinholeCamera camera = forward_camera();
  ObservationParams params;
  params.max_range = 5.0;
  std::vector<GroundObservation> out;
  // A vertical segment from the bottom row up through the horizon (v = cy - f tan(pitch) ~ 28).
  observations_from_segments({{{320, 479}, {320, 0}}}, camera, params, out);
  ASSERT_FALSE(out.empty());
  for (const GroundObservation& o : out) {
    EXPECT_LE(std::hypot(o.point.x, o.point.y), 5.0);
    EXPECT_LE(o.sigma, params.max_sigma);
  }
  const double farthest = out.back().point.x;
  EXPECT_GT(farthest, 4.0);
}

TEST(Observations, CapSpreadsSamplesOverAllSegments) {
  const PinholeCamera camera = forward_camera();
  ObservationParams params;
  params.max_observations = 20;
  params.sample_spacing_px = 1;
  std::vector<ImageSegment> segments = {{{100, 400}, {540, 400}}, {{100, 300}, {540, 300}}};
  std::vector<GroundObservation> out;
  observations_from_segments(segments, camera, params, out);
  EXPECT_LE(out.size(), 20u);
  int near_row = 0, far_row = 0;
  for (const GroundObservation& o : out)
    (o.point.x < 1.0 ? near_row : far_row) += 1;  // rows 400 and 300: 0.81 m and 1.22 m
  EXPECT_GE(near_row, 8);
  EXPECT_GE(far_row, 8);
}

TEST(Observations, OmniSigmaFromTheTableSlope) {
  OmniCalibration c;
  c.centre_u = c.centre_v = 200;
  c.pixel_radius = {10, 100, 150};
  c.ground_distance = {0.3, 2.0, 6.0};
  c.width = c.height = 400;
  const OmniCamera camera(c);
  ObservationParams params;
  params.min_sigma = 0.001;
  params.range_sigma_fraction = 0;
  std::vector<GroundObservation> out;
  observations_from_segments({{{250, 200}, {250, 200}}, {{325, 200}, {325, 200}}}, camera, params, out);
  ASSERT_EQ(out.size(), 2u);
  // 50 px: across (1.0556 m / 50 px) exceeds the radial slope (1.7 m over 90 px).
  EXPECT_NEAR(out[0].sigma, (0.3 + 40.0 / 90 * 1.7) / 50, 1e-3);
  EXPECT_NEAR(out[1].sigma, 4.0 / 50, 1e-3);  // 125 px: 4 m over 50 px
}

TEST(Observations, GroundPointsGetRangeSigmaAndCap) {
  GroundPointNoise noise;
  noise.max_observations = 3;
  std::vector<GroundObservation> out;
  observations_from_ground_points({{1, 0}, {0, 2}, {3, 4}, {100, 0}, {0, 1}, {1, 1}}, noise, out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_NEAR(out[0].sigma, 0.02 + 0.01 * 1, 1e-12);
  noise.max_observations = 100;
  observations_from_ground_points({{3, 4}, {100, 0}}, noise, out);
  ASSERT_EQ(out.size(), 1u);  // 100 m is beyond max_range
  EXPECT_NEAR(out[0].sigma, 0.02 + 0.01 * 5, 1e-12);
}

TEST(Observations, RejectsOutOfRangeParams) {
  ObservationParams p;
  p.sample_spacing_px = 0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = {};
  p.max_observations = 0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  GroundPointNoise n;
  n.sigma_at_zero = 0;
  EXPECT_THROW(validate(n), std::invalid_argument);
}

}  // namespace
}  // namespace fieldline
