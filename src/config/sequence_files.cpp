#include "fieldline/config/sequence_files.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "fieldline/config/camera_files.hpp"
#include "fieldline/config/truth_json.hpp"
#include "json_reading.hpp"

namespace fieldline::config {

SequenceFile load_sequence_file(const std::string& path) {
  const nlohmann::json root = json::read_file(path);
  if (!root.is_object() || !root.contains("steps") || !root["steps"].is_array() || root["steps"].empty()) {
    throw ConfigError(path + ": not a sequence file (needs a non-empty 'steps' list)");
  }
  SequenceFile sequence;
  if (root.contains("field")) {
    if (!root["field"].is_string()) throw ConfigError(path + ": 'field' must be a string");
    sequence.field = root["field"].get<std::string>();
  }
  if (root.contains("frame_rate")) {
    sequence.frame_rate = json::finite_member(root, "frame_rate", path);
    if (!(sequence.frame_rate > 0 && sequence.frame_rate <= 10000)) {
      throw ConfigError(path + ": 'frame_rate' must be in (0, 10000]");
    }
  }
  if (root.contains("camera") && !root["camera"].is_null()) sequence.camera = camera_from_json(root["camera"], path);
  if (root.contains("odometry_noise") && root["odometry_noise"].is_object()) {
    const nlohmann::json& n = root["odometry_noise"];
    const std::string where = path + ": odometry_noise";
    OdometryNoise noise;
    noise.translation_per_metre = json::finite_member(n, "translation_per_metre", where);
    noise.translation_floor = json::finite_member(n, "translation_floor", where);
    noise.rotation_per_radian = json::finite_member(n, "rotation_per_radian", where);
    noise.rotation_floor = json::finite_member(n, "rotation_floor", where);
    noise.rotation_per_metre = json::finite_member(n, "rotation_per_metre", where);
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
    if (s.contains("frame") &&
        (!s["frame"].is_number_integer() || s["frame"].get<long long>() != static_cast<long long>(i))) {
      throw ConfigError(where + ": 'frame' must be the step's index " + std::to_string(i));
    }
    step.time = s.contains("time") ? json::finite_member(s, "time", where) : double(i) / sequence.frame_rate;
    if (!(step.time > previous_time)) throw ConfigError(where + ": 'time' must increase from step to step");
    previous_time = step.time;
    if (!s.contains("image") || !s["image"].is_string() || s["image"].get<std::string>().empty()) {
      throw ConfigError(where + ": needs an 'image' file name");
    }
    const std::filesystem::path image = s["image"].get<std::string>();
    step.image = image.is_absolute() ? image.string() : (folder / image).string();
    if (s.contains("pose") && !s["pose"].is_null()) step.pose = json::pose_member(s["pose"], "theta", where + ": pose");
    if (s.contains("odometry") && !s["odometry"].is_null()) {
      const std::string w = where + ": odometry";
      step.odometry = {json::finite_member(s["odometry"], "dx", w), json::finite_member(s["odometry"], "dy", w),
                       json::finite_member(s["odometry"], "dtheta", w)};
    }
    if (s.contains("kidnapped")) {
      if (!s["kidnapped"].is_boolean()) throw ConfigError(where + ": 'kidnapped' must be true or false");
      step.kidnapped = s["kidnapped"].get<bool>();
    }
    sequence.steps.push_back(step);
  }
  // The list, when there is one, is what the sequence was asked for; the per-step flags otherwise.
  if (root.contains("kidnap_frames")) {
    if (!root["kidnap_frames"].is_array()) throw ConfigError(path + ": 'kidnap_frames' must be a list of frames");
    for (const nlohmann::json& k : root["kidnap_frames"]) {
      if (!k.is_number_integer() || k.get<long long>() < 0 ||
          k.get<long long>() >= static_cast<long long>(steps.size())) {
        throw ConfigError(path + ": 'kidnap_frames' must be frame indices of the sequence");
      }
      sequence.kidnap_frames.push_back(k.get<int>());
    }
  } else {
    for (const SequenceStep& step : sequence.steps) {
      if (step.kidnapped) sequence.kidnap_frames.push_back(step.frame);
    }
  }
  return sequence;
}

nlohmann::json sequence_to_json(const SequenceFile& sequence) {
  nlohmann::json steps = nlohmann::json::array();
  for (const SequenceStep& step : sequence.steps) {
    nlohmann::json json = {
        {"frame", step.frame},
        {"time", step.time},
        {"image", step.image},
        {"odometry", {{"dx", step.odometry.dx}, {"dy", step.odometry.dy}, {"dtheta", step.odometry.dtheta}}},
        {"kidnapped", step.kidnapped}};
    json["pose"] = step.pose ? pose_to_json(*step.pose) : nlohmann::json(nullptr);
    steps.push_back(json);
  }
  nlohmann::json json = {{"field", sequence.field},
                         {"frame_rate", sequence.frame_rate},
                         {"kidnap_frames", sequence.kidnap_frames},
                         {"steps", steps}};
  json["camera"] = sequence.camera ? camera_to_json(*sequence.camera) : nlohmann::json(nullptr);
  if (sequence.odometry_noise) {
    const OdometryNoise& noise = *sequence.odometry_noise;
    json["odometry_noise"] = {{"model", OdometryNoise::model()},
                              {"translation_per_metre", noise.translation_per_metre},
                              {"translation_floor", noise.translation_floor},
                              {"rotation_per_radian", noise.rotation_per_radian},
                              {"rotation_floor", noise.rotation_floor},
                              {"rotation_per_metre", noise.rotation_per_metre}};
  }
  return json;
}

FieldPoint mra_to_fieldline(const FieldPoint& mra) { return {mra.y, -mra.x}; }

RobotPose mra_to_fieldline(const RobotPose& mra_pose) { return {mra_pose.y, -mra_pose.x, mra_pose.theta}; }

RobotPose fieldline_to_mra(const RobotPose& pose) { return {-pose.y, pose.x, pose.theta}; }

MraPoints load_mra_points(const std::string& path) {
  const nlohmann::json root = json::read_file(path);
  if (!root.is_object() || !root.contains("Input") || !root["Input"].is_object() ||
      !root["Input"].contains("landmarks") || !root["Input"]["landmarks"].is_array()) {
    throw ConfigError(path + ": not an MRA points file (needs Input.landmarks, a list of {x, y})");
  }
  MraPoints points;
  const nlohmann::json& landmarks = root["Input"]["landmarks"];
  if (landmarks.size() > 100000) throw ConfigError(path + ": more than 100,000 landmarks");
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    const std::string where = path + ": Input.landmarks[" + std::to_string(i) + "]";
    points.robot_points.push_back(mra_to_fieldline(
        FieldPoint{json::finite_member(landmarks[i], "x", where), json::finite_member(landmarks[i], "y", where)}));
  }
  if (root["Input"].contains("guess") && !root["Input"]["guess"].is_null()) {
    points.guess = mra_to_fieldline(json::pose_member(root["Input"]["guess"], "rz", path + ": Input.guess"));
  }
  if (root.contains("Output") && root["Output"].is_object() && root["Output"].contains("candidates") &&
      root["Output"]["candidates"].is_array() && !root["Output"]["candidates"].empty()) {
    const nlohmann::json& best = root["Output"]["candidates"][0];
    if (best.is_object() && best.contains("pose")) {
      points.expected = mra_to_fieldline(json::pose_member(best["pose"], "rz", path + ": Output.candidates[0].pose"));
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

}  // namespace fieldline::config
