#include "fieldline/truth/scene.hpp"

#include <cmath>
#include <stdexcept>

namespace fieldline {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

const char* look_name(Look look) {
  switch (look) {
    case Look::clean: return "clean";
    case Look::noisy: return "noisy";
    case Look::hard: return "hard";
    case Look::dim: return "dim";
    case Look::sun: return "sun";
  }
  return "clean";
}

Look look_from_name(const std::string& name) {
  for (Look look : all_looks()) {
    if (name == look_name(look)) return look;
  }
  throw std::invalid_argument("unknown look '" + name + "' (known: clean, noisy, hard, dim, sun)");
}

std::vector<Look> all_looks() { return {Look::clean, Look::noisy, Look::hard, Look::dim, Look::sun}; }

std::uint64_t SplitMix64::next() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double SplitMix64::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

double SplitMix64::uniform(double low, double high) { return low + (high - low) * uniform(); }

double SplitMix64::normal() {
  double sum = 0;
  for (int i = 0; i < 12; ++i) sum += uniform();
  return sum - 6.0;
}

double hash_unit(std::int64_t a, std::int64_t b, std::uint64_t seed) {
  SplitMix64 mix(seed ^ (static_cast<std::uint64_t>(a) * 0x9E3779B97F4A7C15ULL) ^
                 (static_cast<std::uint64_t>(b) * 0xC2B2AE3D27D4EB4FULL));
  mix.next();
  return mix.uniform();
}

RobotPose random_pose(const FieldModel& field, SplitMix64& engine) {
  const double border_x = field.carpet_half_length - field.length / 2;
  const double border_y = field.carpet_half_width - field.width / 2;
  RobotPose pose;
  pose.x = engine.uniform(-field.length / 2 - border_x / 2, field.length / 2 + border_x / 2);
  pose.y = engine.uniform(-field.width / 2 - border_y / 2, field.width / 2 + border_y / 2);
  pose.theta = engine.uniform(-kPi, kPi);
  return pose;
}

Scene make_scene(const FieldModel& field, const PinholeCamera& camera, const RobotPose& pose, Look look,
                 std::uint64_t seed) {
  Scene scene{field, camera, pose, look, seed, true, {}, std::nullopt, std::nullopt};
  if (look != Look::hard) return scene;
  SplitMix64 engine(seed ^ 0x5EED0B57AC1E5ULL);
  const double heading = pose.theta + camera.mount().yaw;
  const int robots = 3 + static_cast<int>(engine.next() % 3);
  for (int r = 0; r < robots; ++r) {
    const double distance = engine.uniform(1.5, 6.0);
    const double bearing = heading + engine.uniform(-0.6, 0.6);
    BoxObstacle robot;
    robot.centre = {pose.x + distance * std::cos(bearing), pose.y + distance * std::sin(bearing)};
    robot.yaw = engine.uniform(-kPi, kPi);
    const auto shade = static_cast<std::uint8_t>(engine.uniform(15, 55));
    robot.red = robot.green = shade;
    robot.blue = static_cast<std::uint8_t>(shade + 8);
    scene.robots.push_back(robot);
  }
  const double distance = engine.uniform(1.0, 4.0);
  const double bearing = heading + engine.uniform(-0.4, 0.4);
  scene.ball = Ball{{pose.x + distance * std::cos(bearing), pose.y + distance * std::sin(bearing)}, 0.11};
  return scene;
}

}  // namespace fieldline
