#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "fieldline/localization/tracker.hpp"
#include "ground_points.hpp"

namespace fieldline {
namespace {

using test::heading_error_deg;
using test::position_error;
using test::visible_points;

PoseCovariance diagonal(double position_sigma, double heading_sigma) {
  PoseCovariance c{};
  c[0][0] = c[1][1] = position_sigma * position_sigma;
  c[2][2] = heading_sigma * heading_sigma;
  return c;
}

double trace_xy(const PoseCovariance& c) { return c[0][0] + c[1][1]; }

class Tracker : public ::testing::Test {
 protected:
  FieldModel field = field_preset("msl");
  const FieldDistanceMap& map = test::preset_map("msl");
  PoseRefiner refiner{map};
};

TEST(ApplyOdometry, OdometryIsInTheRobotFrame) {
  const RobotPose p = apply_odometry({1, 2, 3.14159265358979323846 / 2}, {1.0, 0.5, 0.1});
  EXPECT_NEAR(p.x, 1 - 0.5, 1e-12);  // forward is +y in the field, left is -x
  EXPECT_NEAR(p.y, 2 + 1.0, 1e-12);
  EXPECT_NEAR(p.theta, 3.14159265358979323846 / 2 + 0.1, 1e-12);
}

TEST_F(Tracker, FollowsADriveWithNoisyOdometryToCentimetres) {
  PoseTracker tracker(refiner);
  RobotPose truth{-6, -2, 0.3};
  tracker.reset(truth, diagonal(0.05, 0.02), 0);
  SplitMix64 noise(4);
  const Odometry step{0.04, 0.0, 0.01};  // 1.2 m/s and 0.3 rad/s at 30 frames/s
  std::vector<double> errors;
  for (int frame = 1; frame <= 200; ++frame) {
    truth = apply_odometry(truth, step);
    const Odometry measured{step.dx * (1 + 0.05 * noise.normal()), step.dy + 0.002 * noise.normal(),
                            step.dtheta + 0.002 * noise.normal()};
    tracker.add_odometry(frame / 30.0, measured);
    test::ViewParams view;
    view.sigma = 0.01;
    const TrackerUpdate u = tracker.add_observations(frame / 30.0, visible_points(field, truth, view, frame));
    ASSERT_EQ(u.status, TrackerStatus::tracking);
    errors.push_back(position_error(u.pose, truth));
  }
  // Where only one line direction is in view, the position along it drifts with the odometry
  // (5 % of each step) until a crossing line returns: hence a worst case of centimetres.
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.01);
  EXPECT_LT(errors.back(), 0.05);
}

TEST_F(Tracker, WithoutObservationsItPredictsAndTheCovarianceGrows) {
  PoseTracker tracker(refiner);
  tracker.reset({0, 0, 0}, diagonal(0.02, 0.01), 0);
  double previous = trace_xy(tracker.hypotheses().front().covariance);
  for (int frame = 1; frame <= 10; ++frame) {
    tracker.add_odometry(frame * 0.1, {0.1, 0, 0});
    const TrackerUpdate u = tracker.add_observations(frame * 0.1, {});
    EXPECT_EQ(u.status, TrackerStatus::predicting);
    EXPECT_NEAR(u.pose.x, 0.1 * frame, 1e-9);
    EXPECT_GT(trace_xy(u.covariance), previous);
    previous = trace_xy(u.covariance);
  }
}

TEST_F(Tracker, LateFramesGetExactlyTheirOdometryAndTheRestIsReplayed) {
  // In order: odometry to 0.1, frame at 0.1, odometry to 0.2. Late: odometry to 0.1 and to 0.2
  // arrive first, then the frame taken at 0.1. Both must give the same estimate.
  const RobotPose start{-2, 1, 0.2};
  const Odometry motion{0.1, 0.02, 0.05};
  const RobotPose at_frame = apply_odometry(start, motion);
  const auto observations = visible_points(field, at_frame);
  PoseTracker in_order(refiner), late(refiner);
  in_order.reset(start, diagonal(0.05, 0.02), 0);
  late.reset(start, diagonal(0.05, 0.02), 0);
  in_order.add_odometry(0.1, motion);
  const TrackerUpdate a = in_order.add_observations(0.1, observations);
  in_order.add_odometry(0.2, motion);
  late.add_odometry(0.1, motion);
  late.add_odometry(0.2, motion);
  const TrackerUpdate b = late.add_observations(0.1, observations);
  EXPECT_NEAR(a.pose.x, b.pose.x, 1e-9);
  EXPECT_NEAR(a.pose.theta, b.pose.theta, 1e-9);
  EXPECT_LT(position_error(b.pose, at_frame), 0.005);
  EXPECT_NEAR(in_order.current().pose.x, late.current().pose.x, 1e-9);
  EXPECT_LT(position_error(late.current().pose, apply_odometry(at_frame, motion)), 0.01);
}

TEST_F(Tracker, AFrameBetweenOdometryStampsGetsTheProportionalShare) {
  PoseTracker tracker(refiner);
  tracker.reset({0, 0, 0}, diagonal(0.02, 0.01), 0);
  tracker.add_odometry(0.1, {0.2, 0, 0});
  const TrackerUpdate u = tracker.add_observations(0.025, {});  // a quarter of the increment
  EXPECT_NEAR(u.pose.x, 0.05, 1e-12);
  EXPECT_NEAR(tracker.current().pose.x, 0.2, 1e-12);
}

TEST_F(Tracker, FramesOlderThanTheLastAppliedOneAreRefused) {
  PoseTracker tracker(refiner);
  tracker.reset({0, 0, 0}, diagonal(0.02, 0.01), 1.0);
  const TrackerUpdate u = tracker.add_observations(0.5, {});
  EXPECT_EQ(u.status, TrackerStatus::stale);
  EXPECT_EQ(tracker.refused_frames(), 1);
}

TEST_F(Tracker, OneLineInViewKeepsThePositionAlongItUncertain) {
  PoseTracker tracker(refiner);
  const double touch_y = field.width / 2;
  RobotPose truth{5.0, touch_y - 2.0, 1.3};
  tracker.reset(truth, diagonal(0.05, 0.02), 0);
  for (int frame = 1; frame <= 60; ++frame) {
    truth = apply_odometry(truth, {0.0, 0.0, 0.0});
    tracker.add_odometry(frame / 30.0, {0.03, 0.0, 0.0});  // odometry claims motion: wheels slip
    std::vector<GroundObservation> observations;
    for (double x = 2.5; x <= 7.5; x += 0.1) observations.push_back({field_to_robot(truth, {x, touch_y}), 0.02});
    tracker.add_observations(frame / 30.0, observations);
  }
  const TrackedHypothesis h = tracker.hypotheses().front();
  // The line's direction in the field is x: its variance grew with the odometry, across it stayed small.
  EXPECT_GT(std::sqrt(h.covariance[0][0]), 0.05);
  EXPECT_LT(std::sqrt(h.covariance[1][1]), 0.02);
  EXPECT_LT(std::abs(h.pose.y - truth.y), 0.02);
}

TEST_F(Tracker, GlobalStartGivesTheMirrorPairAndAKidnapIsRecovered) {
  PoseTracker tracker(refiner);
  tracker.reset_global(0);
  RobotPose truth{-7.0, 3.0, 2.4};
  TrackerUpdate u = tracker.add_observations(0, visible_points(field, truth));
  EXPECT_TRUE(u.global_search);
  ASSERT_GE(tracker.hypotheses().size(), 2u);
  EXPECT_NEAR(tracker.hypotheses()[0].weight, tracker.hypotheses()[1].weight, 0.05);

  // Track from the truth, then pick the robot up and put it down 5 m away without odometry.
  tracker.reset(truth, diagonal(0.05, 0.02), 0);
  for (int frame = 1; frame <= 10; ++frame) tracker.add_observations(frame / 30.0, visible_points(field, truth));
  const RobotPose old_pose = tracker.hypotheses().front().pose;
  truth = {-3.0, -4.0, -0.7};
  int recovered_at = -1;
  bool old_kept_at_search = false;
  for (int frame = 11; frame <= 60 && recovered_at < 0; ++frame) {
    u = tracker.add_observations(frame / 30.0, visible_points(field, truth));
    if (u.global_search) {
      old_kept_at_search = position_error(u.pose, old_pose) < 0.5 || tracker.hypotheses().size() > 2;
    }
    const RobotPose& best = u.pose;
    if (position_error(best, truth) < 0.3 || position_error(best, mirrored(truth)) < 0.3) recovered_at = frame - 11;
  }
  EXPECT_TRUE(old_kept_at_search);
  ASSERT_GE(recovered_at, 0);
  EXPECT_LE(recovered_at, 30);
}

// Found by fuzz_localization: one NaN observation in a frame made the hypothesis's pose and
// covariance NaN, and since each update's prior is the last estimate, the track stayed NaN for
// good. Such points are now left out of the fit (PoseRefiner), so the track goes on.
TEST_F(Tracker, ANonFiniteObservationDoesNotPoisonTheTrack) {
  PoseTracker tracker(refiner);
  RobotPose truth{-6, -2, 0.3};
  tracker.reset(truth, diagonal(0.05, 0.02), 0);
  const Odometry step{0.04, 0.0, 0.01};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int frame = 1; frame <= 20; ++frame) {
    truth = apply_odometry(truth, step);
    tracker.add_odometry(frame / 30.0, step);
    auto observations = visible_points(field, truth, {}, frame);
    observations.push_back({{nan, 1.0}, 0.05});
    observations.push_back({{1.0, 1.0}, 0.0});
    const TrackerUpdate u = tracker.add_observations(frame / 30.0, observations);
    ASSERT_EQ(u.status, TrackerStatus::tracking);
    ASSERT_TRUE(std::isfinite(u.pose.x) && std::isfinite(u.pose.y) && std::isfinite(u.pose.theta)) << frame;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) ASSERT_TRUE(std::isfinite(u.covariance[r][c])) << frame;
    EXPECT_LT(position_error(u.pose, truth), 0.05);
  }
}

