#include "fieldline/config/detector_config.hpp"

#include "yaml_reading.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace fieldline::config {

namespace {

using yaml::fail;
using yaml::for_each_key;

// Robust mode's parameters, one entry per field: the YAML path, and how to read and write it.
struct RobustField {
  const char* section;
  const char* key;
  enum Kind { integer, number, flag } kind;
  int* i = nullptr;
  double* d = nullptr;
  bool* b = nullptr;
};

std::vector<RobustField> robust_fields(RobustParams& p) {
  using F = RobustField;
  return {
      {"scan", "column_spacing", F::integer, &p.scan.column_spacing},
      {"scan", "row_spacing", F::integer, &p.scan.row_spacing},
      {"scan", "column_step", F::integer, &p.scan.column_step},
      {"scan", "top_row_spacing_fraction", F::number, nullptr, &p.scan.top_row_spacing_fraction},
      {"stripes", "noise_factor", F::number, nullptr, &p.stripes.noise_factor},
      {"stripes", "trigger_min", F::integer, &p.stripes.trigger_min},
      {"stripes", "trigger_max", F::integer, &p.stripes.trigger_max},
      {"stripes", "max_width_top", F::number, nullptr, &p.stripes.max_width_top},
      {"stripes", "max_width_bottom_fraction", F::number, nullptr, &p.stripes.max_width_bottom_fraction},
      {"stripes", "fall_fraction", F::number, nullptr, &p.stripes.fall_fraction},
      {"stripes", "flank_px", F::integer, &p.stripes.flank_px},
      {"stripes", "direction_scale_max", F::integer, &p.stripes.direction_scale_max},
      {"stripes", "edge_span", F::integer, &p.stripes.edge_span},
      {"stripes", "smoothing", F::flag, nullptr, nullptr, &p.stripes.smoothing},
      {"stripes", "box_radius_fraction", F::number, nullptr, &p.stripes.box_radius_fraction},
      {"stripes", "box_radius_max", F::integer, &p.stripes.box_radius_max},
      {"stripes", "contrast_fraction", F::number, nullptr, &p.stripes.contrast_fraction},
      {"stripes", "green_side_fraction", F::number, nullptr, &p.stripes.green_side_fraction},
      {"stripes", "white_chroma_ratio", F::number, nullptr, &p.stripes.white_chroma_ratio},
      {"stripes", "use_colour", F::flag, nullptr, nullptr, &p.stripes.use_colour},
      {"stripes", "max_candidates", F::integer, &p.stripes.max_candidates},
      {"boundary", "enabled", F::flag, nullptr, nullptr, &p.boundary.enabled},
      {"boundary", "run_fraction", F::number, nullptr, &p.boundary.run_fraction},
      {"boundary", "margin_px", F::number, nullptr, &p.boundary.margin_px},
      {"grouping", "distance_px", F::number, nullptr, &p.grouping.distance_px},
      {"grouping", "width_factor", F::number, nullptr, &p.grouping.width_factor},
      {"grouping", "angle_deg", F::number, nullptr, &p.grouping.angle_deg},
      {"grouping", "min_support", F::integer, &p.grouping.min_support},
      {"grouping", "max_gap_px", F::number, nullptr, &p.grouping.max_gap_px},
      {"grouping", "min_length_px", F::number, nullptr, &p.grouping.min_length_px},
      {"grouping", "extend_px", F::number, nullptr, &p.grouping.extend_px},
      {"grouping", "max_segments", F::integer, &p.grouping.max_segments},
      {"grouping", "max_hypotheses", F::integer, &p.grouping.max_hypotheses},
      {"grouping", "merge_angle_deg", F::number, nullptr, &p.grouping.merge_angle_deg},
      {"grouping", "merge_distance_px", F::number, nullptr, &p.grouping.merge_distance_px},
      {"grouping", "merge_gap_px", F::number, nullptr, &p.grouping.merge_gap_px},
  };
}

bool is_robust_section(const std::string& key) {
  return key == "scan" || key == "stripes" || key == "boundary" || key == "grouping";
}

// One of two named values.
template <typename Enum>
Enum choice(const YAML::Node& value, const std::string& source, const std::string& path, const char* first_name,
            Enum first, const char* second_name, Enum second) {
  const std::string text = yaml::text(value, source, path);
  if (text == first_name) return first;
  if (text != second_name) fail(source, path, std::string("expected ") + first_name + " or " + second_name + ", got '" + yaml::one_line(text) + "'");
  return second;
}

// Reads one robust section; the scan pattern, the radial rays and the scan signal are handled here too.
void read_robust_section(const YAML::Node& section, const std::string& source, const std::string& name,
                         RobustParams& params) {
  std::vector<RobustField> fields = robust_fields(params);
  for_each_key(section, source, name, [&](const std::string& k, const YAML::Node& v, const std::string& p) {
    if (name == "scan" && k == "pattern") {
      params.scan.pattern = choice(v, source, p, "grid", ScanPattern::grid, "radial", ScanPattern::radial);
      return true;
    }
    if (name == "stripes" && k == "signal") {
      params.stripes.signal = choice(v, source, p, "min_channel", ScanSignal::min_channel, "luma", ScanSignal::luma);
      return true;
    }
    if (name == "scan" && k == "rays") {
      params.scan.radial.ray_count = yaml::integer(v, source, p);
      return true;
    }
    for (RobustField& field : fields) {
      if (name != field.section || k != field.key) continue;
      if (field.kind == RobustField::integer) *field.i = yaml::integer(v, source, p);
      if (field.kind == RobustField::number) *field.d = yaml::number(v, source, p);
      if (field.kind == RobustField::flag) *field.b = yaml::boolean(v, source, p);
      return true;
    }
    return false;
  });
}

template <typename Params>
void check(const Params& params, const std::string& source) {
  try {
    validate(params);
  } catch (const std::invalid_argument& error) {
    throw ConfigError(source + ": " + error.what());
  }
}

}  // namespace

