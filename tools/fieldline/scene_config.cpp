#include "scene_config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "yaml_helpers.hpp"

namespace fieldline::cli {

namespace {

template <typename Build>
auto wrap_invalid(const std::string& source, Build build) {
  try {
    return build();
  } catch (const std::invalid_argument& error) {
    throw ConfigError(source + ": " + yaml::one_line(error.what(), 300));
  }
}

std::vector<double> parse_numbers(const std::string& text, char separator, std::size_t count, const std::string& what) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t end = text.find(separator, start);
    const std::string item = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    char* stop = nullptr;
    const double value = std::strtod(item.c_str(), &stop);
    if (item.empty() || *stop != '\0' || !std::isfinite(value)) break;
    values.push_back(value);
    if (end == std::string::npos) {
      if (values.size() == count) return values;
      break;
    }
    start = end + 1;
  }
  throw ConfigError(what + " '" + yaml::one_line(text) + "' is malformed");
}

}  // namespace

FieldModel load_field(const std::string& preset_or_path) {
  for (const std::string& preset : field_preset_names()) {
    if (preset == preset_or_path) return field_preset(preset);
  }
  if (!std::filesystem::exists(preset_or_path)) {
    throw ConfigError("--field " + preset_or_path + ": neither a preset (msl, msl18x12, spl, kidsize) nor a file");
  }
  const std::string& source = preset_or_path;
  const YAML::Node root = yaml::load_file(source);
  // Indexing a scalar or a list by key throws in yaml-cpp: the shape is checked first.
  if (!root.IsMap()) yaml::fail(source, "(top level)", "expected a mapping of keys");
  FieldLetters letters;
  bool have_league = false;
  if (root["preset"]) {
    const std::string preset = yaml::text(root["preset"], source, "preset");
    letters = wrap_invalid(source, [&] { return field_preset_letters(preset); });
    have_league = true;
  }
  yaml::for_each_key(root, source, "", [&](const std::string& key, const YAML::Node& value, const std::string& path) {
    if (key == "preset") return true;
    if (key == "league") {
      letters.league = yaml::text(value, source, path);
      have_league = true;
    } else if (key == "measured_to") {
      const std::string convention = yaml::text(value, source, path);
      if (convention == "outer_line_edge") {
        letters.measured_to = MeasuredTo::outer_line_edge;
      } else if (convention == "line_centre") {
        letters.measured_to = MeasuredTo::line_centre;
      } else {
        yaml::fail(source, path, "expected outer_line_edge or line_centre, got '" + yaml::one_line(convention) + "'");
      }
    } else if (key == "letters") {
      yaml::for_each_key(value, source, path, [&](const std::string& letter, const YAML::Node& v, const std::string& p) {
        letters.letters[letter] = yaml::number(v, source, p);
        return true;
      });
    } else {
      return false;
    }
    return true;
  });
  if (!have_league) yaml::fail(source, "league", "missing (msl, spl or kidsize), or give a preset");
  return wrap_invalid(source, [&] { return make_field(letters, std::filesystem::path(source).stem().string()); });
}

PinholeCamera load_pinhole_camera(const std::string& path) {
  const YAML::Node root = yaml::load_file(path);
  PinholeIntrinsics k;
  CameraMount mount;
  yaml::for_each_key(root, path, "", [&](const std::string& key, const YAML::Node& value, const std::string& p) {
    if (key == "type") {
      const std::string type = yaml::text(value, path, p);
      if (type != "pinhole") yaml::fail(path, p, "expected 'pinhole', got '" + yaml::one_line(type) + "'");
    } else if (key == "width") {
      k.width = yaml::integer(value, path, p);
    } else if (key == "height") {
      k.height = yaml::integer(value, path, p);
    } else if (key == "fx") {
      k.fx = yaml::number(value, path, p);
    } else if (key == "fy") {
      k.fy = yaml::number(value, path, p);
    } else if (key == "cx") {
      k.cx = yaml::number(value, path, p);
    } else if (key == "cy") {
      k.cy = yaml::number(value, path, p);
    } else if (key == "distortion") {
      if (!value.IsSequence() || value.size() != 5) yaml::fail(path, p, "expected [k1, k2, p1, p2, k3]");
      double* targets[5] = {&k.k1, &k.k2, &k.p1, &k.p2, &k.k3};
      for (std::size_t i = 0; i < 5; ++i) *targets[i] = yaml::number(value[i], path, p + "[" + std::to_string(i) + "]");
    } else if (key == "mount") {
      yaml::for_each_key(value, path, p, [&](const std::string& m, const YAML::Node& v, const std::string& mp) {
        double* target = m == "height" ? &mount.height : m == "pitch" ? &mount.pitch : m == "roll" ? &mount.roll
                       : m == "yaw" ? &mount.yaw : m == "x_offset" ? &mount.x_offset : m == "y_offset" ? &mount.y_offset
                       : nullptr;
        if (!target) return false;
        *target = yaml::number(v, path, mp);
        return true;
      });
    } else {
      return false;
    }
    return true;
  });
  return wrap_invalid(path, [&] { return PinholeCamera(k, mount); });
}

