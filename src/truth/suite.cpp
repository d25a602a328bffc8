#include "fieldline/truth/suite.hpp"

#include <cmath>

namespace fieldline {

namespace {

// Poses from SplitMix64(seed) on `drawn_on`, each made a scene by `make(pose)`, until one shows
// min_visible_line_px of line (at most max_tries); else the one that showed the most.
template <typename MakeScene>
SuiteScene draw_until_lines_show(const FieldModel& drawn_on, std::uint64_t seed, double min_visible_line_px,
                                 int max_tries, const MakeScene& make) {
  SplitMix64 engine(seed);
  SuiteScene best{make(RobotPose{}), {}};
  double best_length = -1;
  for (int attempt = 0; attempt < max_tries; ++attempt) {
    const RobotPose pose = random_pose(drawn_on, engine);
    Scene scene = make(pose);
    GroundTruth truth = ground_truth(scene);
    const double length = truth.visible_line_length();
    if (length > best_length) {
      best_length = length;
      best = {std::move(scene), std::move(truth)};
    }
    if (length >= min_visible_line_px) break;
  }
  return best;
}

}  // namespace

SuiteScene random_scene(const FieldModel& field, const PinholeCamera& camera, Look look, std::uint64_t seed,
                        double min_visible_line_px, int max_tries) {
  return draw_until_lines_show(field, seed, min_visible_line_px, max_tries,
                               [&](const RobotPose& pose) { return make_scene(field, camera, pose, look, seed); });
}

std::uint64_t suite_scene_seed(std::uint64_t suite_seed, int look_index, int index) {
  SplitMix64 mix(suite_seed * 0x100000001B3ULL + static_cast<std::uint64_t>(look_index) * 1000003ULL +
                 static_cast<std::uint64_t>(index));
  return mix.next();
}

}  // namespace fieldline

namespace fieldline {

namespace {
constexpr double kPi = 3.14159265358979323846;

std::uint8_t shade(SplitMix64& engine, double low, double high) {
  return static_cast<std::uint8_t>(std::lround(engine.uniform(low, high)));
}
}  // namespace

Scene make_varied_scene(const FieldModel& field, const SceneVariation& variation, const PinholeCamera& camera,
                        const RobotPose& pose, std::uint64_t seed) {
  Scene scene{field, camera, pose, Look::clean, seed, true, {}, std::nullopt, variation};
  scene.field.line_width = variation.value("line_width", "width_m");
  scene.variation->white_robots = false;
  // Objects stand within the drawn field of view (80 % of it), so that they occlude what the
  // camera sees rather than the field behind it.
  SplitMix64 engine(seed ^ 0x0B57AC1E5EEDULL);
  const double heading = pose.theta + camera.mount().yaw;
  const double half_view = 0.4 * variation.value("camera", "hfov_deg") * kPi / 180;
  const auto place = [&](double distance) {
    const double bearing = heading + engine.uniform(-half_view, half_view);
    return FieldPoint{pose.x + distance * std::cos(bearing), pose.y + distance * std::sin(bearing)};
  };
  // Every draw happens whether the family is applied or not, so families stay independent.
  const int max_robots = 12, max_people = 4;
  const double robot_count = variation.value("robots", "count");
  const double white_share = variation.value("robots", "white_share");
  const auto [robot_near, robot_far] = variation.range("robots", "distance_m");
  for (int r = 0; r < max_robots; ++r) {
    BoxObstacle robot;
    robot.centre = place(engine.uniform(robot_near, robot_far));
    robot.yaw = engine.uniform(-kPi, kPi);
    robot.half_length = robot.half_width = engine.uniform(0.15, 0.26);  // SPL to MSL sizes
    robot.height = engine.uniform(0.4, 0.8);
    const bool white = engine.uniform() < white_share;
    const int palette = static_cast<int>(engine.next() % 4);
    const double level = engine.uniform();
    if (white) {
      robot.red = robot.green = robot.blue = static_cast<std::uint8_t>(std::lround(225 + 20 * level));
    } else if (palette == 0) {  // black
      robot.red = robot.green = static_cast<std::uint8_t>(std::lround(15 + 40 * level));
      robot.blue = static_cast<std::uint8_t>(robot.red + 8);
    } else if (palette == 1) {  // grey
      robot.red = robot.green = robot.blue = static_cast<std::uint8_t>(std::lround(100 + 50 * level));
    } else if (palette == 2) {  // team blue
      robot.red = static_cast<std::uint8_t>(std::lround(20 + 30 * level));
      robot.green = static_cast<std::uint8_t>(std::lround(40 + 40 * level));
      robot.blue = static_cast<std::uint8_t>(std::lround(140 + 60 * level));
    } else {  // team red
      robot.red = static_cast<std::uint8_t>(std::lround(150 + 60 * level));
      robot.green = robot.blue = static_cast<std::uint8_t>(std::lround(25 + 30 * level));
    }
    if (variation.applied("robots") && r < static_cast<int>(std::floor(robot_count + 0.5))) {
      scene.robots.push_back(robot);
      scene.variation->white_robots = scene.variation->white_robots || white;
    }
  }
  const double people = variation.value("legs", "people");
  const auto [person_near, person_far] = variation.range("legs", "distance_m");
  for (int person = 0; person < max_people; ++person) {
    const FieldPoint at = place(engine.uniform(person_near, person_far));
    const double facing = engine.uniform(-kPi, kPi);
    const std::uint8_t trousers = shade(engine, 20, 90);
    const bool khaki = engine.uniform() < 0.3;
    for (double side : {-1.0, 1.0}) {
      BoxObstacle leg;
      leg.centre = {at.x - side * 0.11 * std::sin(facing), at.y + side * 0.11 * std::cos(facing)};
      leg.yaw = facing;
      leg.half_length = 0.07;
      leg.half_width = 0.06;
      leg.height = 0.85;
      leg.red = khaki ? static_cast<std::uint8_t>(trousers + 100) : trousers;
      leg.green = khaki ? static_cast<std::uint8_t>(trousers + 85) : trousers;
      leg.blue = khaki ? static_cast<std::uint8_t>(trousers + 40) : static_cast<std::uint8_t>(trousers + 15);
      if (variation.applied("legs") && person < static_cast<int>(std::floor(people + 0.5))) {
        scene.robots.push_back(leg);
      }
    }
  }
  const FieldPoint ball_at = place(variation.value("ball", "distance_m"));
  if (variation.applied("ball")) scene.ball = Ball{ball_at, 0.11};
  return scene;
}

SuiteScene random_varied_scene(const FieldModel& field, const SceneVariation& variation, int width, int height,
                               std::uint64_t seed, double min_visible_line_px, int max_tries) {
  const PinholeCamera camera = variation_camera(variation, width, height);
  // The line width is the scene's, so poses are drawn on the field the scene is rendered with.
  FieldModel drawn = field;
  drawn.line_width = variation.value("line_width", "width_m");
  return draw_until_lines_show(drawn, seed, min_visible_line_px, max_tries, [&](const RobotPose& pose) {
    return make_varied_scene(field, variation, camera, pose, seed);
  });
}

}  // namespace fieldline
