#pragma once
// The files localization reads: a rendered sequence (sequence.json, as `fieldline render --sequence`
// writes it) and ground points in the Falcons' MRA test format.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fieldline/config/config_error.hpp"
#include "fieldline/geometry/camera.hpp"
#include "fieldline/geometry/field_model.hpp"
#include "fieldline/geometry/odometry.hpp"

namespace fieldline::config {

struct SequenceStep {
  int frame = 0;
  double time = 0;                ///< seconds
  std::string image;              ///< path, resolved against the sequence's folder
  std::optional<RobotPose> pose;  ///< the true pose, when the sequence has it
  Odometry odometry;              ///< measured motion since the previous step
  bool kidnapped = false;         ///< the robot was carried to a new pose before this step
};

struct SequenceFile {
  std::string field = "msl";
  double frame_rate = 30;
  std::optional<PinholeCamera> camera;  ///< "camera", when present
  std::optional<OdometryNoise> odometry_noise;
  std::vector<int> kidnap_frames;  ///< "kidnap_frames", or else the steps flagged "kidnapped"
  std::vector<SequenceStep> steps;
};

/// Reads sequence.json as `fieldline render --sequence` writes it (steps in frame order, times
/// increasing; "time" defaults to frame / frame_rate). Throws ConfigError naming the file and the
/// step for anything malformed.
SequenceFile load_sequence_file(const std::string& path);
/// sequence.json's object: load_sequence_file(what this writes) gives `sequence` back (image paths
/// as given; write them relative to the file's folder).
nlohmann::json sequence_to_json(const SequenceFile& sequence);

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

}  // namespace fieldline::config
