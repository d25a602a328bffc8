#include "localization_files.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "config.hpp"

namespace fieldline::cli {

namespace {

nlohmann::json read_json(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw ConfigError(path + ": cannot open");
  try {
    return nlohmann::json::parse(file);
  } catch (const nlohmann::json::exception& error) {
    throw ConfigError(path + ": not JSON (" + std::string(error.what()).substr(0, 200) + ")");
  }
}

double finite_number(const nlohmann::json& object, const char* key, const std::string& where) {
  if (!object.is_object() || !object.contains(key) || !object[key].is_number() ||
      !std::isfinite(object[key].get<double>())) {
    throw ConfigError(where + ": '" + key + "' must be a finite number");
  }
  return object[key].get<double>();
}

RobotPose pose_from(const nlohmann::json& json, const char* angle_key, const std::string& where) {
  return {finite_number(json, "x", where), finite_number(json, "y", where), finite_number(json, angle_key, where)};
}

}  // namespace

PinholeCamera camera_from_json(const nlohmann::json& json, const std::string& where) {
  if (!json.is_object()) throw ConfigError(where + ": 'camera' must be an object");
  if (json.contains("type") && json["type"] != "pinhole") throw ConfigError(where + ": only pinhole cameras are supported");
  PinholeIntrinsics k;
  const double width = finite_number(json, "width", where), height = finite_number(json, "height", where);
  if (width != std::floor(width) || height != std::floor(height) || width < 2 || height < 2 || width > 16384 ||
      height > 16384) {
    throw ConfigError(where + ": camera width and height must be integers in 2..16384");
  }
  k.width = static_cast<int>(width);
  k.height = static_cast<int>(height);
  k.fx = finite_number(json, "fx", where);
  k.fy = finite_number(json, "fy", where);
  k.cx = finite_number(json, "cx", where);
  k.cy = finite_number(json, "cy", where);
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
  mount.height = finite_number(m, "height", mount_where);
  mount.pitch = finite_number(m, "pitch", mount_where);
  for (const auto& [key, target] : {std::pair<const char*, double*>{"roll", &mount.roll}, {"yaw", &mount.yaw},
                                    {"x_offset", &mount.x_offset}, {"y_offset", &mount.y_offset}}) {
    if (m.contains(key)) *target = finite_number(m, key, mount_where);
  }
  try {
    return PinholeCamera(k, mount);
  } catch (const std::invalid_argument& error) {
    throw ConfigError(where + ": " + error.what());
  }
}

SequenceFile load_sequence_file(const std::string& path) {
  const nlohmann::json root = read_json(path);
  if (!root.is_object() || !root.contains("steps") || !root["steps"].is_array() || root["steps"].empty()) {
    throw ConfigError(path + ": not a sequence file (needs a non-empty 'steps' list)");
  }
  SequenceFile sequence;
  if (root.contains("field")) {
    if (!root["field"].is_string()) throw ConfigError(path + ": 'field' must be a string");
    sequence.field = root["field"].get<std::string>();
  }
  if (root.contains("frame_rate")) {
    sequence.frame_rate = finite_number(root, "frame_rate", path);
    if (!(sequence.frame_rate > 0 && sequence.frame_rate <= 10000)) {
      throw ConfigError(path + ": 'frame_rate' must be in (0, 10000]");
    }
  }
  if (root.contains("camera") && !root["camera"].is_null()) sequence.camera = camera_from_json(root["camera"], path);
  if (root.contains("odometry_noise") && root["odometry_noise"].is_object()) {
    const nlohmann::json& n = root["odometry_noise"];
    const std::string where = path + ": odometry_noise";
    OdometryNoise noise;
    noise.translation_per_metre = finite_number(n, "translation_per_metre", where);
    noise.translation_floor = finite_number(n, "translation_floor", where);
    noise.rotation_per_radian = finite_number(n, "rotation_per_radian", where);
    noise.rotation_floor = finite_number(n, "rotation_floor", where);
    noise.rotation_per_metre = finite_number(n, "rotation_per_metre", where);
    try {
      validate(noise);
    } catch (const std::invalid_argument& error) {
      throw ConfigError(path + ": " + error.what());
    }
    sequence.odometry_noise = noise;
  }
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  const nlohmann::json& steps = root["steps"];
  if (steps.size() > 10000000) throw ConfigError(path + ": more than 10,000,000 steps");
  double previous_time = -1;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const nlohmann::json& s = steps[i];
    const std::string where = path + ": step " + std::to_string(i);
    if (!s.is_object()) throw ConfigError(where + ": must be an object");
    SequenceStep step;
    step.frame = static_cast<int>(i);
    if (s.contains("frame") && (!s["frame"].is_number_integer() || s["frame"].get<long long>() != static_cast<long long>(i))) {
      throw ConfigError(where + ": 'frame' must be the step's index " + std::to_string(i));
    }
    step.time = s.contains("time") ? finite_number(s, "time", where) : double(i) / sequence.frame_rate;
    if (!(step.time > previous_time)) throw ConfigError(where + ": 'time' must increase from step to step");
    previous_time = step.time;
    if (!s.contains("image") || !s["image"].is_string() || s["image"].get<std::string>().empty()) {
      throw ConfigError(where + ": needs an 'image' file name");
    }
    const std::filesystem::path image = s["image"].get<std::string>();
    step.image = image.is_absolute() ? image.string() : (folder / image).string();
    if (s.contains("pose") && !s["pose"].is_null()) step.pose = pose_from(s["pose"], "theta", where + ": pose");
    if (s.contains("odometry") && !s["odometry"].is_null()) {
      const std::string w = where + ": odometry";
      step.odometry = {finite_number(s["odometry"], "dx", w), finite_number(s["odometry"], "dy", w),
                       finite_number(s["odometry"], "dtheta", w)};
    }
    sequence.steps.push_back(step);
  }
  if (root.contains("kidnap_frames") && root["kidnap_frames"].is_array()) {
    for (const nlohmann::json& k : root["kidnap_frames"]) {
      if (!k.is_number_integer() || k.get<long long>() < 0 || k.get<long long>() >= static_cast<long long>(steps.size())) {
        throw ConfigError(path + ": 'kidnap_frames' must be frame indices of the sequence");
      }
      sequence.kidnap_frames.push_back(k.get<int>());
    }
  }
  return sequence;
}

