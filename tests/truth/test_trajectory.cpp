#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "fieldline/geometry/field_model.hpp"
#include "fieldline/truth/trajectory.hpp"

namespace fieldline {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrap(double angle) { return std::atan2(std::sin(angle), std::cos(angle)); }

double distance(const RobotPose& a, const RobotPose& b) { return std::hypot(a.x - b.x, a.y - b.y); }

TEST(Trajectory, SpeedTurnAndAccelerationLimitsHoldEveryStep) {
  TrajectoryParams params;
  const double dt = 1 / params.frame_rate;
  for (const char* preset : {"msl", "spl"}) {
    const FieldModel field = field_preset(preset);
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      const auto steps = make_trajectory(field, params, 900, seed);
      ASSERT_EQ(steps.size(), 900u);
      double fastest = 0, fastest_turn = 0, driven = 0;
      for (std::size_t i = 1; i < steps.size(); ++i) {
        const double speed = distance(steps[i].pose, steps[i - 1].pose) / dt;
        const double turn_rate = std::abs(wrap(steps[i].pose.theta - steps[i - 1].pose.theta)) / dt;
        EXPECT_LE(speed, params.max_speed + 1e-9) << preset << " seed " << seed << " frame " << i;
        EXPECT_LE(turn_rate, params.max_turn_rate + 1e-9) << preset << " seed " << seed << " frame " << i;
        fastest = std::max(fastest, speed);
        fastest_turn = std::max(fastest_turn, turn_rate);
        driven += speed * dt;
        if (i + 1 < steps.size()) {
          const RobotPose &a = steps[i - 1].pose, &b = steps[i].pose, &c = steps[i + 1].pose;
          const double acceleration = std::hypot(c.x - 2 * b.x + a.x, c.y - 2 * b.y + a.y) / (dt * dt);
          const double angular = std::abs(wrap(c.theta - b.theta) - wrap(b.theta - a.theta)) / (dt * dt);
          EXPECT_LE(acceleration, params.max_acceleration + 1e-6) << preset << " seed " << seed << " frame " << i;
          EXPECT_LE(angular, params.max_angular_acceleration + 1e-6) << preset << " seed " << seed << " frame " << i;
        }
      }
      // It is a real motion, not a robot standing still: over 30 s it drives and turns near its limits.
      EXPECT_GT(fastest, 0.5 * params.max_speed) << preset << " seed " << seed;
      EXPECT_GT(fastest_turn, 0.5 * params.max_turn_rate) << preset << " seed " << seed;
      EXPECT_GT(driven, 10.0) << preset << " seed " << seed;
    }
  }
}

TEST(Trajectory, TimesAndFramesFollowTheFrameRate) {
  TrajectoryParams params;
  params.frame_rate = 25;
  const auto steps = make_trajectory(field_preset("msl"), params, 50, 3);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    EXPECT_EQ(steps[i].frame, static_cast<int>(i));
    EXPECT_DOUBLE_EQ(steps[i].time, static_cast<double>(i) / 25);
    EXPECT_FALSE(steps[i].kidnapped);
  }
  EXPECT_EQ(steps[0].odometry.dx, 0);
  EXPECT_EQ(steps[0].odometry.dy, 0);
  EXPECT_EQ(steps[0].odometry.dtheta, 0);
}

TEST(Trajectory, PosesStayInsideTheLinesPlusTheMarginAndOnTheCarpet) {
  for (const char* preset : {"msl", "spl", "kidsize"}) {
    const FieldModel field = field_preset(preset);
    for (double margin : {0.0, 0.5, 10.0}) {
      TrajectoryParams params;
      params.field_margin = margin;
      params.kidnap_frames = {300, 700};
      for (std::uint64_t seed = 10; seed < 14; ++seed) {
        for (const TrajectoryStep& step : make_trajectory(field, params, 1200, seed)) {
          EXPECT_LE(std::abs(step.pose.x), std::min(field.length / 2 + margin, field.carpet_half_length) + 1e-12)
              << preset << " margin " << margin << " seed " << seed << " frame " << step.frame;
          EXPECT_LE(std::abs(step.pose.y), std::min(field.width / 2 + margin, field.carpet_half_width) + 1e-12)
              << preset << " margin " << margin << " seed " << seed << " frame " << step.frame;
          EXPECT_LE(std::abs(step.pose.theta), kPi);
        }
      }
    }
  }
}

