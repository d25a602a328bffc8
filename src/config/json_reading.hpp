#pragma once
// Strict JSON reading shared by the JSON files fieldline::config reads (private to the library):
// every problem is a one-line ConfigError naming the file and the key.

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "fieldline/config/config_error.hpp"
#include "fieldline/field_features.hpp"
#include "fieldline/geometry/camera.hpp"

namespace fieldline::config::json {

/// Parses the file at `path`; an unreadable file or malformed JSON is a ConfigError.
nlohmann::json read_file(const std::string& path);

/// `object[key]` as a finite number (JSON parsers read 1e999 as infinity); `where` names the object.
double finite_member(const nlohmann::json& object, const char* key, const std::string& where);

/// {"x", "y", angle_key} of finite numbers.
RobotPose pose_member(const nlohmann::json& object, const char* angle_key, const std::string& where);

/// `object["type"]` as an intersection type, by intersection_type_name ("L", "T", "X"): none when
/// it is missing, not a string or another name (each file says so in its own words).
std::optional<IntersectionType> intersection_type_member(const nlohmann::json& object);

}  // namespace fieldline::config::json
