#pragma once
// detect's JSON: one object per image (one line each when several images are given).

#include <string>

#include <nlohmann/json.hpp>

#include "fieldline/paper_detector.hpp"

namespace fieldline::cli {

/// {"image", "width", "height", "mode", "params", "points", "segments", "transitions", "timing_us"}
nlohmann::json result_to_json(const std::string& image_path, const PaperParams& params, const PaperResult& result);

}  // namespace fieldline::cli