TEST(Trajectory, SameSeedSameTrajectoryAndDifferentSeedsDiffer) {
  const FieldModel field = field_preset("msl");
  TrajectoryParams params;
  params.kidnap_frames = {40};
  const auto a = make_trajectory(field, params, 100, 7), b = make_trajectory(field, params, 100, 7);
  const auto c = make_trajectory(field, params, 100, 8);
  ASSERT_EQ(a.size(), b.size());
  double difference = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].pose.x, b[i].pose.x);
    EXPECT_EQ(a[i].pose.y, b[i].pose.y);
    EXPECT_EQ(a[i].pose.theta, b[i].pose.theta);
    EXPECT_EQ(a[i].odometry.dx, b[i].odometry.dx);
    EXPECT_EQ(a[i].odometry.dtheta, b[i].odometry.dtheta);
    difference += distance(a[i].pose, c[i].pose);
  }
  EXPECT_GT(difference / static_cast<double>(a.size()), 1.0);
}

TEST(Trajectory, TheNoiseModelDoesNotChangeTheTruePoses) {
  const FieldModel field = field_preset("msl");
  TrajectoryParams quiet, loud;
  loud.odometry_noise.translation_per_metre = 0.3;
  const auto a = make_trajectory(field, quiet, 200, 5), b = make_trajectory(field, loud, 200, 5);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(distance(a[i].pose, b[i].pose), 0.0);
}

// The odometry's residuals against the true motion (taken from the true poses), each divided by
// the sd the model states, have mean 0 and sd 1.
TEST(Trajectory, NoisyOdometryMatchesTheStatedModel) {
  const FieldModel field = field_preset("msl");
  TrajectoryParams params;
  const OdometryNoise& model = params.odometry_noise;
  double sum[3] = {0, 0, 0}, squares[3] = {0, 0, 0};
  int n = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    const auto steps = make_trajectory(field, params, 5000, seed);
    for (std::size_t i = 1; i < steps.size(); ++i) {
      const Odometry truth = odometry_between(steps[i - 1].pose, steps[i].pose);
      EXPECT_NEAR(truth.dx, steps[i].true_motion.dx, 1e-12);
      EXPECT_NEAR(truth.dtheta, steps[i].true_motion.dtheta, 1e-12);
      const double z[3] = {(steps[i].odometry.dx - truth.dx) / model.translation_sd(truth),
                           (steps[i].odometry.dy - truth.dy) / model.translation_sd(truth),
                           (steps[i].odometry.dtheta - truth.dtheta) / model.rotation_sd(truth)};
      for (int k = 0; k < 3; ++k) {
        sum[k] += z[k];
        squares[k] += z[k] * z[k];
      }
      ++n;
    }
  }
  for (int k = 0; k < 3; ++k) {
    const double mean = sum[k] / n;
    const double sd = std::sqrt(squares[k] / n - mean * mean);
    EXPECT_NEAR(mean, 0.0, 0.03) << "component " << k;  // 4 standard errors at n = 20000
    EXPECT_NEAR(sd, 1.0, 0.03) << "component " << k;
  }
  // Composed over a second, odometry drifts from the truth, but by centimetres, not metres.
  const auto steps = make_trajectory(field, params, 31, 9);
  RobotPose dead_reckoning = steps[0].pose;
  for (std::size_t i = 1; i < steps.size(); ++i) dead_reckoning = apply_odometry(dead_reckoning, steps[i].odometry);
  EXPECT_LT(distance(dead_reckoning, steps.back().pose), 0.2);
}

TEST(Trajectory, KidnapsJumpFarAndTheOdometryDoesNotShowIt) {
  const FieldModel field = field_preset("spl");  // the small field: the 2 m rule is hardest to meet
  TrajectoryParams params;
  params.kidnap_frames = {1, 50, 51, 120};
  const double dt = 1 / params.frame_rate;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const auto steps = make_trajectory(field, params, 150, seed);
    for (std::size_t i = 1; i < steps.size(); ++i) {
      const bool kidnap = i == 1 || i == 50 || i == 51 || i == 120;
      EXPECT_EQ(steps[i].kidnapped, kidnap) << i;
      const Odometry& odometry = steps[i].odometry;
      // Ordinary motion at every frame, kidnap or not (with room for the noise).
      EXPECT_LE(std::hypot(odometry.dx, odometry.dy), params.max_speed * dt + 0.02)
          << "seed " << seed << " frame " << i;
      EXPECT_LE(std::abs(odometry.dtheta), params.max_turn_rate * dt + 0.02) << "seed " << seed << " frame " << i;
      if (kidnap) {
        EXPECT_GE(distance(steps[i - 1].pose, steps[i].pose), params.kidnap_min_distance)
            << "seed " << seed << " frame " << i;
        // The true pose is not where the odometry says.
        EXPECT_GT(distance(apply_odometry(steps[i - 1].pose, steps[i].true_motion), steps[i].pose), 1.9);
      } else {
        EXPECT_LE(distance(steps[i - 1].pose, steps[i].pose), params.max_speed * dt + 1e-9);
      }
    }
  }
}