void parse_origin(const std::string& text, DetectionLineParams& params) {
  if (text == "bottom" || text == "bottom_centre") {
    params.origin = RayOrigin::bottom_centre;
    return;
  }
  if (text == "centre" || text == "center") {
    params.origin = RayOrigin::centre;
    return;
  }
  const std::size_t comma = text.find(',');
  if (comma != std::string::npos) {
    const std::string xs = text.substr(0, comma), ys = text.substr(comma + 1);
    char* end_x = nullptr;
    char* end_y = nullptr;
    errno = 0;
    const long x = std::strtol(xs.c_str(), &end_x, 10);
    const long y = std::strtol(ys.c_str(), &end_y, 10);
    if (!xs.empty() && !ys.empty() && *end_x == '\0' && *end_y == '\0' && errno == 0 &&
        std::abs(x) <= kMaxImageSide * 4L && std::abs(y) <= kMaxImageSide * 4L) {
      params.origin = RayOrigin::pixel;
      params.origin_x = static_cast<int>(x);
      params.origin_y = static_cast<int>(y);
      return;
    }
  }
  throw ConfigError("origin must be 'bottom', 'centre' or 'X,Y' with integer pixel coordinates, got '" +
                    yaml::one_line(text) + "'");
}

std::string origin_text(const DetectionLineParams& params) {
  switch (params.origin) {
    case RayOrigin::bottom_centre:
      return "bottom";
    case RayOrigin::centre:
      return "centre";
    case RayOrigin::pixel:
      break;
  }
  return std::to_string(params.origin_x) + "," + std::to_string(params.origin_y);
}

const char* mode_name(DetectorMode mode) { return mode == DetectorMode::paper ? "paper" : "robust"; }

DetectorMode mode_from_name(const std::string& name) {
  if (name == "paper") return DetectorMode::paper;
  if (name == "robust") return DetectorMode::robust;
  throw ConfigError("mode must be robust or paper, got '" + yaml::one_line(name) + "'");
}

void apply_yaml_config(const std::string& yaml_text, const std::string& source, DetectorConfig& config) {
  const YAML::Node root = yaml::parse(yaml_text, source);
  if (root.IsNull()) return;  // an empty file changes nothing
  PaperParams updated = config.paper;
  RobustParams robust = config.robust;
  DetectorMode mode = config.mode;
  for_each_key(root, source, "", [&](const std::string& key, const YAML::Node& section, const std::string& path) {
    if (key == "mode") {
      try {
        mode = mode_from_name(yaml::text(section, source, path));
      } catch (const ConfigError& error) {
        fail(source, path, error.what());
      }
      return true;
    }
    if (is_robust_section(key)) {
      read_robust_section(section, source, key, robust);
      return true;
    }
    if (key == "detection_lines") {
      for_each_key(section, source, path, [&](const std::string& k, const YAML::Node& v, const std::string& p) {
        if (k == "ray_count") {
          updated.detection_lines.ray_count = yaml::integer(v, source, p);
        } else if (k == "origin") {
          try {
            if (v.IsSequence() && v.size() == 2) {
              parse_origin(yaml::text(v[0], source, p) + "," + yaml::text(v[1], source, p), updated.detection_lines);
            } else {
              parse_origin(yaml::text(v, source, p), updated.detection_lines);
            }
          } catch (const ConfigError& error) {
            if (std::string(error.what()).rfind(source, 0) == 0) throw;
            fail(source, p, error.what());
          }
        } else {
          return false;
        }
        return true;
      });
      return true;
    }
    if (key == "transitions") {
      for_each_key(section, source, path, [&](const std::string& k, const YAML::Node& v, const std::string& p) {
        if (k != "trigger") return false;
        updated.transitions.trigger = yaml::integer(v, source, p);
        return true;
      });
      return true;
    }
    if (key == "selection_grid") {
      for_each_key(section, source, path, [&](const std::string& k, const YAML::Node& v, const std::string& p) {
        if (k != "cell_size") return false;
        updated.selection_grid.cell_size = yaml::integer(v, source, p);
        return true;
      });
      return true;
    }
    if (key == "collinearity") {
      for_each_key(section, source, path, [&](const std::string& k, const YAML::Node& v, const std::string& p) {
        if (k == "tolerance") {
          updated.collinearity.tolerance = yaml::number(v, source, p);
        } else if (k == "max_search_points") {
          updated.collinearity.max_search_points = yaml::integer(v, source, p);
        } else {
          return false;
        }
        return true;
      });
      return true;
    }
    return false;
  });
  check(updated, source);
  check(robust, source);
  config.paper = updated;
  config.robust = robust;
  config.mode = mode;
}

