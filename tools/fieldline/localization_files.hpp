#pragma once
// The files `fieldline localize` reads: a rendered sequence (sequence.json) and ground points in
// the Falcons' MRA test format.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fieldline/geometry/camera.hpp"
#include "fieldline/geometry/field_model.hpp"
#include "fieldline/geometry/odometry.hpp"

namespace fieldline::cli {

struct SequenceStep {
  int frame = 0;
  double time = 0;                ///< seconds
  std::string image;              ///< path, resolved against the sequence's folder
  std::optional<RobotPose> pose;  ///< the true pose, when the sequence has it
  Odometry odometry;              ///< measured motion since the previous step
};

struct SequenceFile {
  std::string field = "msl";
  double frame_rate = 30;
  std::optional<PinholeCamera> camera;       ///< "camera", when present
  std::optional<OdometryNoise> odometry_noise;
  std::vector<int> kidnap_frames;
  std::vector<SequenceStep> steps;
};

/// Reads sequence.json as `fieldline render --sequence` writes it (steps in frame order, times
/// increasing; "time" defaults to frame / frame_rate). Throws ConfigError naming the file and the
/// step for anything malformed.
SequenceFile load_sequence_file(const std::string& path);

/// A pinhole camera from camera_to_json's object. Throws ConfigError naming `where`.
PinholeCamera camera_from_json(const nlohmann::json& json, const std::string& where);

/// MRA test files (RoboCup-MSL/MRA-components, localization_vision testdata). Their frame: x
/// across the field (to the right, seen from the own goal), y along it towards the opponent,
/// rz counter-clockwise from +y; the robot frame alike (x right, y forward). fieldline's: x
/// along the field, y to the left, theta from +x; robot x forward, y left. So both frames turn by
/// -90 degrees: (x, y)_fieldline = (y, -x)_mra for field and robot points, and theta = rz.
struct MraPoints {
  std::vector<FieldPoint> robot_points;  ///< fieldline's robot frame
  std::optional<RobotPose> guess;        ///< "Input.guess", mapped
  std::optional<RobotPose> expected;     ///< the best "Output.candidates" pose, mapped
  std::optional<FieldLetters> letters;   ///< "Params.model" (MSL letters), when present
};
FieldPoint mra_to_fieldline(const FieldPoint& mra);
RobotPose mra_to_fieldline(const RobotPose& mra_pose);  ///< theta = rz
RobotPose fieldline_to_mra(const RobotPose& pose);
/// Throws ConfigError naming the file and the key.
MraPoints load_mra_points(const std::string& path);

}  // namespace fieldline::cli
