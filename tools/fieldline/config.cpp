#include "config.hpp"

#include "yaml_helpers.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace fieldline::cli {

namespace {

using yaml::fail;
using yaml::for_each_key;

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
  throw ConfigError("origin must be 'bottom', 'centre' or 'X,Y' with integer pixel coordinates, got '" + text + "'");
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

void apply_yaml_config(const std::string& yaml_text, const std::string& source, PaperParams& params) {
  const YAML::Node root = yaml::parse(yaml_text, source);
  if (root.IsNull()) return;  // an empty file changes nothing
  PaperParams updated = params;
  for_each_key(root, source, "", [&](const std::string& key, const YAML::Node& section, const std::string& path) {
    if (key == "mode") {
      const std::string mode = yaml::text(section, source, path);
      if (mode != "paper") fail(source, path, "only 'paper' is available, got '" + mode + "'");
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
  params = updated;
}

void apply_config_file(const std::string& path, PaperParams& params) {
  std::ifstream file(path);
  if (!file) throw ConfigError(path + ": cannot open the config file");
  std::ostringstream content;
  content << file.rdbuf();
  apply_yaml_config(content.str(), path, params);
}

nlohmann::json params_to_json(const PaperParams& params) {
  nlohmann::json origin;
  if (params.detection_lines.origin == RayOrigin::pixel) {
    origin = nlohmann::json::array({params.detection_lines.origin_x, params.detection_lines.origin_y});
  } else {
    origin = origin_text(params.detection_lines);
  }
  return {
      {"mode", "paper"},
      {"detection_lines", {{"ray_count", params.detection_lines.ray_count}, {"origin", origin}}},
      {"transitions", {{"trigger", params.transitions.trigger}}},
      {"selection_grid", {{"cell_size", params.selection_grid.cell_size}}},
      {"collinearity",
       {{"tolerance", params.collinearity.tolerance}, {"max_search_points", params.collinearity.max_search_points}}},
  };
}

std::string params_to_yaml(const PaperParams& params) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "mode" << YAML::Value << "paper";
  out << YAML::Key << "detection_lines" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "ray_count" << YAML::Value << params.detection_lines.ray_count;
  out << YAML::Key << "origin" << YAML::Value;
  if (params.detection_lines.origin == RayOrigin::pixel) {
    out << YAML::Flow << YAML::BeginSeq << params.detection_lines.origin_x << params.detection_lines.origin_y
        << YAML::EndSeq;
  } else {
    out << origin_text(params.detection_lines);
  }
  out << YAML::EndMap;
  out << YAML::Key << "transitions" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "trigger" << YAML::Value << params.transitions.trigger << YAML::EndMap;
  out << YAML::Key << "selection_grid" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "cell_size" << YAML::Value << params.selection_grid.cell_size << YAML::EndMap;
  out << YAML::Key << "collinearity" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "tolerance" << YAML::Value << params.collinearity.tolerance;
  out << YAML::Key << "max_search_points" << YAML::Value << params.collinearity.max_search_points << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace fieldline::cli
