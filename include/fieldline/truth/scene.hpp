#pragma once
// A synthetic scene: a field, a camera on a robot, the looks of real venues, and objects
// standing on the field. Everything random comes from one seed through SplitMix64, with
// no standard-library distributions, so a scene is the same on every machine.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fieldline/geometry/camera.hpp"
#include "fieldline/geometry/field_model.hpp"
#include "fieldline/truth/variation.hpp"

namespace fieldline {

/// How the venue looks.
enum class Look : std::uint8_t {
  clean,  ///< flat carpet, sharp lines, no noise
  noisy,  ///< sensor noise, blur, an illumination gradient
  hard,   ///< noisy plus strong noise, robots occluding lines and a ball
  dim,    ///< low contrast: white lines only ~40 grey levels above the carpet (a fixed trigger of 50 fails)
  sun,    ///< bright, irregular sun patches on the carpet, brighter but still green
};

const char* look_name(Look look);
/// Throws std::invalid_argument for an unknown name.
Look look_from_name(const std::string& name);
std::vector<Look> all_looks();

/// SplitMix64 (Steele, Lea, Flood 2014): tiny, fast, and specified bit for bit.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  double uniform();                         ///< [0, 1)
  double uniform(double low, double high);  ///< [low, high)
  double normal();                          ///< mean 0, sd 1 (Irwin-Hall sum of 12 uniforms)

 private:
  std::uint64_t state_;
};

/// Hash of integers to [0, 1), for textures fixed to the ground.
double hash_unit(std::int64_t a, std::int64_t b, std::uint64_t seed);

/// A box standing on the ground (a robot), in field coordinates.
struct BoxObstacle {
  FieldPoint centre;
  double half_length = 0.26, half_width = 0.26, height = 0.8, yaw = 0;
  std::uint8_t red = 30, green = 30, blue = 35;
};

struct Ball {
  FieldPoint centre;
  double radius = 0.11;
};

struct Scene {
  FieldModel field;
  PinholeCamera camera;
  RobotPose pose;
  Look look = Look::clean;
  std::uint64_t seed = 0;
  bool goals = true;
  std::vector<BoxObstacle> robots;  ///< robots, and in randomised scenes people's legs too
  std::optional<Ball> ball;
  /// A randomised scene's drawn lighting, faults, carpet and occluder settings (variation.hpp);
  /// absent for the five looks, which render as they always have.
  std::optional<SceneVariation> variation;
};

/// A scene with the look's objects: `hard` gets 3 to 5 robots and a ball in front of the camera,
/// the others none. Deterministic for (look, seed).
Scene make_scene(const FieldModel& field, const PinholeCamera& camera, const RobotPose& pose, Look look,
                 std::uint64_t seed);

/// A pose drawn uniformly over the field (inside the lines plus half the border) with a uniform
/// heading, deterministic for the engine state.
RobotPose random_pose(const FieldModel& field, SplitMix64& engine);

}  // namespace fieldline