TEST(Trajectory, OdometryBetweenAndApplyOdometryAreInverse) {
  const RobotPose from{1.0, -2.0, 3.0}, to{1.3, -1.8, -3.1};
  const Odometry motion = odometry_between(from, to);
  EXPECT_NEAR(motion.dtheta, 2 * kPi - 6.1, 1e-12);  // wrapped across +-pi
  const RobotPose back = apply_odometry(from, motion);
  EXPECT_NEAR(back.x, to.x, 1e-12);
  EXPECT_NEAR(back.y, to.y, 1e-12);
  EXPECT_NEAR(back.theta, to.theta, 1e-12);
  // Driving forward 1 m facing +y moves the robot along the field's y axis.
  const RobotPose moved = apply_odometry({0, 0, kPi / 2}, {1, 0, 0});
  EXPECT_NEAR(moved.x, 0, 1e-12);
  EXPECT_NEAR(moved.y, 1, 1e-12);
}

TEST(Trajectory, TheNoiseModelIsTheStatedFormula) {
  OdometryNoise model;
  model.translation_per_metre = 0.1;
  model.translation_floor = 0.01;
  model.rotation_per_radian = 0.2;
  model.rotation_floor = 0.02;
  model.rotation_per_metre = 0.03;
  const Odometry motion{0.3, 0.4, -0.5};  // step 0.5 m
  EXPECT_NEAR(model.translation_sd(motion), 0.1 * 0.5 + 0.01, 1e-15);
  EXPECT_NEAR(model.rotation_sd(motion), 0.2 * 0.5 + 0.02 + 0.03 * 0.5, 1e-15);
  EXPECT_NE(OdometryNoise::model().find("translation_floor"), std::string::npos);
}

void expect_invalid(const TrajectoryParams& params, const std::string& field, int frames = 100) {
  try {
    make_trajectory(field_preset("msl"), params, frames, 1);
    ADD_FAILURE() << "accepted invalid " << field;
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find(field), std::string::npos) << error.what();
  }
}

TEST(Trajectory, InvalidParamsAreRejectedByName) {
  EXPECT_NO_THROW(TrajectoryParams{}.validate());
  const auto with = [](auto change) {
    TrajectoryParams params;
    change(params);
    return params;
  };
  expect_invalid(with([](TrajectoryParams& p) { p.frame_rate = 0; }), "frame_rate");
  expect_invalid(with([](TrajectoryParams& p) { p.max_speed = -1; }), "max_speed");
  expect_invalid(with([](TrajectoryParams& p) { p.max_speed = std::nan(""); }), "max_speed");
  expect_invalid(with([](TrajectoryParams& p) { p.max_acceleration = 0; }), "max_acceleration");
  expect_invalid(with([](TrajectoryParams& p) { p.max_turn_rate = 0; }), "max_turn_rate");
  expect_invalid(with([](TrajectoryParams& p) { p.max_angular_acceleration = -2; }), "max_angular_acceleration");
  expect_invalid(with([](TrajectoryParams& p) { p.field_margin = -0.1; }), "field_margin");
  expect_invalid(with([](TrajectoryParams& p) { p.waypoint_inset = -1; }), "waypoint_inset");
  expect_invalid(with([](TrajectoryParams& p) { p.strafe_probability = 1.5; }), "strafe_probability");
  expect_invalid(with([](TrajectoryParams& p) { p.kidnap_min_distance = -1; }), "kidnap_min_distance");
  expect_invalid(with([](TrajectoryParams& p) { p.kidnap_frames = {0}; }), "kidnap_frames");
  expect_invalid(with([](TrajectoryParams& p) { p.kidnap_frames = {5, 5}; }), "strictly increasing");
  expect_invalid(with([](TrajectoryParams& p) { p.kidnap_frames = {100}; }), "beyond the last frame 99");
  expect_invalid(with([](TrajectoryParams& p) {
                   p.kidnap_frames = {10};
                   p.kidnap_min_distance = 100;
                 }),
                 "kidnap_min_distance");
  expect_invalid(with([](TrajectoryParams& p) { p.odometry_noise.rotation_floor = -1; }),
                 "odometry_noise.rotation_floor");
  expect_invalid(TrajectoryParams{}, "frames", 0);
}

}  // namespace
}  // namespace fieldline
