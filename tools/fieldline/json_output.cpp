#include "json_output.hpp"

#include "config.hpp"

namespace fieldline::cli {

nlohmann::json result_to_json(const std::string& image_path, const PaperParams& params, const PaperResult& result) {
  nlohmann::json points = nlohmann::json::array();
  for (const ScanPoint& p : result.points) points.push_back({{"x", p.x}, {"y", p.y}, {"ray", p.ray}});
  nlohmann::json segments = nlohmann::json::array();
  for (const Segment& s : result.segments) {
    segments.push_back({{"start", {s.start.x, s.start.y}}, {"end", {s.end.x, s.end.y}}, {"count", s.count}});
  }
  return {
      {"image", image_path},
      {"width", result.width},
      {"height", result.height},
      {"mode", "paper"},
      {"params", params_to_json(params)},
      {"points", points},
      {"segments", segments},
      {"transitions", result.transitions.size()},
      {"timing_us",
       {{"scan", result.timing.scan_us},
        {"select", result.timing.select_us},
        {"collinear", result.timing.collinear_us},
        {"total", result.timing.total_us}}},
  };
}

}  // namespace fieldline::cli