// Found while speeding up fuzz_localization (which copies one fresh tracker per input instead of
// building its search grid again): the bank's room was hypotheses_.capacity(), which a copy does
// not keep, so a copied tracker with an empty bank dropped every global search's find and stayed
// uninitialised for good. A copy must start like the original.
TEST_F(Tracker, ACopiedTrackerStartsFromAGlobalSearchLikeTheOriginal) {
  const PoseTracker original(refiner);
  PoseTracker copy = original;
  PoseTracker fresh(refiner);
  const RobotPose truth{-7.0, 3.0, 2.4};
  const auto observations = visible_points(field, truth);
  const TrackerUpdate from_copy = copy.add_observations(0, observations);
  const TrackerUpdate from_fresh = fresh.add_observations(0, observations);
  EXPECT_EQ(from_copy.status, TrackerStatus::searching);
  ASSERT_EQ(copy.hypotheses().size(), fresh.hypotheses().size());
  ASSERT_GE(copy.hypotheses().size(), 2u);  // the mirror pair at least
  EXPECT_EQ(from_copy.pose.x, from_fresh.pose.x);
  EXPECT_EQ(from_copy.pose.y, from_fresh.pose.y);
  EXPECT_EQ(from_copy.pose.theta, from_fresh.pose.theta);
  EXPECT_TRUE(position_error(from_copy.pose, truth) < 0.3 || position_error(from_copy.pose, mirrored(truth)) < 0.3);
}

TEST(TrackerParamsValidation, RejectsOutOfRange) {
  TrackerParams p;
  p.max_hypotheses = 0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = {};
  p.odometry.translation_per_metre = -1;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = {};
  p.weight_memory = 2;
  EXPECT_THROW(validate(p), std::invalid_argument);
}

}  // namespace
}  // namespace fieldline
