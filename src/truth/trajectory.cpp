#include "fieldline/truth/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "fieldline/truth/scene.hpp"

namespace fieldline {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Waypoints closer than this count as reached: the next one is drawn.
constexpr double kArrivalRadius = 0.2;
// Braking profiles use this share of the acceleration limits, so the capped controller can
// always follow them even while it also steers sideways.
constexpr double kBrakingShare = 0.5;
// Draws for a kidnap position far enough away before falling back to the farthest corner.
constexpr int kKidnapDraws = 64;

std::string text(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void require_positive(double value, const char* name) {
  if (!(value > 0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string(name) + " must be positive and finite (got " + text(value) + ")");
  }
}

void require_non_negative(double value, const char* name) {
  if (!(value >= 0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string(name) + " must be >= 0 and finite (got " + text(value) + ")");
  }
}

// Speed that can still stop within `distance` at the braking share of `acceleration`.
double braking_speed(double distance, double acceleration) {
  return std::sqrt(2 * kBrakingShare * acceleration * std::max(distance, 0.0));
}

struct Waypoint {
  FieldPoint position;
  double cruise_speed = 0;
  bool strafe = false;
  double heading = 0;  ///< the target heading when strafing
};

class Driver {
 public:
  Driver(const TrajectoryParams& params, AllowedArea area, std::uint64_t seed)
      : p_(params), area_(area), engine_(seed) {
    region_ = {std::max(area.half_length - params.waypoint_inset, 0.0),
               std::max(area.half_width - params.waypoint_inset, 0.0)};
    position_ = random_point();
    heading_ = engine_.uniform(-kPi, kPi);
    waypoint_ = random_waypoint();
  }

  RobotPose pose() const { return {position_.x, position_.y, heading_}; }

  void step() {
    const double dt = 1.0 / p_.frame_rate;
    FieldPoint to{waypoint_.position.x - position_.x, waypoint_.position.y - position_.y};
    double distance = std::hypot(to.x, to.y);
    if (distance < kArrivalRadius) {
      waypoint_ = random_waypoint();
      to = {waypoint_.position.x - position_.x, waypoint_.position.y - position_.y};
      distance = std::hypot(to.x, to.y);
    }
    // Translation: towards the waypoint, braked for the waypoint and for the area's edges.
    FieldPoint wanted{0, 0};
    if (distance > 1e-9) {
      const double speed = std::min(waypoint_.cruise_speed, braking_speed(distance, p_.max_acceleration));
      wanted = {to.x / distance * speed, to.y / distance * speed};
    }
    wanted.x = brake_at_edges(wanted.x, position_.x, area_.half_length);
    wanted.y = brake_at_edges(wanted.y, position_.y, area_.half_width);
    FieldPoint change{wanted.x - velocity_.x, wanted.y - velocity_.y};
    const double needed = std::hypot(change.x, change.y) / dt;
    if (needed > p_.max_acceleration) {
      const double scale = p_.max_acceleration / needed;
      change = {change.x * scale, change.y * scale};
    }
    velocity_ = {velocity_.x + change.x, velocity_.y + change.y};
    const double speed = std::hypot(velocity_.x, velocity_.y);
    if (speed > p_.max_speed) velocity_ = {velocity_.x * p_.max_speed / speed, velocity_.y * p_.max_speed / speed};
    position_ = {position_.x + velocity_.x * dt, position_.y + velocity_.y * dt};
    // The edge braking keeps the robot inside; this only absorbs rounding.
    position_.x = std::clamp(position_.x, -area_.half_length, area_.half_length);
    position_.y = std::clamp(position_.y, -area_.half_width, area_.half_width);

    // Rotation: towards the target heading, with the same braking profile.
    double target = heading_;
    if (waypoint_.strafe) {
      target = waypoint_.heading;
    } else if (distance > kArrivalRadius) {
      target = std::atan2(to.y, to.x);
    }
    const double error = wrap_angle(target - heading_);
    const double wanted_rate =
        std::copysign(std::min(p_.max_turn_rate, braking_speed(std::abs(error), p_.max_angular_acceleration)), error);
    const double max_rate_change = p_.max_angular_acceleration * dt;
    turn_rate_ += std::clamp(wanted_rate - turn_rate_, -max_rate_change, max_rate_change);
    turn_rate_ = std::clamp(turn_rate_, -p_.max_turn_rate, p_.max_turn_rate);
    heading_ = wrap_angle(heading_ + turn_rate_ * dt);
  }

  // Picked up and put down elsewhere, still driving as before in its own frame (the wheels do
  // not know), towards a new waypoint.
  void teleport(double min_distance) {
    FieldPoint chosen = position_;
    bool found = false;
    for (int draw = 0; draw < kKidnapDraws && !found; ++draw) {
      chosen = random_point();
      // A penalised robot is put back in its own half (x <= 0).
      if (p_.kidnap_to_own_half) chosen.x = -std::abs(chosen.x);
      found = std::hypot(chosen.x - position_.x, chosen.y - position_.y) >= min_distance;
    }
    if (!found) {
      // The corner of the waypoint region farthest from here.
      chosen = {position_.x > 0 ? -region_.half_length : region_.half_length,
                position_.y > 0 ? -region_.half_width : region_.half_width};
      if (std::hypot(chosen.x - position_.x, chosen.y - position_.y) < min_distance) {
        throw std::invalid_argument("kidnap_min_distance " + text(min_distance) +
                                    " m does not fit the waypoint area of this field");
      }
    }
    const double new_heading = engine_.uniform(-kPi, kPi);
    const double rotation = new_heading - heading_;
    velocity_ = {velocity_.x * std::cos(rotation) - velocity_.y * std::sin(rotation),
                 velocity_.x * std::sin(rotation) + velocity_.y * std::cos(rotation)};
    position_ = chosen;
    heading_ = new_heading;
    waypoint_ = random_waypoint();
  }

 private:
  FieldPoint random_point() {
    const double x = engine_.uniform(-region_.half_length, region_.half_length);
    return {x, engine_.uniform(-region_.half_width, region_.half_width)};
  }

  Waypoint random_waypoint() {
    Waypoint w;
    w.position = random_point();
    w.cruise_speed = p_.max_speed * engine_.uniform(0.3, 1.0);
    w.strafe = engine_.uniform() < p_.strafe_probability;
    w.heading = engine_.uniform(-kPi, kPi);
    return w;
  }

  // The wanted velocity along one axis, capped so that the robot can still stop at the edge.
  double brake_at_edges(double wanted, double position, double half_extent) const {
    if (wanted > 0) return std::min(wanted, braking_speed(half_extent - position, p_.max_acceleration));
    if (wanted < 0) return std::max(wanted, -braking_speed(half_extent + position, p_.max_acceleration));
    return wanted;
  }

  const TrajectoryParams& p_;
  AllowedArea area_;
  AllowedArea region_;  // where waypoints are drawn
  SplitMix64 engine_;
  FieldPoint position_;
  FieldPoint velocity_{0, 0};
  double heading_ = 0;
  double turn_rate_ = 0;
  Waypoint waypoint_;
};

}  // namespace

void TrajectoryParams::validate() const {
  require_positive(frame_rate, "frame_rate");
  require_positive(max_speed, "max_speed");
  require_positive(max_acceleration, "max_acceleration");
  require_positive(max_turn_rate, "max_turn_rate");
  require_positive(max_angular_acceleration, "max_angular_acceleration");
  require_non_negative(field_margin, "field_margin");
  require_non_negative(waypoint_inset, "waypoint_inset");
  if (!(strafe_probability >= 0 && strafe_probability <= 1)) {
    throw std::invalid_argument("strafe_probability must be in [0, 1] (got " + text(strafe_probability) + ")");
  }
  require_non_negative(kidnap_min_distance, "kidnap_min_distance");
  for (std::size_t i = 0; i < kidnap_frames.size(); ++i) {
    if (kidnap_frames[i] < 1) {
      throw std::invalid_argument("kidnap_frames: frame " + std::to_string(kidnap_frames[i]) +
                                  " must be >= 1 (frame 0 is the start)");
    }
    if (i > 0 && kidnap_frames[i] <= kidnap_frames[i - 1]) {
      throw std::invalid_argument("kidnap_frames must be strictly increasing (got " +
                                  std::to_string(kidnap_frames[i - 1]) + " then " + std::to_string(kidnap_frames[i]) +
                                  ")");
    }
  }
  require_non_negative(odometry_noise.translation_per_metre, "odometry_noise.translation_per_metre");
  require_non_negative(odometry_noise.translation_floor, "odometry_noise.translation_floor");
  require_non_negative(odometry_noise.rotation_per_radian, "odometry_noise.rotation_per_radian");
  require_non_negative(odometry_noise.rotation_floor, "odometry_noise.rotation_floor");
  require_non_negative(odometry_noise.rotation_per_metre, "odometry_noise.rotation_per_metre");
}

AllowedArea allowed_area(const FieldModel& field, const TrajectoryParams& params) {
  return {std::min(field.length / 2 + params.field_margin, field.carpet_half_length),
          std::min(field.width / 2 + params.field_margin, field.carpet_half_width)};
}

std::vector<TrajectoryStep> make_trajectory(const FieldModel& field, const TrajectoryParams& params, int frames,
                                            std::uint64_t seed) {
  params.validate();
  if (frames < 1) throw std::invalid_argument("frames must be >= 1 (got " + std::to_string(frames) + ")");
  if (!params.kidnap_frames.empty() && params.kidnap_frames.back() >= frames) {
    throw std::invalid_argument("kidnap_frames: frame " + std::to_string(params.kidnap_frames.back()) +
                                " is beyond the last frame " + std::to_string(frames - 1));
  }
  const AllowedArea area = allowed_area(field, params);
  if (!(area.half_length > 0 && area.half_width > 0)) {
    throw std::invalid_argument("field '" + field.name + "' has no area to drive on");
  }
  Driver driver(params, area, seed);
  SplitMix64 noise(seed ^ 0x0D0E7E7ULL);
  const OdometryNoise& model = params.odometry_noise;
  std::vector<TrajectoryStep> steps;
  steps.reserve(static_cast<std::size_t>(frames));
  std::size_t next_kidnap = 0;
  for (int frame = 0; frame < frames; ++frame) {
    TrajectoryStep step;
    step.frame = frame;
    step.time = frame / params.frame_rate;
    if (frame > 0) {
      const RobotPose previous = driver.pose();
      driver.step();
      step.true_motion = odometry_between(previous, driver.pose());
      const double sd_t = model.translation_sd(step.true_motion);
      const double sd_r = model.rotation_sd(step.true_motion);
      step.odometry.dx = step.true_motion.dx + sd_t * noise.normal();
      step.odometry.dy = step.true_motion.dy + sd_t * noise.normal();
      step.odometry.dtheta = step.true_motion.dtheta + sd_r * noise.normal();
      if (next_kidnap < params.kidnap_frames.size() && params.kidnap_frames[next_kidnap] == frame) {
        driver.teleport(params.kidnap_min_distance);
        step.kidnapped = true;
        ++next_kidnap;
      }
    }
    step.pose = driver.pose();
    steps.push_back(step);
  }
  return steps;
}

}  // namespace fieldline
