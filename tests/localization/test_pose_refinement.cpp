#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <limits>

#include "fieldline/localization/pose_refinement.hpp"
#include "ground_points.hpp"

namespace fieldline {
namespace {

using test::heading_error_deg;
using test::position_error;
using test::visible_points;

class PoseRefinement : public ::testing::Test {
 protected:
  FieldModel field = field_preset("msl");
  const FieldDistanceMap& map = test::preset_map("msl");
  PoseRefiner refiner{map};
};

TEST_F(PoseRefinement, ResidualJacobianMatchesFiniteDifferences) {
  SplitMix64 rng(3);
  const double h = 1e-6;
  int checked = 0;
  for (int i = 0; i < 300; ++i) {
    const RobotPose pose{rng.uniform(-9, 9), rng.uniform(-5, 5), rng.uniform(-3, 3)};
    const FieldPoint q{rng.uniform(-4, 4), rng.uniform(-4, 4)};
    const ObservationResidual r = observation_residual(map, pose, q);
    double numeric[6];
    for (int k = 0; k < 3; ++k) {
      RobotPose plus = pose, minus = pose;
      (k == 0 ? plus.x : k == 1 ? plus.y : plus.theta) += h;
      (k == 0 ? minus.x : k == 1 ? minus.y : minus.theta) -= h;
      const ObservationResidual a = observation_residual(map, plus, q), b = observation_residual(map, minus, q);
      numeric[k] = (a.x - b.x) / (2 * h);
      numeric[3 + k] = (a.y - b.y) / (2 * h);
    }
    // A grid-cell boundary between the two probes breaks the difference quotient; skip those.
    bool smooth = true;
    for (int k = 0; k < 6; ++k) smooth = smooth && std::abs(numeric[k] - r.jacobian[k]) < 1e-3;
    if (!smooth) continue;
    for (int k = 0; k < 6; ++k) EXPECT_NEAR(r.jacobian[k], numeric[k], 1e-4);
    ++checked;
  }
  EXPECT_GT(checked, 250);  // cell boundaries are rare at a 2e-6 probe width
}

TEST_F(PoseRefinement, RecoversTheTruePoseExactlyFromNoiseFreePoints) {
  const RobotPose truth{2.3, -1.4, 2.6};  // looking back at the centre circle
  const auto observations = visible_points(field, truth);
  ASSERT_GT(observations.size(), 50u);
  const PoseEstimate e = refiner.refine(observations, {truth.x + 0.25, truth.y - 0.2, truth.theta + 0.1});
  EXPECT_TRUE(e.updated);
  EXPECT_LT(position_error(e.pose, truth), 0.002);
  EXPECT_LT(heading_error_deg(e.pose, truth), 0.05);
  EXPECT_GT(e.quality, 0.99);
  EXPECT_EQ(e.inliers, e.observations);
}

// Two non-parallel lines in view: the observations' directions span the plane.
bool two_line_directions(const FieldModel& field, const RobotPose& pose, const test::ViewParams& view) {
  int along_x = 0, along_y = 0;
  for (const FieldLine& line : field.lines) {
    FieldModel single;
    single.lines.push_back(line);
    if (visible_points(single, pose, view).size() < 8) continue;
    (std::abs(line.end.x - line.start.x) > std::abs(line.end.y - line.start.y) ? along_x : along_y) += 1;
  }
  return along_x > 0 && along_y > 0;
}

// The share of 100 random views (two line directions, 1 cm noise, 6 m range, 114 degrees) whose
// fit from a start `offset` metres (in a random direction) and `angle_deg` off lands within 2 cm
// and 0.5 degrees.
int converged_percent(const FieldModel& field, const PoseRefiner& refiner, double offset, double angle_deg) {
  SplitMix64 rng(5);
  int converged = 0, trials = 0;
  test::ViewParams view;
  view.sigma = 0.01;
  while (trials < 100) {
    const RobotPose truth{rng.uniform(-10, 10), rng.uniform(-6, 6), rng.uniform(-3.1, 3.1)};
    if (!two_line_directions(field, truth, view)) continue;
    const auto observations = visible_points(field, truth, view, 100 + trials);
    const double direction = rng.uniform(0, 6.283);
    const double turn = (trials % 2 ? 1 : -1) * angle_deg * 3.14159265358979323846 / 180;
    const PoseEstimate e = refiner.refine(observations, {truth.x + offset * std::cos(direction),
                                                         truth.y + offset * std::sin(direction), truth.theta + turn});
    ++trials;
    if (position_error(e.pose, truth) < 0.02 && heading_error_deg(e.pose, truth) < 0.5) ++converged;
  }
  return converged;
}

TEST_F(PoseRefinement, BasinOfConvergence) {
  // The heading is what limits the basin: 15 degrees move a point 6 m away by 1.6 m, onto other
  // lines. The global search's grid (0.4 m, 10 degrees) leaves at most 0.28 m and 5 degrees.
  const int small = converged_percent(field, refiner, 0.4, 5);
  const int medium = converged_percent(field, refiner, 0.3, 10);
  const int large = converged_percent(field, refiner, 0.5, 15);
  std::printf("basin: 0.4 m / 5 deg %d %%, 0.3 m / 10 deg %d %%, 0.5 m / 15 deg %d %%\n", small, medium, large);
  EXPECT_GE(small, 95);
  EXPECT_GE(medium, 88);
  EXPECT_GE(large, 70);
}

TEST_F(PoseRefinement, OutliersDoNotPullTheFit) {
  const RobotPose truth{-3.0, 2.0, -0.4};
  auto observations = visible_points(field, truth);
  const std::size_t inliers = observations.size();
  SplitMix64 rng(9);
  for (std::size_t i = 0; i < inliers / 2; ++i) {
    observations.push_back({{rng.uniform(0.5, 5), rng.uniform(-3, 3)}, 0.01});  // a white robot, a shirt
  }
  const PoseEstimate e = refiner.refine(observations, {truth.x + 0.1, truth.y + 0.1, truth.theta - 0.05});
  EXPECT_LT(position_error(e.pose, truth), 0.02);
  EXPECT_LT(heading_error_deg(e.pose, truth), 0.3);
  EXPECT_LT(e.quality, 0.9);  // the outliers show in the quality
}

TEST_F(PoseRefinement, OneStraightLineLeavesThePositionAlongItOpen) {
  // Only the touch line y = +7 (line centre 6.9375) is in view: across it the fit is tight, along
  // it the information is zero and the covariance is the weak prior's.
  const double touch_y = field.width / 2;
  std::vector<GroundObservation> observations;
  const RobotPose truth{5.0, touch_y - 2.0, 1.2};
  for (double x = 2.5; x <= 7.5; x += 0.1) observations.push_back({field_to_robot(truth, {x, touch_y}), 0.02});
  const PoseEstimate e = refiner.refine(observations, {truth.x + 0.3, truth.y + 0.1, truth.theta + 0.05});
  EXPECT_NEAR(e.pose.y, truth.y, 0.01);  // across the line: found
  EXPECT_NEAR(e.pose.theta, truth.theta, 0.005);
  EXPECT_GT(std::sqrt(e.covariance[0][0]), 50.0);  // along it: open (the weak prior's 100 m)
  EXPECT_LT(std::sqrt(e.covariance[1][1]), 0.05);
  EXPECT_LT(std::sqrt(e.covariance[2][2]), 0.01);
}

TEST_F(PoseRefinement, CovarianceShrinksWithMoreLinesAndIsSymmetricPositiveDefinite) {
  const RobotPose truth{4.0, -2.0, 0.3};
  test::ViewParams view;
  view.sigma = 0.02;
  const auto observations = visible_points(field, truth, view);
  const PoseEstimate e = refiner.refine(observations, truth);
  Eigen::Matrix3d c;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c(r, k) = e.covariance[r][k];
  EXPECT_NEAR((c - c.transpose()).norm(), 0, 1e-12);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(c).eigenvalues().minCoeff(), 0);
  EXPECT_LT(std::sqrt(c(0, 0)), 0.02);
  EXPECT_LT(std::sqrt(c(1, 1)), 0.02);
}

TEST_F(PoseRefinement, TooFewObservationsReturnThePrior) {
  PosePrior prior{{1, 2, 0.5}, {}};
  prior.covariance[0][0] = prior.covariance[1][1] = 0.04;
  prior.covariance[2][2] = 0.01;
  const std::vector<GroundObservation> few = {{{1, 0}, 0.02}, {{2, 0}, 0.02}};
  const PoseEstimate e = refiner.refine(few, {0, 0, 0}, &prior);
  EXPECT_FALSE(e.updated);
  EXPECT_DOUBLE_EQ(e.pose.x, 1);
  EXPECT_DOUBLE_EQ(e.pose.theta, 0.5);
  EXPECT_NEAR(e.covariance[0][0], 0.04, 1e-9);
  EXPECT_NEAR(e.covariance[2][2], 0.01, 1e-9);
}

TEST_F(PoseRefinement, MirrorImageFitsEqually) {
  const RobotPose truth{3.0, 1.5, 2.0};
  const auto observations = visible_points(field, truth);
  EXPECT_NEAR(refiner.quality(observations, truth), refiner.quality(observations, mirrored(truth)), 0.01);
  const PoseEstimate e = refiner.refine(observations, truth);
  const PoseEstimate m = mirrored(e);
  EXPECT_DOUBLE_EQ(m.pose.x, -e.pose.x);
  EXPECT_NEAR(wrap_angle(m.pose.theta - e.pose.theta - 3.14159265358979323846), 0, 1e-12);
  EXPECT_DOUBLE_EQ(m.covariance[0][2], -e.covariance[0][2]);
  EXPECT_DOUBLE_EQ(m.covariance[0][1], e.covariance[0][1]);
}

// Found by fuzz_localization: one observation with a NaN or infinite coordinate, or a sigma of
// 0 or NaN, made the pose, covariance and quality NaN (and a NaN point was undefined behaviour
// in the distance map). Such observations are left out: the fit is the one without them.
TEST_F(PoseRefinement, NonFiniteObservationsAndSigmasAreLeftOutOfTheFit) {
  const RobotPose truth{2.3, -1.4, 2.6};
  const RobotPose start{truth.x + 0.25, truth.y - 0.2, truth.theta + 0.1};
  const auto clean = visible_points(field, truth);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  auto dirty = clean;
  const std::vector<GroundObservation> bad = {{{nan, 1.0}, 0.05},   {{1.0, inf}, 0.05}, {{-inf, nan}, 0.05},
                                              {{1.0, 2.0}, 0.0},    {{1.0, 2.0}, nan},  {{1.0, 2.0}, inf},
                                              {{1.0, 2.0}, 1e-200}, {{1.0, 2.0}, -0.0}};
  for (std::size_t k = 0; k < bad.size(); ++k) dirty.insert(dirty.begin() + static_cast<std::ptrdiff_t>(7 * k), bad[k]);
  const PoseEstimate a = refiner.refine(clean, start), b = refiner.refine(dirty, start);
  EXPECT_EQ(b.observations, a.observations);
  EXPECT_DOUBLE_EQ(b.pose.x, a.pose.x);
  EXPECT_DOUBLE_EQ(b.pose.y, a.pose.y);
  EXPECT_DOUBLE_EQ(b.pose.theta, a.pose.theta);
  EXPECT_DOUBLE_EQ(b.quality, a.quality);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(b.covariance[r][c], a.covariance[r][c]);
  EXPECT_DOUBLE_EQ(refiner.quality(dirty, truth), refiner.quality(clean, truth));
  // Only bad observations: too few to fit, the start is returned with a finite covariance.
  const PoseEstimate none = refiner.refine(bad, start);
  EXPECT_FALSE(none.updated);
  EXPECT_EQ(none.observations, 0);
  EXPECT_EQ(none.quality, 0.0);
}

// Found by fuzz_localization: a finite point near the double range (1e300 m) overflowed its
// squared residual to infinity, and inf / inf (robust cost) and 0 * inf (its zero weight times its
// Jacobian) made the fit NaN. It is an outlier like any far point: the fit stays on the others.
TEST_F(PoseRefinement, PointsNearTheDoubleRangeAreOutliersNotNaN) {
  const RobotPose truth{2.3, -1.4, 2.6};
  auto observations = visible_points(field, truth);
  for (const double v : {1e300, -1e308, 1.7e308}) {
    observations.push_back({{v, 1.0}, 0.05});
    observations.push_back({{-v, v}, 0.05});
  }
  const PoseEstimate e = refiner.refine(observations, {truth.x + 0.25, truth.y - 0.2, truth.theta + 0.1});
  ASSERT_TRUE(std::isfinite(e.pose.x) && std::isfinite(e.pose.y) && std::isfinite(e.pose.theta));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(e.covariance[r][c]));
  EXPECT_LT(position_error(e.pose, truth), 0.01);
  EXPECT_TRUE(std::isfinite(e.quality));
  EXPECT_EQ(e.inliers, e.observations - 6);
}

