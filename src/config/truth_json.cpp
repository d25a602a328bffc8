#include "fieldline/config/truth_json.hpp"

#include "fieldline/config/result_json.hpp"

#include "fieldline/config/camera_files.hpp"

#include <cmath>
#include <optional>
#include <string>
#include <tuple>
#include <utility>

#include "json_reading.hpp"
#include "yaml_reading.hpp"

namespace fieldline::config {

namespace {
nlohmann::json pieces_to_json(const std::vector<TruthPiece>& pieces) {
  nlohmann::json out = nlohmann::json::array();
  for (const TruthPiece& piece : pieces) {
    nlohmann::json samples = nlohmann::json::array();
    for (const TruthSample& s : piece.samples) {
      // Rounded to 1/1000 px: enough for scoring, and keeps the files small.
      samples.push_back(
          {std::round(s.u * 1000) / 1000, std::round(s.v * 1000) / 1000, std::round(s.half_width * 1000) / 1000});
    }
    out.push_back({{"line", piece.line}, {"samples", samples}});
  }
  return out;
}

// A finite number, or a ConfigError naming `what` (JSON parsers read 1e999 as infinity).
double finite_number(const nlohmann::json& value, const std::string& source, const std::string& what) {
  if (!value.is_number()) throw ConfigError(source + ": " + what + " must be a number");
  const double number = value.get<double>();
  if (!std::isfinite(number)) throw ConfigError(source + ": " + what + " must be finite");
  return number;
}

std::vector<TruthPiece> pieces_from_json(const nlohmann::json& json, const std::string& source, const char* key) {
  std::vector<TruthPiece> pieces;
  if (!json.contains(key) || !json[key].is_array()) throw ConfigError(source + ": '" + key + "' must be a list");
  for (const auto& piece : json[key]) {
    TruthPiece out;
    if (!piece.is_object() || !piece.contains("samples") || !piece["samples"].is_array()) {
      throw ConfigError(source + ": each entry of '" + key + "' needs a 'samples' list");
    }
    if (piece.contains("line")) {
      if (!piece["line"].is_string()) throw ConfigError(source + ": a '" + key + "' entry's 'line' must be a string");
      out.line = piece["line"].get<std::string>();
    }
    for (const auto& s : piece["samples"]) {
      if (!s.is_array() || s.size() != 3 || !s[0].is_number() || !s[1].is_number() || !s[2].is_number()) {
        throw ConfigError(source + ": a sample of '" + yaml::one_line(out.line) + "' is not [u, v, half_width]");
      }
      const std::string what = "a sample of '" + yaml::one_line(out.line) + "'";
      out.samples.push_back(
          {finite_number(s[0], source, what), finite_number(s[1], source, what), finite_number(s[2], source, what)});
    }
    pieces.push_back(std::move(out));
  }
  return pieces;
}

// An integer field in 1..kMaxImageSide, range-checked before it is converted (4294967306 is not 10).
int image_side(const nlohmann::json& json, const std::string& source, const char* key) {
  const nlohmann::json& value = json[key];
  std::int64_t side = 0;
  if (value.is_number_unsigned()) {
    side = value.get<std::uint64_t>() <= std::uint64_t(kMaxImageSide)
               ? static_cast<std::int64_t>(value.get<std::uint64_t>())
               : -1;
  } else if (value.is_number_integer()) {
    side = value.get<std::int64_t>();
  }
  if (side < 1 || side > kMaxImageSide) {
    throw ConfigError(source + ": '" + key + "' must be an integer in 1.." + std::to_string(kMaxImageSide) + ", got " +
                      yaml::one_line(value.dump(), 30));
  }
  return static_cast<int>(side);
}
double rounded(double value) { return std::round(value * 1000) / 1000; }
constexpr double kPi = 3.14159265358979323846;

nlohmann::json features_truth_to_json(const FeatureTruth& features) {
  nlohmann::json intersections = nlohmann::json::array();
  for (const TruthIntersection& x : features.intersections) {
    intersections.push_back({{"at", {rounded(x.u), rounded(x.v)}},
                             {"type", intersection_type_name(x.type)},
                             {"lines", {x.first, x.second}},
                             {"complete", x.complete}});
  }
  nlohmann::json ellipses = nlohmann::json::array();
  for (const TruthEllipse& e : features.ellipses) {
    ellipses.push_back({{"arc", e.arc},
                        {"centre", {rounded(e.ellipse.centre.x), rounded(e.ellipse.centre.y)}},
                        {"axes", {rounded(e.ellipse.semi_major), rounded(e.ellipse.semi_minor)}},
                        {"angle_deg", rounded(e.ellipse.angle * 180 / kPi)},
                        {"visible_fraction", rounded(e.visible_fraction)}});
  }
  return {{"intersections", intersections}, {"ellipses", ellipses}};
}

FeatureTruth features_truth_from_json(const nlohmann::json& json, const std::string& source) {
  FeatureTruth features;
  if (!json.is_object()) throw ConfigError(source + ": 'features' must be an object");
  const auto pair = [&](const nlohmann::json& item, const char* key, const std::string& what) {
    if (!item.is_object() || !item.contains(key) || !item[key].is_array() || item[key].size() != 2) {
      throw ConfigError(source + ": " + what + "'s '" + key + "' must be a pair");
    }
    return std::pair<double, double>{finite_number(item[key][0], source, what + "'s " + key),
                                     finite_number(item[key][1], source, what + "'s " + key)};
  };
  if (json.contains("intersections")) {
    if (!json["intersections"].is_array()) throw ConfigError(source + ": 'features.intersections' must be a list");
    for (const auto& item : json["intersections"]) {
      TruthIntersection x;
      std::tie(x.u, x.v) = pair(item, "at", "a true intersection");
      const std::optional<IntersectionType> type = json::intersection_type_member(item);
      if (!type) throw ConfigError(source + ": a true intersection's 'type' must be L, T or X");
      x.type = *type;
      if (item.contains("lines") && item["lines"].is_array() && item["lines"].size() == 2 &&
          item["lines"][0].is_string() && item["lines"][1].is_string()) {
        x.first = item["lines"][0].get<std::string>();
        x.second = item["lines"][1].get<std::string>();
      }
      if (!item.contains("complete") || !item["complete"].is_boolean()) {
        throw ConfigError(source + ": a true intersection's 'complete' must be true or false");
      }
      x.complete = item["complete"].get<bool>();
      features.intersections.push_back(x);
    }
  }
  if (json.contains("ellipses")) {
    if (!json["ellipses"].is_array()) throw ConfigError(source + ": 'features.ellipses' must be a list");
    for (const auto& item : json["ellipses"]) {
      TruthEllipse e;
      if (item.is_object() && item.contains("arc") && item["arc"].is_string()) e.arc = item["arc"].get<std::string>();
      std::tie(e.ellipse.centre.x, e.ellipse.centre.y) = pair(item, "centre", "a true ellipse");
      std::tie(e.ellipse.semi_major, e.ellipse.semi_minor) = pair(item, "axes", "a true ellipse");
      if (!(e.ellipse.semi_major >= e.ellipse.semi_minor && e.ellipse.semi_minor > 0)) {
        throw ConfigError(source + ": a true ellipse's axes must be major >= minor > 0");
      }
      e.ellipse.angle = finite_number(item.contains("angle_deg") ? item["angle_deg"] : nlohmann::json(), source,
                                      "a true ellipse's angle_deg") *
                        kPi / 180;
      e.visible_fraction =
          finite_number(item.contains("visible_fraction") ? item["visible_fraction"] : nlohmann::json(), source,
                        "a true ellipse's visible_fraction");
      features.ellipses.push_back(e);
    }
  }
  return features;
}
}  // namespace

nlohmann::json truth_to_json(const GroundTruth& truth) {
  return {{"width", truth.width},
          {"height", truth.height},
          {"pose", pose_to_json(truth.pose)},
          {"lines", pieces_to_json(truth.lines)},
          {"limits", pieces_to_json(truth.limits)},
          {"features", features_truth_to_json(truth.features)}};
}

GroundTruth truth_from_json(const nlohmann::json& json, const std::string& source) {
  if (!json.is_object() || !json.contains("width") || !json.contains("height") || !json["width"].is_number_integer() ||
      !json["height"].is_number_integer()) {
    throw ConfigError(source + ": not a ground-truth file (needs integer 'width' and 'height')");
  }
  GroundTruth truth;
  truth.width = image_side(json, source, "width");
  truth.height = image_side(json, source, "height");
  if (json.contains("pose")) {
    const nlohmann::json& pose = json["pose"];
    if (!pose.is_object()) throw ConfigError(source + ": 'pose' must be an object {x, y, theta}");
    const auto field = [&](const char* key) {
      return pose.contains(key) ? finite_number(pose[key], source, std::string("pose.") + key) : 0.0;
    };
    truth.pose = {field("x"), field("y"), field("theta")};
  }
  truth.lines = pieces_from_json(json, source, "lines");
  truth.limits = pieces_from_json(json, source, "limits");
  // Files written before the features were part of the truth have none.
  if (json.contains("features")) truth.features = features_truth_from_json(json["features"], source);
  return truth;
}

std::vector<DetectedSegment> segments_from_json(const nlohmann::json& json, const std::string& source) {
  if (!json.is_object() || !json.contains("segments") || !json["segments"].is_array()) {
    throw ConfigError(source + ": not a detection result (needs a 'segments' list)");
  }
  std::vector<DetectedSegment> segments;
  for (const auto& s : json["segments"]) {
    const auto point = [&](const char* key) -> std::pair<double, double> {
      if (!s.is_object() || !s.contains(key) || !s[key].is_array() || s[key].size() != 2 || !s[key][0].is_number() ||
          !s[key][1].is_number()) {
        throw ConfigError(source + ": a segment's '" + key + "' is not [x, y]");
      }
      return {s[key][0].get<double>(), s[key][1].get<double>()};
    };
    const auto [x0, y0] = point("start");
    const auto [x1, y1] = point("end");
    if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) {
      throw ConfigError(source + ": a segment has a non-finite coordinate");
    }
    segments.push_back({x0, y0, x1, y1});
  }
  return segments;
}

