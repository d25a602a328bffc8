#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "fieldline/truth/localization_scoring.hpp"

namespace fieldline {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180;

TEST(LocalizationScoring, PercentileInterpolatesBetweenOrderStatistics) {
  EXPECT_DOUBLE_EQ(percentile({5, 1, 3}, 0.5), 3);
  EXPECT_DOUBLE_EQ(percentile({5, 1, 3}, 0.0), 1);
  EXPECT_DOUBLE_EQ(percentile({5, 1, 3}, 1.0), 5);
  EXPECT_DOUBLE_EQ(percentile({1, 2, 3, 4}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(percentile({7}, 0.95), 7);
  EXPECT_TRUE(std::isnan(percentile({}, 0.5)));
}

// Five frames with position errors 0.1 ... 0.5 m and heading errors 1 ... 5 degrees (one across
// +-180 degrees, one negative): median 0.3 m and 3 degrees; p95 at rank 0.95 * 4 = 3.8, so
// 0.4 + 0.8 * 0.1 = 0.48 m and 4 + 0.8 * 1 = 4.8 degrees.
TEST(LocalizationScoring, FiveFramesWithKnownErrors) {
  const std::vector<RobotPose> truth = {{0, 0, 0}, {1, 1, kPi - 1 * kDegree}, {0, 0, 0.5}, {-1, 0, -1}, {0, 3, 0}};
  const std::vector<std::optional<RobotPose>> estimates = {
      RobotPose{0.1, 0, 3 * kDegree},         // 0.1 m, 3 degrees
      RobotPose{1, 1.2, -kPi + 1 * kDegree},  // 0.2 m, 2 degrees across the wrap
      RobotPose{0.3, 0, 0.5 - 5 * kDegree},   // exactly 0.3 m, 5 degrees
      RobotPose{-1.4, 0, -1 + 1 * kDegree},   // 0.4 m, 1 degree
      RobotPose{0.3, 3.4, 4 * kDegree}};      // 0.5 m (0.3, 0.4), 4 degrees
  const LocalizationScore score = score_localization(truth, estimates, {});
  EXPECT_EQ(score.frames, 5);
  EXPECT_EQ(score.estimated, 5);
  EXPECT_EQ(score.without_estimate, 0);
  EXPECT_NEAR(score.median_position_error, 0.3, 1e-9);
  EXPECT_NEAR(score.p95_position_error, 0.48, 1e-9);
  EXPECT_NEAR(score.median_heading_error, 3, 1e-9);
  EXPECT_NEAR(score.p95_heading_error, 4.8, 1e-9);
  ASSERT_TRUE(score.worst.has_value());
  EXPECT_EQ(score.worst->frame, 4);
  EXPECT_NEAR(score.worst->position_error, 0.5, 1e-9);
  EXPECT_NEAR(score.worst->heading_error, 4, 1e-9);
  EXPECT_NEAR(score.per_frame[1].heading_error, 2, 1e-9);
  // More than 0.3 m off: frames 3 and 4 (0.3 m itself is not "more than").
  EXPECT_EQ(score.off_frames, 2);
  EXPECT_DOUBLE_EQ(score.off_share, 0.4);
}

TEST(LocalizationScoring, FramesWithoutAnEstimateAreCountedApartAndAsOff) {
  const std::vector<RobotPose> truth(4, RobotPose{1, 1, 0});
  const std::vector<std::optional<RobotPose>> estimates = {RobotPose{1, 1, 0}, std::nullopt, RobotPose{1, 1.1, 0},
                                                           std::nullopt};
  const LocalizationScore score = score_localization(truth, estimates, {});
  EXPECT_EQ(score.estimated, 2);
  EXPECT_EQ(score.without_estimate, 2);
  EXPECT_EQ(score.off_frames, 2);
  EXPECT_DOUBLE_EQ(score.off_share, 0.5);
  EXPECT_NEAR(score.median_position_error, 0.05, 1e-9);  // over the two estimates only
  EXPECT_EQ(score.worst->frame, 2);
  EXPECT_FALSE(score.per_frame[1].estimated);
}

// 40 frames, kidnaps at 10 and 35. After 10: frames 10-14 are 1 m off, 15-19 back, 20 missing,
// 21-39 back. The first run of 10 frames within 0.3 m starts at 21: 11 frames to recover. After
// 35 only 5 frames remain: not recovered, even though they are all right.
TEST(LocalizationScoring, RecoveryNeedsTenConsecutiveGoodFrames) {
  const std::vector<RobotPose> truth(40, RobotPose{0, 0, 0});
  std::vector<std::optional<RobotPose>> estimates(40, RobotPose{0.05, 0, 0});
  for (int i = 10; i <= 14; ++i) estimates[static_cast<std::size_t>(i)] = RobotPose{1, 0, 0};
  estimates[20] = std::nullopt;
  const LocalizationScore score = score_localization(truth, estimates, {10, 35});
  ASSERT_EQ(score.kidnaps.size(), 2u);
  EXPECT_EQ(score.kidnaps[0].frame, 10);
  ASSERT_TRUE(score.kidnaps[0].frames_to_recover.has_value());
  EXPECT_EQ(*score.kidnaps[0].frames_to_recover, 11);
  EXPECT_EQ(score.kidnaps[1].frame, 35);
  EXPECT_FALSE(score.kidnaps[1].frames_to_recover.has_value());
  // A kidnap the localizer never lost: 0 frames. A shorter hold makes the first kidnap 5.
  EXPECT_EQ(*score_localization(truth, estimates, {0}).kidnaps[0].frames_to_recover, 0);
  LocalizationScoreParams quick;
  quick.recovery_hold = 5;
  EXPECT_EQ(*score_localization(truth, estimates, {10}, quick).kidnaps[0].frames_to_recover, 5);
}

TEST(LocalizationScoring, DegenerateInputs) {
  const LocalizationScore empty = score_localization({}, {}, {});
  EXPECT_EQ(empty.frames, 0);
  EXPECT_EQ(empty.off_share, 0);
  EXPECT_FALSE(empty.worst.has_value());
  const LocalizationScore none = score_localization({RobotPose{}, RobotPose{}}, {std::nullopt, std::nullopt}, {1});
  EXPECT_TRUE(std::isnan(none.median_position_error));
  EXPECT_TRUE(std::isnan(none.p95_heading_error));
  EXPECT_FALSE(none.worst.has_value());
  EXPECT_EQ(none.off_frames, 2);
  EXPECT_FALSE(none.kidnaps[0].frames_to_recover.has_value());
  EXPECT_THROW(score_localization({RobotPose{}}, {}, {}), std::invalid_argument);
  EXPECT_THROW(score_localization({RobotPose{}}, {RobotPose{}}, {1}), std::invalid_argument);
  EXPECT_THROW(score_localization({RobotPose{}}, {RobotPose{}}, {-1}), std::invalid_argument);
  LocalizationScoreParams bad;
  bad.recovery_hold = 0;
  EXPECT_THROW(score_localization({}, {}, {}, bad), std::invalid_argument);
  bad = {};
  bad.off_threshold = 0;
  EXPECT_THROW(score_localization({}, {}, {}, bad), std::invalid_argument);
}

}  // namespace
}  // namespace fieldline

namespace fieldline {
namespace {

TEST(LocalizationScoringTracking, FramesFromAKidnapToItsRecoveryAreLeftOutOfTrackingAccuracy) {
  // 20 frames; a kidnap at 5 recovered at 8 (frames 8..17 within 0.3 m): frames 5, 6, 7 are
  // recovery. Errors by hand: 0.01 everywhere except the recovery frames (5 m off).
  std::vector<RobotPose> truth(20);
  std::vector<std::optional<RobotPose>> estimates(20);
  for (int i = 0; i < 20; ++i) estimates[static_cast<std::size_t>(i)] = RobotPose{0.01, 0, 0};
  for (int i = 5; i < 8; ++i) estimates[static_cast<std::size_t>(i)] = RobotPose{5, 0, 0};
  const LocalizationScore score = score_localization(truth, estimates, {5});
  ASSERT_EQ(score.kidnaps.size(), 1u);
  EXPECT_EQ(score.kidnaps[0].frames_to_recover, 3);
  EXPECT_EQ(score.tracked_frames, 17);
  EXPECT_NEAR(score.tracked_p95_position_error, 0.01, 1e-12);
  EXPECT_GT(score.p95_position_error, 1.0);  // all frames: the recovery shows
  // Never recovered: everything after the kidnap is left out.
  for (int i = 5; i < 20; ++i) estimates[static_cast<std::size_t>(i)] = RobotPose{5, 0, 0};
  const LocalizationScore lost = score_localization(truth, estimates, {5});
  EXPECT_FALSE(lost.kidnaps[0].frames_to_recover.has_value());
  EXPECT_EQ(lost.tracked_frames, 5);
}

}  // namespace
}  // namespace fieldline
