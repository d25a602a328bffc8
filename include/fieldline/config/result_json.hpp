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
/// "timing_us"}.
nlohmann::json result_to_json(const std::string& image_path, const DetectorConfig& config, const PaperResult& result);

/// Robust mode: {"image", "width", "height", "mode", "params", "trigger", "field_boundary",
/// "segments": [{"start", "end", "width", "support", "confidence"}], "candidates", "rejected":
/// {reason: count}, "timing_us"}.
nlohmann::json result_to_json(const std::string& image_path, const DetectorConfig& config, const RobustResult& result);

}  // namespace fieldline::config
