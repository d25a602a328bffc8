#include "fieldline/config/result_json.hpp"

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <tuple>

#include "fieldline/config/config_error.hpp"
#include "json_reading.hpp"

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
      {"features", features_to_json(FieldFeatures{})},  // the paper's method finds no features
      {"timing_us",
       {{"scan", us(result.timing.scan_us)},
        {"select", us(result.timing.select_us)},
        {"collinear", us(result.timing.collinear_us)},
        {"total", us(result.timing.total_us)}}},
  };
}

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

nlohmann::json features_to_json(const FieldFeatures& features) {
  nlohmann::json ellipses = nlohmann::json::array();
  for (const FieldEllipse& e : features.ellipses) {
    ellipses.push_back({{"centre", {px(e.centre.x), px(e.centre.y)}},
                        {"axes", {px(e.semi_major), px(e.semi_minor)}},
                        {"angle_deg", round_to(e.angle * 180 / kPi, kPixelUnit)},
                        {"rms_px", px(e.rms_px)},
                        {"points", e.points},
                        {"chords", e.chords},
                        {"coverage", round_to(e.coverage(), kScoreUnit)},
                        {"arc_bins", e.arc_bins}});
  }
  nlohmann::json intersections = nlohmann::json::array();
  for (const FieldIntersection& x : features.intersections) {
    intersections.push_back({{"at", {px(x.at.x), px(x.at.y)}},
                             {"type", intersection_type_name(x.type)},
                             {"segments", {x.first, x.second}},
                             {"angle_deg", round_to(x.angle_deg, kPixelUnit)}});
  }
  return {{"ellipses", ellipses}, {"intersections", intersections}};
}

FieldFeatures features_from_json(const nlohmann::json& json, const std::string& source) {
  FieldFeatures features;
  if (!json.is_object() || !json.contains("features")) return features;
  const nlohmann::json& f = json["features"];
  const auto fail = [&](const std::string& what) { throw ConfigError(source + ": features: " + what); };
  if (!f.is_object()) fail("not an object");
  const auto pair = [&](const nlohmann::json& item, const char* key) -> std::pair<double, double> {
    if (!item.is_object() || !item.contains(key) || !item[key].is_array() || item[key].size() != 2 ||
        !item[key][0].is_number() || !item[key][1].is_number()) {
      fail(std::string("'") + key + "' is not a pair of numbers");
    }
    const double a = item[key][0].get<double>(), b = item[key][1].get<double>();
    if (!std::isfinite(a) || !std::isfinite(b)) fail(std::string("'") + key + "' is not finite");
    return {a, b};
  };
  const auto number = [&](const nlohmann::json& item, const char* key) {
    if (!item.contains(key) || !item[key].is_number() || !std::isfinite(item[key].get<double>()))
      fail(std::string("'") + key + "' is not a finite number");
    return item[key].get<double>();
  };
  // Counts and indices: whole numbers that fit an int (a double beyond it would not convert).
  const auto whole = [&](double value, const char* key) {
    if (!(value >= -1e9 && value <= 1e9) || value != std::floor(value)) {
      fail(std::string("'") + key + "' is not a whole number of reasonable size");
    }
    return static_cast<int>(value);
  };
  if (f.contains("ellipses")) {
    if (!f["ellipses"].is_array()) fail("'ellipses' is not a list");
    for (const nlohmann::json& item : f["ellipses"]) {
      FieldEllipse e;
      std::tie(e.centre.x, e.centre.y) = pair(item, "centre");
      std::tie(e.semi_major, e.semi_minor) = pair(item, "axes");
      if (!(e.semi_major >= e.semi_minor && e.semi_minor > 0)) fail("an ellipse's axes are not major >= minor > 0");
      e.angle = number(item, "angle_deg") * kPi / 180;
      if (item.contains("rms_px")) e.rms_px = number(item, "rms_px");
      if (item.contains("points")) e.points = whole(number(item, "points"), "points");
      if (item.contains("chords")) e.chords = whole(number(item, "chords"), "chords");
      if (item.contains("arc_bins")) {
        if (!item["arc_bins"].is_number_unsigned()) fail("'arc_bins' is not an unsigned number");
        e.arc_bins = item["arc_bins"].get<std::uint64_t>();
      }
      features.ellipses.push_back(e);
    }
  }
  if (f.contains("intersections")) {
    if (!f["intersections"].is_array()) fail("'intersections' is not a list");
    for (const nlohmann::json& item : f["intersections"]) {
      FieldIntersection x;
      std::tie(x.at.x, x.at.y) = pair(item, "at");
      const std::optional<IntersectionType> type = json::intersection_type_member(item);
      if (!type) fail("an intersection's 'type' is not L, T or X");
      x.type = *type;
      if (item.contains("segments")) {
        const auto [first, second] = pair(item, "segments");
        x.first = whole(first, "segments");
        x.second = whole(second, "segments");
      }
      if (item.contains("angle_deg")) x.angle_deg = number(item, "angle_deg");
      features.intersections.push_back(x);
    }
  }
  return features;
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
    if (s.circle >= 0) segments.back()["circle"] = s.circle;  // a chord of features.ellipses[circle]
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
      {"features", features_to_json(result.features)},
      {"timing_us",
       {{"scan", us(result.timing.scan_us)},
        {"candidates", us(result.timing.candidates_us)},
        {"grouping", us(result.timing.grouping_us)},
        {"features", us(result.timing.features_us)},
        {"total", us(result.timing.total_us)}}},
  };
}

}  // namespace fieldline::config