void apply_config_file(const std::string& path, DetectorConfig& config) {
  std::ifstream file(path);
  if (!file) throw ConfigError(path + ": cannot open the config file");
  std::ostringstream content;
  content << file.rdbuf();
  apply_yaml_config(content.str(), path, config);
}

nlohmann::json params_to_json(const PaperParams& params) {
  nlohmann::json origin;
  if (params.detection_lines.origin == RayOrigin::pixel) {
    origin = nlohmann::json::array({params.detection_lines.origin_x, params.detection_lines.origin_y});
  } else {
    origin = origin_text(params.detection_lines);
  }
  return {
      {"detection_lines", {{"ray_count", params.detection_lines.ray_count}, {"origin", origin}}},
      {"transitions", {{"trigger", params.transitions.trigger}}},
      {"selection_grid", {{"cell_size", params.selection_grid.cell_size}}},
      {"collinearity",
       {{"tolerance", params.collinearity.tolerance}, {"max_search_points", params.collinearity.max_search_points}}},
  };
}

nlohmann::json params_to_json(const RobustParams& params) {
  RobustParams copy = params;
  nlohmann::json json;
  json["scan"]["pattern"] = copy.scan.pattern == ScanPattern::radial ? "radial" : "grid";
  json["scan"]["rays"] = copy.scan.radial.ray_count;
  json["stripes"]["signal"] = copy.stripes.signal == ScanSignal::luma ? "luma" : "min_channel";
  for (const RobustField& field : robust_fields(copy)) {
    nlohmann::json& value = json[field.section][field.key];
    if (field.kind == RobustField::integer) value = *field.i;
    if (field.kind == RobustField::number) value = *field.d;
    if (field.kind == RobustField::flag) value = *field.b;
  }
  return json;
}

nlohmann::json params_to_json(const DetectorConfig& config) {
  nlohmann::json json = config.mode == DetectorMode::paper ? params_to_json(config.paper) : params_to_json(config.robust);
  json["mode"] = mode_name(config.mode);
  return json;
}

namespace {
// JSON scalars and objects as YAML, keys in the JSON's (sorted) order; origin pairs stay flow lists.
void emit_yaml(YAML::Emitter& out, const nlohmann::json& value) {
  if (value.is_object()) {
    out << YAML::BeginMap;
    for (const auto& [key, item] : value.items()) {
      out << YAML::Key << key << YAML::Value;
      emit_yaml(out, item);
    }
    out << YAML::EndMap;
  } else if (value.is_array()) {
    out << YAML::Flow << YAML::BeginSeq;
    for (const auto& item : value) emit_yaml(out, item);
    out << YAML::EndSeq;
  } else if (value.is_boolean()) {
    out << value.get<bool>();
  } else if (value.is_number_integer()) {
    out << value.get<long long>();
  } else if (value.is_number()) {
    out << value.get<double>();
  } else {
    out << value.get<std::string>();
  }
}
}  // namespace

std::string params_to_yaml(const DetectorConfig& config) {
  nlohmann::json json = params_to_json(config);
  YAML::Emitter out;
  out.SetDoublePrecision(10);
  out << YAML::BeginMap << YAML::Key << "mode" << YAML::Value << mode_name(config.mode);
  for (const auto& [key, item] : json.items()) {
    if (key == "mode") continue;
    out << YAML::Key << key << YAML::Value;
    emit_yaml(out, item);
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace fieldline::config