OmniCamera load_omni_camera(const std::string& path) {
  const YAML::Node root = yaml::load_file(path);
  OmniCalibration calibration;
  yaml::for_each_key(root, path, "", [&](const std::string& key, const YAML::Node& value, const std::string& p) {
    if (key == "type") {
      const std::string type = yaml::text(value, path, p);
      if (type != "omni") yaml::fail(path, p, "expected 'omni', got '" + yaml::one_line(type) + "'");
    } else if (key == "width") {
      calibration.width = yaml::integer(value, path, p);
    } else if (key == "height") {
      calibration.height = yaml::integer(value, path, p);
    } else if (key == "rotation") {
      calibration.rotation = yaml::number(value, path, p);
    } else if (key == "centre") {
      if (!value.IsSequence() || value.size() != 2) yaml::fail(path, p, "expected [u, v]");
      calibration.centre_u = yaml::number(value[0], path, p);
      calibration.centre_v = yaml::number(value[1], path, p);
    } else if (key == "table") {
      if (!value.IsSequence()) yaml::fail(path, p, "expected a list of [radius_px, distance_m]");
      for (std::size_t i = 0; i < value.size(); ++i) {
        const std::string entry = p + "[" + std::to_string(i) + "]";
        if (!value[i].IsSequence() || value[i].size() != 2) yaml::fail(path, entry, "expected [radius_px, distance_m]");
        calibration.pixel_radius.push_back(yaml::number(value[i][0], path, entry));
        calibration.ground_distance.push_back(yaml::number(value[i][1], path, entry));
      }
    } else {
      return false;
    }
    return true;
  });
  return wrap_invalid(path, [&] { return OmniCamera(calibration); });
}

nlohmann::json camera_to_json(const PinholeCamera& camera) {
  const PinholeIntrinsics& k = camera.intrinsics();
  const CameraMount& m = camera.mount();
  return {{"type", "pinhole"}, {"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy},
          {"cx", k.cx}, {"cy", k.cy}, {"distortion", {k.k1, k.k2, k.p1, k.p2, k.k3}},
          {"mount", {{"height", m.height}, {"pitch", m.pitch}, {"roll", m.roll}, {"yaw", m.yaw},
                     {"x_offset", m.x_offset}, {"y_offset", m.y_offset}}}};
}

nlohmann::json pose_to_json(const RobotPose& pose) { return {{"x", pose.x}, {"y", pose.y}, {"theta", pose.theta}}; }

RobotPose parse_pose(const std::string& text) {
  const std::vector<double> v = parse_numbers(text, ',', 3, "--pose (X,Y,THETA in m, m, rad)");
  return {v[0], v[1], v[2]};
}

std::pair<int, int> parse_size(const std::string& text) {
  const std::vector<double> v = parse_numbers(text, 'x', 2, "size (WxH)");
  if (v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]) || v[0] < 2 || v[1] < 2 || v[0] > kMaxRenderSide ||
      v[1] > kMaxRenderSide) {
    throw ConfigError("size '" + yaml::one_line(text) + "' must be two integers in 2.." + std::to_string(kMaxRenderSide));
  }
  return {static_cast<int>(v[0]), static_cast<int>(v[1])};
}

void check_render_size(const PinholeCamera& camera, const std::string& source) {
  const PinholeIntrinsics& k = camera.intrinsics();
  if (k.width > kMaxRenderSide || k.height > kMaxRenderSide) {
    throw ConfigError(source + ": image size " + std::to_string(k.width) + "x" + std::to_string(k.height) +
                      " is over the renderer's cap of " + std::to_string(kMaxRenderSide) + "x" +
                      std::to_string(kMaxRenderSide) + " (give --size)");
  }
}

