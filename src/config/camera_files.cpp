#include "fieldline/config/camera_files.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "json_reading.hpp"
#include "yaml_loaders.hpp"
#include "yaml_reading.hpp"

namespace fieldline::config {

namespace {

// The mount's keys, as a mapping; shared by fieldline's camera files and mount files.
CameraMount read_mount(const YAML::Node& node, const std::string& source, const std::string& prefix) {
  CameraMount mount;
  yaml::for_each_key(node, source, prefix, [&](const std::string& m, const YAML::Node& v, const std::string& mp) {
    double* target = m == "height"     ? &mount.height
                     : m == "pitch"    ? &mount.pitch
                     : m == "roll"     ? &mount.roll
                     : m == "yaw"      ? &mount.yaw
                     : m == "x_offset" ? &mount.x_offset
                     : m == "y_offset" ? &mount.y_offset
                                       : nullptr;
    if (!target) return false;
    *target = yaml::number(v, source, mp);
    return true;
  });
  return mount;
}

// A relative path in a file is relative to that file's folder.
std::string beside(const std::string& file, const std::string& path) {
  const std::filesystem::path p(path);
  return p.is_absolute() ? path : (std::filesystem::path(file).parent_path() / p).string();
}

// An OpenCV or ROS matrix: {rows, cols, data: [...]} (OpenCV adds dt and the !!opencv-matrix tag).
std::vector<double> read_matrix(const YAML::Node& node, const std::string& source, const std::string& path) {
  if (!node.IsMap() || !yaml::member(node, "rows") || !yaml::member(node, "cols") || !yaml::member(node, "data")) {
    yaml::fail(source, path, "expected a matrix with rows, cols and data");
  }
  const int rows = yaml::integer(yaml::member(node, "rows"), source, path + ".rows");
  const int cols = yaml::integer(yaml::member(node, "cols"), source, path + ".cols");
  const YAML::Node data = yaml::member(node, "data");
  if (rows < 1 || cols < 1 || rows > 16 || cols > 16 || !data.IsSequence() ||
      data.size() != static_cast<std::size_t>(rows * cols)) {
    yaml::fail(source, path + ".data", "expected rows x cols numbers");
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < data.size(); ++i) {
    values.push_back(yaml::number(data[i], source, path + ".data[" + std::to_string(i) + "]"));
  }
  return values;
}

// Distortion coefficients in OpenCV's order (k1, k2, p1, p2[, k3[, k4, k5, k6[, s1..s4[, tx, ty]]]]):
// fieldline's model has the first five; the others must be zero.
void set_distortion(const std::vector<double>& d, const std::string& source, const std::string& path,
                    PinholeIntrinsics& k) {
  if (d.size() != 4 && d.size() != 5 && d.size() != 8 && d.size() != 12 && d.size() != 14) {
    yaml::fail(source, path, "expected 4, 5, 8, 12 or 14 distortion coefficients, got " + std::to_string(d.size()));
  }
  for (std::size_t i = 5; i < d.size(); ++i) {
    if (d[i] != 0) {
      yaml::fail(source, path,
                 "coefficient " + std::to_string(i) +
                     " is not zero: fieldline's model has k1, k2, p1, p2 and k3 only (the rational "
                     "and thin-prism terms are not supported)");
    }
  }
  k.k1 = d[0];
  k.k2 = d[1];
  k.p1 = d[2];
  k.p2 = d[3];
  k.k3 = d.size() > 4 ? d[4] : 0.0;
}

// OpenCV's calibration YAML (cv::FileStorage: camera_matrix and distortion_coefficients as
// !!opencv-matrix, image_width, image_height) and ROS camera_info YAML (the same names without
// the tag, plus distortion_model). Other keys belong to those tools and are ignored.
PinholeIntrinsics read_calibration(const YAML::Node& root, const std::string& source) {
  PinholeIntrinsics k;
  for (const char* key : {"image_width", "image_height", "camera_matrix"}) {
    if (!root[key]) yaml::fail(source, key, "missing (an OpenCV or ROS calibration file has it)");
  }
  k.width = yaml::integer(yaml::member(root, "image_width"), source, "image_width");
  k.height = yaml::integer(yaml::member(root, "image_height"), source, "image_height");
  const std::vector<double> m = read_matrix(yaml::member(root, "camera_matrix"), source, "camera_matrix");
  if (m.size() != 9) yaml::fail(source, "camera_matrix", "expected a 3 x 3 matrix");
  if (m[1] != 0 || m[3] != 0 || m[6] != 0 || m[7] != 0 || m[8] != 1) {
    yaml::fail(source, "camera_matrix", "expected [fx, 0, cx, 0, fy, cy, 0, 0, 1] (no skew)");
  }
  k.fx = m[0];
  k.cx = m[2];
  k.fy = m[4];
  k.cy = m[5];
  if (yaml::member(root, "distortion_model")) {
    const std::string model = yaml::text(yaml::member(root, "distortion_model"), source, "distortion_model");
    if (model != "plumb_bob" && model != "rational_polynomial") {
      yaml::fail(source, "distortion_model",
                 "'" + yaml::one_line(model) + "' is not supported (plumb_bob or rational_polynomial)");
    }
  }
  if (yaml::member(root, "distortion_coefficients")) {
    set_distortion(read_matrix(yaml::member(root, "distortion_coefficients"), source, "distortion_coefficients"),
                   source, "distortion_coefficients", k);
  }
  return k;
}

bool is_calibration_file(const YAML::Node& root) { return yaml::member(root, "camera_matrix").IsDefined(); }

// fieldline's own keys: type, width, height, fx, fy, cx, cy, distortion, or intrinsics (a file).
PinholeIntrinsics read_fieldline_intrinsics(const YAML::Node& root, const std::string& path) {
  PinholeIntrinsics k;
  bool inline_keys = false;
  std::string intrinsics_file;
  yaml::for_each_key(root, path, "", [&](const std::string& key, const YAML::Node& value, const std::string& p) {
    if (key == "type") {
      const std::string type = yaml::text(value, path, p);
      if (type != "pinhole") yaml::fail(path, p, "expected 'pinhole', got '" + yaml::one_line(type) + "'");
      return true;
    }
    if (key == "mount") return true;  // read by the caller
    if (key == "intrinsics") {
      intrinsics_file = beside(path, yaml::text(value, path, p));
      return true;
    }
    inline_keys = true;
    if (key == "width") {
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
    } else {
      return false;
    }
    return true;
  });
  if (intrinsics_file.empty()) return k;
  if (inline_keys)
    yaml::fail(path, "intrinsics", "give either an intrinsics file or width, height, fx, ... here, not both");
  // Only a calibration file may be referred to, so that files cannot refer to each other in a loop.
  const YAML::Node calibration = yaml::load_file(intrinsics_file);
  if (!is_calibration_file(calibration)) {
    yaml::fail(path, "intrinsics",
               "'" + yaml::one_line(intrinsics_file) + "' is not an OpenCV or ROS calibration file");
  }
  return read_calibration(calibration, intrinsics_file);
}

}  // namespace

PinholeIntrinsics read_pinhole_intrinsics(const YAML::Node& root, const std::string& path) {
  if (is_calibration_file(root)) return read_calibration(root, path);
  return read_fieldline_intrinsics(root, path);
}

PinholeIntrinsics load_pinhole_intrinsics(const std::string& path) {
  return read_pinhole_intrinsics(yaml::load_file(path), path);
}

CameraMount read_camera_mount(const YAML::Node& root, const std::string& path) {
  if (const YAML::Node mount = yaml::member(root, "mount")) return read_mount(mount, path, "mount");
  return read_mount(root, path, "");
}

CameraMount load_camera_mount(const std::string& path) { return read_camera_mount(yaml::load_file(path), path); }

PinholeCamera read_pinhole_camera(const YAML::Node& root, const std::string& path) {
  PinholeIntrinsics k;
  CameraMount mount;
  const YAML::Node mount_node = yaml::member(root, "mount");
  if (is_calibration_file(root)) {
    k = read_calibration(root, path);
    // A calibration tool knows nothing of where the camera sits: a default would put every
    // ground point in the wrong place, so the mount must be given.
    if (!mount_node) {
      yaml::fail(path, "mount",
                 "missing: an OpenCV or ROS calibration has no mount; add a 'mount' section "
                 "or write a fieldline camera file with 'intrinsics: " +
                     yaml::one_line(std::filesystem::path(path).filename().string()) + "' and a mount");
    }
  } else {
    k = read_fieldline_intrinsics(root, path);
  }
  if (mount_node) {
    mount = mount_node.IsScalar() ? load_camera_mount(beside(path, mount_node.Scalar()))
                                  : read_mount(mount_node, path, "mount");
  }
  return yaml::wrap_invalid(path, [&] { return PinholeCamera(k, mount); });
}

PinholeCamera load_pinhole_camera(const std::string& path) { return read_pinhole_camera(yaml::load_file(path), path); }

OmniCamera read_omni_camera(const YAML::Node& root, const std::string& path) {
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

OmniCamera load_omni_camera(const std::string& path) { return read_omni_camera(yaml::load_file(path), path); }

nlohmann::json camera_to_json(const PinholeCamera& camera) {
  const PinholeIntrinsics& k = camera.intrinsics();
  const CameraMount& m = camera.mount();
  return {{"type", "pinhole"},
          {"width", k.width},
          {"height", k.height},
          {"fx", k.fx},
          {"fy", k.fy},
          {"cx", k.cx},
          {"cy", k.cy},
          {"distortion", {k.k1, k.k2, k.p1, k.p2, k.k3}},
          {"mount",
           {{"height", m.height},
            {"pitch", m.pitch},
            {"roll", m.roll},
            {"yaw", m.yaw},
            {"x_offset", m.x_offset},
            {"y_offset", m.y_offset}}}};
}

PinholeCamera camera_from_json(const nlohmann::json& json, const std::string& where) {
  if (!json.is_object()) throw ConfigError(where + ": 'camera' must be an object");
  if (json.contains("type") && json["type"] != "pinhole")
    throw ConfigError(where + ": only pinhole cameras are supported");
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
      if (!d[i].is_number() || !std::isfinite(d[i].get<double>()))
        throw ConfigError(where + ": 'distortion' must be numbers");
      *targets[i] = d[i].get<double>();
    }
  }
  CameraMount mount;
  if (!json.contains("mount") || !json["mount"].is_object())
    throw ConfigError(where + ": camera needs a 'mount' object");
  const nlohmann::json& m = json["mount"];
  const std::string mount_where = where + ": mount";
  mount.height = json::finite_member(m, "height", mount_where);
  mount.pitch = json::finite_member(m, "pitch", mount_where);
  for (const auto& [key, target] : {std::pair<const char*, double*>{"roll", &mount.roll},
                                    {"yaw", &mount.yaw},
                                    {"x_offset", &mount.x_offset},
                                    {"y_offset", &mount.y_offset}}) {
    if (m.contains(key)) *target = json::finite_member(m, key, mount_where);
  }
  try {
    return PinholeCamera(k, mount);
  } catch (const std::invalid_argument& error) {
    throw ConfigError(where + ": " + error.what());
  }
}

}  // namespace fieldline::config
