#pragma once
// Odometry: a robot's motion between two instants in the earlier pose's robot frame, and the
// noise model the renderer draws from and the tracker predicts with.
//
// Noise model (independent per increment and component; step = |(dx, dy)| and turn = |dtheta|
// of the true motion):
//   dx, dy += N(0, sd_t^2) each,  dtheta += N(0, sd_r^2)
//   sd_t = translation_per_metre * step + translation_floor
//   sd_r = rotation_per_radian * turn + rotation_floor + rotation_per_metre * step

#include <string>

#include "fieldline/geometry/camera.hpp"

namespace fieldline {

/// A motion in the robot frame at its start (x forward, y left).
struct Odometry {
  double dx = 0;      ///< metres
  double dy = 0;      ///< metres
  double dtheta = 0;  ///< radians, counter-clockwise
};

/// Angle wrapped to (-pi, pi].
double wrap_angle(double angle);

/// The motion from `from` to `to`, in `from`'s robot frame; dtheta wrapped.
Odometry odometry_between(const RobotPose& from, const RobotPose& to);
/// `pose` moved by `motion` (given in `pose`'s robot frame); theta wrapped.
RobotPose apply_odometry(const RobotPose& pose, const Odometry& motion);

/// The noise model above, by its five coefficients.
struct OdometryNoise {
  double translation_per_metre = 0.05;  ///< sd of dx and dy per metre driven (wheel slip)
  double translation_floor = 0.001;     ///< m, sd of dx and dy per increment even when standing
  double rotation_per_radian = 0.05;    ///< sd of dtheta per radian turned
  double rotation_floor = 0.001;        ///< rad, sd of dtheta per increment even when standing
  double rotation_per_metre = 0.02;     ///< rad, sd of dtheta per metre driven

  double translation_sd(const Odometry& true_motion) const;  ///< sd_t, metres
  double rotation_sd(const Odometry& true_motion) const;     ///< sd_r, radians
  /// The model as one line of text, for sequence files.
  static std::string model();
};

/// Each coefficient in 0..1; throws std::invalid_argument naming it ("odometry_noise.<name> ...").
void validate(const OdometryNoise& noise);

}  // namespace fieldline