namespace {
nlohmann::json pieces_to_json(const std::vector<TruthPiece>& pieces) {
  nlohmann::json out = nlohmann::json::array();
  for (const TruthPiece& piece : pieces) {
    nlohmann::json samples = nlohmann::json::array();
    for (const TruthSample& s : piece.samples) {
      // Rounded to 1/1000 px: enough for scoring, and keeps the files small.
      samples.push_back({std::round(s.u * 1000) / 1000, std::round(s.v * 1000) / 1000,
                         std::round(s.half_width * 1000) / 1000});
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
      out.samples.push_back({finite_number(s[0], source, what), finite_number(s[1], source, what),
                             finite_number(s[2], source, what)});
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
    side = value.get<std::uint64_t>() <= std::uint64_t(kMaxImageSide) ? static_cast<std::int64_t>(value.get<std::uint64_t>()) : -1;
  } else if (value.is_number_integer()) {
    side = value.get<std::int64_t>();
  }
  if (side < 1 || side > kMaxImageSide) {
    throw ConfigError(source + ": '" + key + "' must be an integer in 1.." + std::to_string(kMaxImageSide) + ", got " +
                      yaml::one_line(value.dump(), 30));
  }
  return static_cast<int>(side);
}
}  // namespace

nlohmann::json truth_to_json(const GroundTruth& truth) {
  return {{"width", truth.width}, {"height", truth.height}, {"pose", pose_to_json(truth.pose)},
          {"lines", pieces_to_json(truth.lines)}, {"limits", pieces_to_json(truth.limits)}};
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
  const auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"precision", number(score.precision())}, {"recall", number(score.recall())}, {"f1", number(score.f1())},
          {"endpoint_error_px", number(score.endpoint_error())}, {"fragmentation", number(score.fragmentation())},
          {"segments", score.segments}, {"detected_length_px", score.detected_length},
          {"correct_length_px", score.correct_length}, {"truth_length_px", score.truth_length},
          {"covered_length_px", score.covered_length}};
}

SuiteSpec load_suite(const std::string& path) {
  const YAML::Node root = yaml::load_file(path);
  SuiteSpec suite;
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  yaml::for_each_key(root, path, "", [&](const std::string& key, const YAML::Node& value, const std::string& p) {
    if (key == "name") {
      suite.name = yaml::text(value, path, p);
    } else if (key == "field") {
      const std::string field = yaml::text(value, path, p);
      // One vector: begin() and end() of two temporaries are a heap overflow (found by ASan).
      const std::vector<std::string> presets = field_preset_names();
      const bool preset = std::find(presets.begin(), presets.end(), field) != presets.end();
      suite.field = preset ? field : (base / field).string();
    } else if (key == "camera") {
      suite.camera = (base / yaml::text(value, path, p)).string();
    } else if (key == "seed") {
      const int seed = yaml::integer(value, path, p);
      if (seed < 0) yaml::fail(path, p, "must not be negative");
      suite.seed = static_cast<std::uint64_t>(seed);
    } else if (key == "scenes_per_look") {
      suite.scenes_per_look = yaml::integer(value, path, p);
      if (suite.scenes_per_look < 1 || suite.scenes_per_look > 10000) yaml::fail(path, p, "must be in 1..10000");
    } else if (key == "looks") {
      if (!value.IsSequence()) yaml::fail(path, p, "expected a list of looks");
      for (std::size_t i = 0; i < value.size(); ++i) {
        const std::string name = yaml::text(value[i], path, p);
        try {
          suite.looks.push_back(look_from_name(name));
        } catch (const std::invalid_argument& error) {
          yaml::fail(path, p, error.what());
        }
      }
    } else if (key == "sizes") {
      if (!value.IsSequence()) yaml::fail(path, p, "expected a list of WxH sizes");
      for (std::size_t i = 0; i < value.size(); ++i) {
        try {
          suite.sizes.push_back(parse_size(yaml::text(value[i], path, p)));
        } catch (const ConfigError& error) {
          yaml::fail(path, p, error.what());
        }
      }
    } else if (key == "colour") {
      suite.colour = yaml::boolean(value, path, p);
    } else if (key == "min_visible_line_px") {
      suite.min_visible_line_px = yaml::number(value, path, p);
      if (!(suite.min_visible_line_px >= 0)) yaml::fail(path, p, "must be a non-negative number");
    } else {
      return false;
    }
    return true;
  });
  if (suite.camera.empty()) yaml::fail(path, "camera", "missing: a pinhole camera YAML file");
  if (suite.looks.empty()) suite.looks = all_looks();
  if (suite.sizes.empty()) yaml::fail(path, "sizes", "missing: a list of WxH sizes");
  return suite;
}

}  // namespace fieldline::cli
