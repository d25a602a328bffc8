#include "fieldline/config/result_json.hpp"

#include <cmath>

namespace fieldline::config {

nlohmann::json result_to_json(const std::string& image_path, const DetectorConfig& config, const PaperResult& result) {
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
      {"params", params_to_json(config)},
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

namespace {
double rounded(double value) { return std::round(value * 1000) / 1000; }
}  // namespace

nlohmann::json result_to_json(const std::string& image_path, const DetectorConfig& config, const RobustResult& result) {
  nlohmann::json boundary = nlohmann::json::array();
  for (const SubpixelPoint& p : result.field_boundary) boundary.push_back({rounded(p.x), rounded(p.y)});
  nlohmann::json segments = nlohmann::json::array();
  for (const RobustSegment& s : result.segments) {
    segments.push_back({{"start", {rounded(s.start.x), rounded(s.start.y)}},
                        {"end", {rounded(s.end.x), rounded(s.end.y)}},
                        {"width", rounded(s.width)},
                        {"support", s.support},
                        {"confidence", rounded(s.confidence)}});
  }
  nlohmann::json rejected = nlohmann::json::object();
  for (const RejectedCandidate& r : result.rejected) {
    nlohmann::json& count = rejected[reject_reason_name(r.reason)];
    count = count.is_null() ? 1 : count.get<int>() + 1;
  }
  return {
      {"image", image_path},
      {"width", result.width},
      {"height", result.height},
      {"mode", "robust"},
      {"params", params_to_json(config)},
      {"trigger", result.trigger},
      {"field_boundary", boundary},
      {"segments", segments},
      {"candidates", result.candidates.size()},
      {"rejected", rejected},
      {"timing_us",
       {{"scan", result.timing.scan_us},
        {"candidates", result.timing.candidates_us},
        {"grouping", result.timing.grouping_us},
        {"total", result.timing.total_us}}},
  };
}

}  // namespace fieldline::config
