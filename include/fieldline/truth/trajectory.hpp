#pragma once
// A robot's motion over the field at a camera's frame rate, for rendered localization sequences:
// smooth, within a real robot's speed, turn-rate and acceleration limits, random but seeded, on
// the carpet, with noisy odometry and optional kidnaps (the robot picked up and put down
// elsewhere, as after a penalty).
//
// The motion: the robot drives towards random waypoints on the field. Its velocity (field frame)
// is steered towards "waypoint direction at a cruise speed", braking so that it could stop at
// the waypoint with half its acceleration limit; the acceleration is capped at max_acceleration.
// It is omnidirectional, like an MSL robot: for each waypoint it either faces its direction of
// travel or, with probability strafe_probability, turns to a random heading and strafes. The
// heading follows its target in the same way, capped at max_turn_rate and
// max_angular_acceleration. Near the edge of the allowed area the outward velocity is braked the
// same way, so a pose never leaves the field lines plus field_margin (and never the carpet).
//
// Odometry noise model (independent per frame and per component; step = |(dx, dy)| and
// turn = |dtheta| of the TRUE motion in the previous pose's robot frame):
//   dx_measured     = dx     + N(0, sd_t^2),   dy_measured = dy + N(0, sd_t^2),
//   dtheta_measured = dtheta + N(0, sd_r^2),
//   sd_t = translation_per_metre * step + translation_floor
//   sd_r = rotation_per_radian * turn + rotation_floor + rotation_per_metre * step
// The normal deviates are SplitMix64::normal (Irwin-Hall: sd 1, bounded at +-6 sd).
//
// Everything random comes from the seed through SplitMix64 (scene.hpp), with separate streams
// for the motion and the odometry noise: the same seed gives the same trajectory on every machine,
// and changing the noise model does not change the true poses.

#include <cstdint>
#include <string>
#include <vector>

#include "fieldline/geometry/camera.hpp"
#include "fieldline/geometry/field_model.hpp"
#include "fieldline/geometry/odometry.hpp"

namespace fieldline {

struct TrajectoryParams {
  double frame_rate = 30;                 ///< Hz, frames per second; > 0
  double max_speed = 1.5;                 ///< m/s, an MSL robot's typical top speed; > 0
  double max_acceleration = 2.0;          ///< m/s^2; > 0
  double max_turn_rate = 2.0;             ///< rad/s; > 0
  double max_angular_acceleration = 4.0;  ///< rad/s^2; > 0
  /// Metres the robot may go outside the field lines (touch and goal lines); the allowed area is
  /// also cut at the carpet's edge. >= 0.
  double field_margin = 0.5;
  /// Metres the waypoints stay inside the allowed area (room to brake). >= 0.
  double waypoint_inset = 0.5;
  /// Share of waypoints driven to at a random heading (strafing) rather than facing the way. [0, 1].
  double strafe_probability = 0.5;
  /// Frame indices at which the robot is teleported to a random heading and a random position at
  /// least kidnap_min_distance away. Each >= 1, strictly increasing, below the frame count.
  std::vector<int> kidnap_frames;
  double kidnap_min_distance = 2.0;  ///< metres; >= 0
  /// Kidnaps land in the own half (x <= 0), as a penalised robot is put back; otherwise anywhere.
  bool kidnap_to_own_half = false;
  OdometryNoise odometry_noise;

  /// Throws std::invalid_argument naming the field (e.g. "max_speed must be positive ...").
  void validate() const;
};

struct TrajectoryStep {
  int frame = 0;
  double time = 0;  ///< seconds, frame / frame_rate
  RobotPose pose;   ///< true pose, theta in [-pi, pi]
  /// Measured motion since the previous frame, in the previous pose's robot frame, with the noise
  /// model applied; zeros at frame 0. On a kidnap frame it is the ordinary motion the wheels made,
  /// not the teleport: the jump is what a localizer must notice on its own.
  Odometry odometry;
  Odometry true_motion;  ///< the same without noise (on a kidnap frame: without the teleport)
  bool kidnapped = false;
};

/// `frames` steps (>= 1) of a smooth random motion on `field`, starting at rest at a random pose.
/// Deterministic for (field, params, frames, seed). Throws std::invalid_argument for invalid
/// params, frames < 1, a kidnap frame at or beyond `frames`, or a field too small for the
/// allowed area or the kidnap distance.
std::vector<TrajectoryStep> make_trajectory(const FieldModel& field, const TrajectoryParams& params, int frames,
                                            std::uint64_t seed);

/// The area poses stay in: |x| <= half_length, |y| <= half_width (the field lines plus the
/// margin, cut at the carpet).
struct AllowedArea {
  double half_length = 0;
  double half_width = 0;
};
AllowedArea allowed_area(const FieldModel& field, const TrajectoryParams& params);

}  // namespace fieldline