nlohmann::json score_to_json(const Score& score) {
  // Ratios to 4 digits, lengths and errors to 0.01 px: the digits the numbers mean.
  const auto number = [](double v, double unit) {
    return std::isfinite(v) ? nlohmann::json(round_to(v, unit)) : nlohmann::json(nullptr);
  };
  return {{"precision", number(score.precision(), 1e-4)},
          {"recall", number(score.recall(), 1e-4)},
          {"f1", number(score.f1(), 1e-4)},
          {"endpoint_error_px", number(score.endpoint_error(), 0.01)},
          {"fragmentation", number(score.fragmentation(), 1e-4)},
          {"segments", score.segments},
          {"detected_length_px", number(score.detected_length, 0.01)},
          {"correct_length_px", number(score.correct_length, 0.01)},
          {"truth_length_px", number(score.truth_length, 0.01)},
          {"covered_length_px", number(score.covered_length, 0.01)}};
}

nlohmann::json pose_to_json(const RobotPose& pose) { return {{"x", pose.x}, {"y", pose.y}, {"theta", pose.theta}}; }

nlohmann::json scene_to_json(const Scene& scene, const GroundTruth& truth, const std::string& image,
                             const std::string& field) {
  nlohmann::json json = truth_to_json(truth);
  json["image"] = image;
  json["field"] = field;
  json["look"] = look_name(scene.look);
  json["seed"] = scene.seed;
  json["camera"] = camera_to_json(scene.camera);
  nlohmann::json robots = nlohmann::json::array();
  for (const BoxObstacle& r : scene.robots) {
    robots.push_back({{"x", r.centre.x},
                      {"y", r.centre.y},
                      {"yaw", r.yaw},
                      {"half_length", r.half_length},
                      {"half_width", r.half_width},
                      {"height", r.height}});
  }
  json["robots"] = robots;
  json["ball"] =
      scene.ball
          ? nlohmann::json{{"x", scene.ball->centre.x}, {"y", scene.ball->centre.y}, {"radius", scene.ball->radius}}
          : nlohmann::json(nullptr);
  return json;
}

RobotPose pose_from_json(const nlohmann::json& json, const std::string& where) {
  const auto finite = [&](const char* key) {
    return json.contains(key) && json[key].is_number() && std::isfinite(json[key].get<double>());
  };
  if (!json.is_object() || !finite("x") || !finite("y") || !finite("theta")) {
    throw ConfigError(where + ": 'pose' needs finite numbers x, y and theta");
  }
  return {json["x"].get<double>(), json["y"].get<double>(), json["theta"].get<double>()};
}

}  // namespace fieldline::config
