#include "fieldline/config/result_json.hpp"

#include <cmath>

namespace fieldline::config {

namespace {
// Pixel coordinates and widths to 0.01 px (the detectors' subpixel fits are good to about 0.1 px),
// confidences to 4 digits, times to 0.1 us.
constexpr double kPixelUnit = 0.01, kScoreUnit = 1e-4, kTimeUnit = 0.1;
double px(double value) { return round_to(value, kPixelUnit); }
double us(double value) { return round_to(value, kTimeUnit); }
}  // namespace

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
       {{"scan", us(result.timing.scan_us)},
        {"select", us(result.timing.select_us)},
        {"collinear", us(result.timing.collinear_us)},
        {"total", us(result.timing.total_us)}}},
  };
}

nlohmann::json result_to_json(const std::string& image_path, const DetectorConfig& config, const RobustResult& result) {
  nlohmann::json boundary = nlohmann::json::array();
  for (const SubpixelPoint& p : result.field_boundary) boundary.push_back({px(p.x), px(p.y)});
  nlohmann::json segments = nlohmann::json::array();
  for (const RobustSegment& s : result.segments) {
    segments.push_back({{"start", {px(s.start.x), px(s.start.y)}},
                        {"end", {px(s.end.x), px(s.end.y)}},
                        {"width", px(s.width)},
                        {"support", s.support},
                        {"confidence", round_to(s.confidence, kScoreUnit)}});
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
       {{"scan", us(result.timing.scan_us)},
        {"candidates", us(result.timing.candidates_us)},
        {"grouping", us(result.timing.grouping_us)},
        {"total", us(result.timing.total_us)}}},
  };
}

}  // namespace fieldline::config
