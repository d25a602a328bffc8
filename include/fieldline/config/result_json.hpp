#pragma once
// The detectors' results as JSON, the objects `fieldline detect` writes (one per image).

#include <cmath>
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

/// `value` to a multiple of `unit` (0.01 for pixel coordinates, 1e-4 for scores and
/// confidences): output numbers carry the digits they mean, not the last bits of a double.
/// Non-finite values stay as they are, and -0 becomes 0.
inline double round_to(double value, double unit) {
  if (!std::isfinite(value)) return value;
  // Units of 1/N (0.01, 1e-4) divide by N, so that 3333 * 1e-4 prints as 0.3333, not 0.33330000000000004.
  const double per_unit = std::round(1 / unit);
  const bool decimal = per_unit >= 1 && std::abs(per_unit * unit - 1) < 1e-12;
  const double scaled = decimal ? std::round(value * per_unit) : std::round(value / unit);
  const double result = decimal ? scaled / per_unit : scaled * unit;
  // A value too large for the unit to mean anything is left as it is.
  if (!std::isfinite(scaled) || !std::isfinite(result)) return value;
  return result + 0.0;  // + 0.0: no "-0"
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
