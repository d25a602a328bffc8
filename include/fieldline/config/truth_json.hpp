#pragma once
// The renderer's ground truth, the detectors' segments and the scores as JSON: what
// `fieldline render` writes and `fieldline eval` reads.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fieldline/config/config_error.hpp"
#include "fieldline/geometry/camera.hpp"
#include "fieldline/truth/renderer.hpp"
#include "fieldline/truth/scene.hpp"
#include "fieldline/truth/scoring.hpp"

namespace fieldline::config {

/// {"x", "y", "theta"} (metres, metres, radians).
nlohmann::json pose_to_json(const RobotPose& pose);
/// pose_to_json's object back; anything but finite x, y and theta is a ConfigError naming `where`.
RobotPose pose_from_json(const nlohmann::json& json, const std::string& where);

/// Ground truth file: {"width", "height", "pose", "camera", "look", "seed", "field",
/// "lines": [{"line": name, "samples": [[u, v, half_width], ...]}], "limits": [...], "features":
/// {"intersections": [{"at": [u, v], "type": "L" | "T" | "X", "lines": [first, second], "complete"}],
/// "ellipses": [{"arc", "centre": [u, v], "axes": [semi-major, semi-minor], "angle_deg",
/// "visible_fraction"}]}} (feature_truth.hpp; a file without "features" reads as none).
nlohmann::json truth_to_json(const GroundTruth& truth);
/// A rendered scene's truth file: truth_to_json's keys plus "image" (the image's file name), "field"
/// (the preset or file it was drawn on), "look", "seed", "camera", "robots" and "ball".
nlohmann::json scene_to_json(const Scene& scene, const GroundTruth& truth, const std::string& image,
                             const std::string& field);
/// Throws ConfigError for a malformed file.
GroundTruth truth_from_json(const nlohmann::json& json, const std::string& source);

/// The segments of one `fieldline detect` JSON object (its "segments" list). Throws ConfigError.
std::vector<DetectedSegment> segments_from_json(const nlohmann::json& json, const std::string& source);

nlohmann::json score_to_json(const Score& score);

}  // namespace fieldline::config