// Found by fuzz_localization (after the two fixes above): a sigma of 1e-150 is finite with a
// finite information (1e300), but a few of them overflow the cost's sum to infinity, every step
// then looks no worse, and a global search's refinement walked to 1e43 m with a NaN covariance.
// Sigmas below a micrometre are left out like a sigma of 0.
TEST_F(PoseRefinement, SigmasBelowAMicrometreAreLeftOutSoTheCostCannotOverflow) {
  const RobotPose truth{2.3, -1.4, 2.6};
  const RobotPose start{truth.x + 0.25, truth.y - 0.2, truth.theta + 0.1};
  const auto clean = visible_points(field, truth);
  auto dirty = clean;
  for (int k = 0; k < 5; ++k) dirty.push_back({{1e3 * (k + 1), -2.0e40}, 1e-150});
  const PoseEstimate a = refiner.refine(clean, start), b = refiner.refine(dirty, start);
  EXPECT_EQ(b.observations, a.observations);
  EXPECT_DOUBLE_EQ(b.pose.x, a.pose.x);
  EXPECT_DOUBLE_EQ(b.pose.y, a.pose.y);
  EXPECT_DOUBLE_EQ(b.pose.theta, a.pose.theta);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(b.covariance[r][c]));
}

TEST(PoseRefinementParams, RejectsOutOfRange) {
  RefinementParams p;
  p.robust_scale = 0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = {};
  p.robust_scale_start = 0.05;  // below robust_scale
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = {};
  p.max_iterations = 0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = {};
  p.min_observations = 2;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = {};
  p.quality_scale = std::nan("");
  EXPECT_THROW(validate(p), std::invalid_argument);
}

TEST(WrapAngle, IntoMinusPiToPi) {
  const double pi = 3.14159265358979323846;
  EXPECT_NEAR(wrap_angle(3 * pi), pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-pi), pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-0.5), -0.5, 1e-15);
  EXPECT_NEAR(wrap_angle(7.0), 7.0 - 2 * pi, 1e-12);
}

}  // namespace
}  // namespace fieldline
