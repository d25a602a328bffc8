#include "fieldline/geometry/odometry.hpp"

#include <cmath>
#include <stdexcept>

namespace fieldline {

double wrap_angle(double angle) {
  constexpr double kPi = 3.14159265358979323846;
  if (!std::isfinite(angle)) return angle;
  angle = std::remainder(angle, 2 * kPi);
  return angle <= -kPi ? angle + 2 * kPi : angle;
}

Odometry odometry_between(const RobotPose& from, const RobotPose& to) {
  const FieldPoint local = field_to_robot(from, {to.x, to.y});
  return {local.x, local.y, wrap_angle(to.theta - from.theta)};
}

RobotPose apply_odometry(const RobotPose& pose, const Odometry& motion) {
  const FieldPoint moved = robot_to_field(pose, {motion.dx, motion.dy});
  return {moved.x, moved.y, wrap_angle(pose.theta + motion.dtheta)};
}

double OdometryNoise::translation_sd(const Odometry& m) const {
  return translation_per_metre * std::hypot(m.dx, m.dy) + translation_floor;
}

double OdometryNoise::rotation_sd(const Odometry& m) const {
  return rotation_per_radian * std::abs(m.dtheta) + rotation_floor + rotation_per_metre * std::hypot(m.dx, m.dy);
}

std::string OdometryNoise::model() {
  return "dx, dy += N(0, sd_t^2) each, dtheta += N(0, sd_r^2), independent per frame; "
         "sd_t = translation_per_metre * step + translation_floor; "
         "sd_r = rotation_per_radian * |turn| + rotation_floor + rotation_per_metre * step; "
         "step = |(dx, dy)| and turn = dtheta of the true motion in the previous pose's robot frame";
}

void validate(const OdometryNoise& n) {
  const std::pair<const char*, double> fields[] = {{"translation_per_metre", n.translation_per_metre},
                                                   {"translation_floor", n.translation_floor},
                                                   {"rotation_per_radian", n.rotation_per_radian},
                                                   {"rotation_floor", n.rotation_floor},
                                                   {"rotation_per_metre", n.rotation_per_metre}};
  for (const auto& [name, value] : fields) {
    if (!(value >= 0 && value <= 1)) {
      throw std::invalid_argument(std::string("odometry_noise.") + name + " must be in 0..1, got " +
                                  std::to_string(value));
    }
  }
}

}  // namespace fieldline
