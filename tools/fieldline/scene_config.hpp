#pragma once
// Loading fields, cameras and suites from YAML, and the ground-truth JSON files.

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fieldline/geometry/camera.hpp"
#include "fieldline/geometry/field_model.hpp"
#include "fieldline/truth/renderer.hpp"
#include "fieldline/truth/scoring.hpp"

namespace fieldline::cli {

/// A preset name ("msl", "msl18x12", "spl", "kidsize") or a YAML file:
///   preset: msl                 # optional: start from a preset's letters
///   league: msl                 # msl | spl | kidsize (which letters mean what)
///   measured_to: outer_line_edge   # or line_centre
///   letters: {A: 22.0, B: 14.0, ...}   # metres; override the preset's
/// Throws ConfigError (config.hpp) naming the file and key.
FieldModel load_field(const std::string& preset_or_path);

/// A pinhole camera YAML file:
///   type: pinhole
///   width: 640
///   height: 480
///   fx: 320.0
///   fy: 320.0
///   cx: 319.5
///   cy: 239.5
///   distortion: [k1, k2, p1, p2, k3]    # OpenCV's order; optional
///   mount: {height: 0.75, pitch: 0.35, roll: 0, yaw: 0, x_offset: 0, y_offset: 0}   # m, rad
PinholeCamera load_pinhole_camera(const std::string& path);

/// An omnidirectional camera YAML file:
///   type: omni
///   width: 460
///   height: 460
///   centre: [230, 230]
///   rotation: 0                     # rad
///   table: [[radius_px, distance_m], ...]   # strictly increasing
OmniCamera load_omni_camera(const std::string& path);

nlohmann::json camera_to_json(const PinholeCamera& camera);
nlohmann::json pose_to_json(const RobotPose& pose);

/// "X,Y,THETA" (metres, metres, radians). Throws ConfigError.
RobotPose parse_pose(const std::string& text);
/// Largest width or height `render` and suites draw: the renderer needs about 24 bytes per
/// pixel, so 4096x4096 is about 400 MB and 16384x16384 would be 6.4 GB.
inline constexpr int kMaxRenderSide = 4096;
/// "WxH", each in 2..kMaxRenderSide. Throws ConfigError.
std::pair<int, int> parse_size(const std::string& text);
/// Throws ConfigError (naming `source`) if the camera's image is over kMaxRenderSide.
void check_render_size(const PinholeCamera& camera, const std::string& source);

/// Ground truth file: {"width", "height", "pose", "camera", "look", "seed", "field",
/// "lines": [{"line": name, "samples": [[u, v, half_width], ...]}], "limits": [...]}.
nlohmann::json truth_to_json(const GroundTruth& truth);
/// Throws ConfigError for a malformed file.
GroundTruth truth_from_json(const nlohmann::json& json, const std::string& source);

/// The segments of one `fieldline detect` JSON object (its "segments" list). Throws ConfigError.
std::vector<DetectedSegment> segments_from_json(const nlohmann::json& json, const std::string& source);

nlohmann::json score_to_json(const Score& score);

/// A suite of rendered scenes (bench/standard_suite.yaml).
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
};
/// Throws ConfigError. Relative paths in the file are relative to the file.
SuiteSpec load_suite(const std::string& path);

}  // namespace fieldline::cli
