#pragma once
// Fields and suites from YAML files, and the small text values the command's flags take.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "fieldline/config/config_error.hpp"
#include "fieldline/geometry/camera.hpp"
#include "fieldline/geometry/field_model.hpp"
#include "fieldline/truth/scene.hpp"

namespace fieldline::config {

/// A preset name ("msl", "msl18x12", "spl", "kidsize") or a YAML file:
///   preset: msl                 # optional: start from a preset's letters
///   league: msl                 # msl | spl | kidsize (which letters mean what)
///   measured_to: outer_line_edge   # or line_centre
///   letters: {A: 22.0, B: 14.0, ...}   # metres; override the preset's
/// Throws ConfigError naming the file and key.
FieldModel load_field(const std::string& preset_or_path);

/// "X,Y,THETA" (metres, metres, radians). Throws ConfigError.
RobotPose parse_pose(const std::string& text);
/// Largest width or height `render` and suites draw: the renderer needs about 24 bytes per
/// pixel, so 4096x4096 is about 400 MB and 16384x16384 would be 6.4 GB.
inline constexpr int kMaxRenderSide = 4096;
/// "WxH", each in 2..kMaxRenderSide. Throws ConfigError.
std::pair<int, int> parse_size(const std::string& text);
/// Throws ConfigError (naming `source`) if the camera's image is over kMaxRenderSide.
void check_render_size(const PinholeCamera& camera, const std::string& source);

/// A split of a randomised suite: the seeds first..last (inclusive), one randomised scene each.
struct SuiteSplit {
  std::string name;  ///< "tuning" or "held_out"
  std::uint64_t first_seed = 0, last_seed = 0;
};

/// A suite of rendered scenes (bench/standard_suite.yaml; bench/randomised_suite.yaml adds
/// `splits` and `randomised`).
struct SuiteSpec {
  std::string name = "suite";
  std::string field = "msl";
  std::string camera;  ///< resolved path
  std::uint64_t seed = 1;
  int scenes_per_look = 25;
  std::vector<Look> looks;
  std::vector<std::pair<int, int>> sizes;
  bool colour = true;
  double min_visible_line_px = 100;
  /// With splits: per split, scenes_per_look preset scenes per look (seeded from the split's
  /// first seed) and one randomised scene per seed of the split.
  std::vector<SuiteSplit> splits;
  /// The randomised scenes' distribution; every family and parameter must be written in the file.
  VariationSpec variation;
};
/// Throws ConfigError. Relative paths in the file are relative to the file.
SuiteSpec load_suite(const std::string& path);

}  // namespace fieldline::config
