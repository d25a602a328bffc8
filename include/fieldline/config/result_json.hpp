#pragma once
// The detectors' results as JSON, the objects `fieldline detect` writes (one per image).

#include <string>

#include <nlohmann/json.hpp>

#include "fieldline/config/detector_config.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"

namespace fieldline::config {

/// JSON text for output. Strings that are not valid UTF-8 (a file name in another encoding)
/// get U+FFFD for each bad byte instead of making dump() throw.
inline std::string json_text(const nlohmann::json& json, int indent = -1) {
  return json.dump(indent, ' ', false, nlohmann::json::error_handler_t::replace);
}

/// Paper mode: {"image", "width", "height", "mode", "params", "points", "segments", "transitions",
/// "features" (always empty: the paper's method finds none), "timing_us"}.
nlohmann::json result_to_json(const std::string& image_path, const DetectorConfig& config, const PaperResult& result);

/// Robust mode: {"image", "width", "height", "mode", "params", "trigger", "field_boundary",
/// "segments": [{"start", "end", "width", "support", "confidence", "circle" (only on a chord of
/// features.ellipses[circle])}], "candidates", "rejected": {reason: count}, "features",
/// "timing_us"}.
nlohmann::json result_to_json(const std::string& image_path, const DetectorConfig& config, const RobustResult& result);

/// {"ellipses": [{"centre": [x, y], "axes": [semi-major, semi-minor], "angle_deg", "rms_px",
/// "points", "chords", "coverage", "arc_bins"}], "intersections": [{"at": [x, y], "type": "L" | "T" |
/// "X", "segments": [first, second], "angle_deg"}]}: pixels, the major axis's angle from +x towards
/// +y (down). Numbers are rounded to 0.001.
nlohmann::json features_to_json(const FieldFeatures& features);

/// The "features" of a detection result (as features_to_json writes it; only centre, axes,
/// angle_deg and at, type are required); empty when it has none. Throws ConfigError naming
/// `source` and the bad field.
FieldFeatures features_from_json(const nlohmann::json& result, const std::string& source);

}  // namespace fieldline::config
