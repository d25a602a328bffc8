#pragma once
// detect's JSON: one object per image (one line each when several images are given).

#include <string>

#include <nlohmann/json.hpp>

#include "config.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"

namespace fieldline::cli {

/// Paper mode: {"image", "width", "height", "mode", "params", "points", "segments", "transitions",
/// "timing_us"}.
nlohmann::json result_to_json(const std::string& image_path, const DetectorConfig& config, const PaperResult& result);

/// Robust mode: {"image", "width", "height", "mode", "params", "trigger", "field_boundary",
/// "segments": [{"start", "end", "width", "support", "confidence"}], "candidates", "rejected":
/// {reason: count}, "timing_us"}.
nlohmann::json result_to_json(const std::string& image_path, const DetectorConfig& config, const RobustResult& result);

}  // namespace fieldline::cli
