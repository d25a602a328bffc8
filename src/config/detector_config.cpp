#include "fieldline/config/detector_config.hpp"

#include "../core/param_ranges.hpp"
#include "fieldline/params_table.hpp"
#include "yaml_reading.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <type_traits>

namespace fieldline::config {

namespace {

using yaml::fail;
using yaml::for_each_key;

// Reads `value` into the table's field `section.key` of `params`; false when there is no such field.
template <typename Params>
bool read_param(Params& params, const std::string& section, const std::string& key, const YAML::Node& value,
                const std::string& source, const std::string& path) {
  bool found = false;
  for_each_param(params, [&](const ParamInfo& info, auto& field) {
    if (found || section != info.section || key != info.key) return;
    found = true;
    using Field = std::decay_t<decltype(field)>;
    if constexpr (std::is_same_v<Field, bool>) {
      field = yaml::boolean(value, source, path);
    } else if constexpr (std::is_enum_v<Field>) {
      const std::string name = yaml::text(value, source, path);
      std::string names;
      for (int i = 0; info.choices[i] != nullptr; ++i) {
        if (name == info.choices[i]) {
          field = static_cast<Field>(i);
          return;
        }
        names += std::string(names.empty() ? "" : " or ") + info.choices[i];
      }
      fail(source, path, "expected " + names + ", got '" + yaml::one_line(name) + "'");
    } else if constexpr (std::is_integral_v<Field>) {
      field = yaml::integer(value, source, path);
    } else {
      field = yaml::number(value, source, path);
    }
  });
  return found;
}

template <typename Params>
bool has_section(const std::string& name) {
  bool found = false;
  const Params defaults{};
  for_each_param(defaults, [&](const ParamInfo& info, const auto&) { found = found || name == info.section; });
  return found;
}

// A field's value as JSON: numbers, flags, and an enum by its name.
template <typename Field>
nlohmann::json value_json(const ParamInfo& info, const Field& field) {
  if constexpr (std::is_enum_v<Field>) {
    return info.choices[static_cast<int>(field)];
  } else {
    return field;
  }
}

// The paper's origin: "bottom", "centre" or [x, y].
nlohmann::json origin_json(const DetectionLineParams& params) {
  if (params.origin == RayOrigin::pixel) return nlohmann::json::array({params.origin_x, params.origin_y});
  return origin_text(params);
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
    case RayOrigin::bottom_centre: return "bottom";
    case RayOrigin::centre: return "centre";
    case RayOrigin::pixel: break;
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
    if (key == "detection_lines" || has_section<PaperParams>(key) || has_section<RobustParams>(key)) {
      for_each_key(section, source, path, [&](const std::string& k, const YAML::Node& v, const std::string& p) {
        if (key == "detection_lines" && k == "origin") {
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
          return true;
        }
        return read_param(updated, key, k, v, source, p) || read_param(robust, key, k, v, source, p);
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
  nlohmann::json json;
  for_each_param(params, [&](const ParamInfo& info, const auto& field) {
    json[info.section][info.key] = value_json(info, field);
  });
  json["detection_lines"]["origin"] = origin_json(params.detection_lines);
  return json;
}

nlohmann::json params_to_json(const RobustParams& params) {
  nlohmann::json json;
  for_each_param(params, [&](const ParamInfo& info, const auto& field) {
    json[info.section][info.key] = value_json(info, field);
  });
  return json;
}

nlohmann::json params_to_json(const DetectorConfig& config) {
  nlohmann::json json =
      config.mode == DetectorMode::paper ? params_to_json(config.paper) : params_to_json(config.robust);
  json["mode"] = mode_name(config.mode);
  return json;
}

namespace {

// "0..255 grey levels", "(0, 1] of the height", "grid | radial", "true | false".
template <typename Field>
std::string range_comment(const ParamInfo& info) {
  if constexpr (std::is_enum_v<Field>) {
    std::string names;
    for (int i = 0; info.choices[i] != nullptr; ++i) names += std::string(i ? " | " : "") + info.choices[i];
    return names;
  } else if constexpr (std::is_same_v<Field, bool>) {
    return "true | false";
  } else {
    std::string text = detail::param_range_text(info);
    if (info.unit[0] != '\0') text += std::string(" ") + info.unit;
    return text;
  }
}

template <typename Field>
std::string value_text(const ParamInfo& info, const Field& field) {
  if constexpr (std::is_enum_v<Field>) {
    return info.choices[static_cast<int>(field)];
  } else if constexpr (std::is_same_v<Field, bool>) {
    return field ? "true" : "false";
  } else {
    // The fewest digits that read back to the same double: the printed configuration must
    // reproduce the run.
    return detail::param_number_text(static_cast<double>(field));
  }
}

// One section per table section, in the table's order, each value with its range and meaning.
template <typename Params>
void write_sections(const Params& params, std::string& out) {
  std::string section;
  for_each_param(params, [&](const ParamInfo& info, const auto& field) {
    using Field = std::decay_t<decltype(field)>;
    if (section != info.section) {
      section = info.section;
      out += section + ":\n";
      if constexpr (std::is_same_v<Params, PaperParams>) {
        if (section == "detection_lines") {
          const DetectionLineParams& rays = params.detection_lines;
          const std::string origin = rays.origin == RayOrigin::pixel ? "[" + std::to_string(rays.origin_x) + ", " +
                                                                           std::to_string(rays.origin_y) + "]"
                                                                     : origin_text(rays);
          out += "  origin: " + origin +
                 "  # bottom | centre | [x, y]: where the rays start (the paper: the bottom centre)\n";
        }
      }
    }
    out += std::string("  ") + info.key + ": " + value_text(info, field) + "  # " + range_comment<Field>(info) + ": " +
           info.meaning + "\n";
  });
}

}  // namespace

std::string params_to_yaml(const DetectorConfig& config) {
  std::string out = std::string("mode: ") + mode_name(config.mode) + "  # robust | paper\n";
  if (config.mode == DetectorMode::paper) {
    write_sections(config.paper, out);
  } else {
    write_sections(config.robust, out);
  }
  return out;
}

namespace {
// A Markdown table cell: a '|' would end it.
std::string table_cell(std::string text) {
  for (std::size_t at = text.find('|'); at != std::string::npos; at = text.find('|', at + 2))
    text.replace(at, 1, "\\|");
  return text;
}

template <typename Params>
void write_markdown(const Params& params, std::string& out) {
  out += "| parameter | default | range | meaning |\n|---|---|---|---|\n";
  for_each_param(params, [&](const ParamInfo& info, const auto& field) {
    using Field = std::decay_t<decltype(field)>;
    out += std::string("| `") + info.section + "." + info.key + "` | " + value_text(info, field) + " | " +
           table_cell(range_comment<Field>(info)) + " | " + table_cell(info.meaning) + " |\n";
  });
}
}  // namespace

std::string params_markdown(DetectorMode mode) {
  std::string out;
  if (mode == DetectorMode::paper) {
    const PaperParams defaults{};
    write_markdown(defaults, out);
  } else {
    const RobustParams defaults{};
    write_markdown(defaults, out);
  }
  return out;
}

}  // namespace fieldline::config
