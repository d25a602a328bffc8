#include "json_reading.hpp"

#include <cmath>
#include <fstream>

namespace fieldline::config::json {

nlohmann::json read_file(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw ConfigError(path + ": cannot open");
  try {
    return nlohmann::json::parse(file);
  } catch (const nlohmann::json::exception& error) {
    throw ConfigError(path + ": not JSON (" + std::string(error.what()).substr(0, 200) + ")");
  }
}

double finite_member(const nlohmann::json& object, const char* key, const std::string& where) {
  if (!object.is_object() || !object.contains(key) || !object[key].is_number() ||
      !std::isfinite(object[key].get<double>())) {
    throw ConfigError(where + ": '" + key + "' must be a finite number");
  }
  return object[key].get<double>();
}

RobotPose pose_member(const nlohmann::json& object, const char* angle_key, const std::string& where) {
  return {finite_member(object, "x", where), finite_member(object, "y", where),
          finite_member(object, angle_key, where)};
}

std::optional<IntersectionType> intersection_type_member(const nlohmann::json& object) {
  if (!object.is_object() || !object.contains("type") || !object["type"].is_string()) return std::nullopt;
  const std::string& name = object["type"].get_ref<const std::string&>();
  for (IntersectionType type :
       {IntersectionType::l_corner, IntersectionType::t_junction, IntersectionType::x_crossing}) {
    if (name == intersection_type_name(type)) return type;
  }
  return std::nullopt;
}

}  // namespace fieldline::config::json