FieldPoint mra_to_fieldline(const FieldPoint& mra) { return {mra.y, -mra.x}; }

RobotPose mra_to_fieldline(const RobotPose& mra_pose) { return {mra_pose.y, -mra_pose.x, mra_pose.theta}; }

RobotPose fieldline_to_mra(const RobotPose& pose) { return {-pose.y, pose.x, pose.theta}; }

MraPoints load_mra_points(const std::string& path) {
  const nlohmann::json root = read_json(path);
  if (!root.is_object() || !root.contains("Input") || !root["Input"].is_object() ||
      !root["Input"].contains("landmarks") || !root["Input"]["landmarks"].is_array()) {
    throw ConfigError(path + ": not an MRA points file (needs Input.landmarks, a list of {x, y})");
  }
  MraPoints points;
  const nlohmann::json& landmarks = root["Input"]["landmarks"];
  if (landmarks.size() > 100000) throw ConfigError(path + ": more than 100,000 landmarks");
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    const std::string where = path + ": Input.landmarks[" + std::to_string(i) + "]";
    points.robot_points.push_back(mra_to_fieldline(FieldPoint{finite_number(landmarks[i], "x", where),
                                                              finite_number(landmarks[i], "y", where)}));
  }
  if (root["Input"].contains("guess") && !root["Input"]["guess"].is_null()) {
    points.guess = mra_to_fieldline(pose_from(root["Input"]["guess"], "rz", path + ": Input.guess"));
  }
  if (root.contains("Output") && root["Output"].is_object() && root["Output"].contains("candidates") &&
      root["Output"]["candidates"].is_array() && !root["Output"]["candidates"].empty()) {
    const nlohmann::json& best = root["Output"]["candidates"][0];
    if (best.is_object() && best.contains("pose")) {
      points.expected = mra_to_fieldline(pose_from(best["pose"], "rz", path + ": Output.candidates[0].pose"));
    }
  }
  if (root.contains("Params") && root["Params"].is_object() && root["Params"].contains("model") &&
      root["Params"]["model"].is_object()) {
    FieldLetters letters;
    letters.league = "msl";
    letters.measured_to = MeasuredTo::outer_line_edge;
    for (const auto& [key, value] : root["Params"]["model"].items()) {
      if (!value.is_number() || !std::isfinite(value.get<double>())) {
        throw ConfigError(path + ": Params.model." + key + " must be a finite number");
      }
      letters.letters[key] = value.get<double>();
    }
    points.letters = letters;
  }
  return points;
}

}  // namespace fieldline::cli
