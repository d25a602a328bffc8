#include "fieldline/config/camera_files.hpp"

#include <cmath>
#include <stdexcept>

#include "json_reading.hpp"
#include "yaml_reading.hpp"

namespace fieldline::config {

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
  return yaml::wrap_invalid(path, [&] { return PinholeCamera(k, mount); });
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
  return yaml::wrap_invalid(path, [&] { return OmniCamera(calibration); });
}

nlohmann::json camera_to_json(const PinholeCamera& camera) {
  const PinholeIntrinsics& k = camera.intrinsics();
  const CameraMount& m = camera.mount();
  return {{"type", "pinhole"}, {"width", k.width}, {"height", k.height}, {"fx", k.fx}, {"fy", k.fy},
          {"cx", k.cx}, {"cy", k.cy}, {"distortion", {k.k1, k.k2, k.p1, k.p2, k.k3}},
          {"mount", {{"height", m.height}, {"pitch", m.pitch}, {"roll", m.roll}, {"yaw", m.yaw},
                     {"x_offset", m.x_offset}, {"y_offset", m.y_offset}}}};
}

PinholeCamera camera_from_json(const nlohmann::json& json, const std::string& where) {
  if (!json.is_object()) throw ConfigError(where + ": 'camera' must be an object");
  if (json.contains("type") && json["type"] != "pinhole") throw ConfigError(where + ": only pinhole cameras are supported");
  PinholeIntrinsics k;
  const double width = json::finite_member(json, "width", where), height = json::finite_member(json, "height", where);
  if (width != std::floor(width) || height != std::floor(height) || width < 2 || height < 2 || width > 16384 ||
      height > 16384) {
    throw ConfigError(where + ": camera width and height must be integers in 2..16384");
  }
  k.width = static_cast<int>(width);
  k.height = static_cast<int>(height);
  k.fx = json::finite_member(json, "fx", where);
  k.fy = json::finite_member(json, "fy", where);
  k.cx = json::finite_member(json, "cx", where);
  k.cy = json::finite_member(json, "cy", where);
  if (json.contains("distortion")) {
    const nlohmann::json& d = json["distortion"];
    if (!d.is_array() || d.size() != 5) throw ConfigError(where + ": 'distortion' must be [k1, k2, p1, p2, k3]");
    double* targets[5] = {&k.k1, &k.k2, &k.p1, &k.p2, &k.k3};
    for (std::size_t i = 0; i < 5; ++i) {
      if (!d[i].is_number() || !std::isfinite(d[i].get<double>())) throw ConfigError(where + ": 'distortion' must be numbers");
      *targets[i] = d[i].get<double>();
    }
  }
  CameraMount mount;
  if (!json.contains("mount") || !json["mount"].is_object()) throw ConfigError(where + ": camera needs a 'mount' object");
  const nlohmann::json& m = json["mount"];
  const std::string mount_where = where + ": mount";
  mount.height = json::finite_member(m, "height", mount_where);
  mount.pitch = json::finite_member(m, "pitch", mount_where);
  for (const auto& [key, target] : {std::pair<const char*, double*>{"roll", &mount.roll}, {"yaw", &mount.yaw},
                                    {"x_offset", &mount.x_offset}, {"y_offset", &mount.y_offset}}) {
    if (m.contains(key)) *target = json::finite_member(m, key, mount_where);
  }
  try {
    return PinholeCamera(k, mount);
  } catch (const std::invalid_argument& error) {
    throw ConfigError(where + ": " + error.what());
  }
}

}  // namespace fieldline::config
