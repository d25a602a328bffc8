#pragma once
// Camera models: where a field point appears in the image, and which ground point a pixel sees.
//
// Frames (all right-handed, metres and radians):
//  - field: origin at the centre spot, x along the length, y left, z up (field_model.hpp);
//  - robot: origin on the ground below the robot's centre, x forward, y left, z up; the robot's
//    pose (x, y, theta) places it on the field;
//  - camera (pinhole): OpenCV's optical frame, x right, y down, z along the optical axis.
//  - pixel: u right, v down, (0, 0) the centre of the top-left pixel.

#include <array>
#include <optional>
#include <vector>

#include "fieldline/geometry/field_model.hpp"

namespace fieldline {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

struct RobotPose {
  double x = 0;      ///< metres, field frame
  double y = 0;      ///< metres, field frame
  double theta = 0;  ///< radians, heading of the robot's x axis from the field's x axis
};

struct ImagePoint {
  double u = 0;  ///< pixels, right
  double v = 0;  ///< pixels, down
};

/// A projection: the pixel and whether it is visible (in front of the camera, inside the image,
/// and inside the range where the lens model is valid).
struct Projection {
  ImagePoint pixel;
  bool visible = false;
};

/// 3x3 rotation, row-major.
using Matrix3 = std::array<std::array<double, 3>, 3>;

/// Pinhole camera with OpenCV's distortion model (k1, k2, p1, p2, k3, in OpenCV's order and
/// meaning, so a cv::calibrateCamera result can be used as is), mounted on a robot.
struct PinholeIntrinsics {
  int width = 640;  ///< image size the intrinsics are for
  int height = 480;
  double fx = 500, fy = 500;      ///< focal lengths, pixels
  double cx = 319.5, cy = 239.5;  ///< principal point, pixels
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
};

struct CameraMount {
  double height = 0.7;  ///< metres above the ground
  double x_offset = 0;  ///< metres forward of the robot's centre
  double y_offset = 0;  ///< metres to the left
  double pitch = 0.4;   ///< radians, positive looks down
  double roll = 0;      ///< radians, about the optical axis, positive turns the image clockwise
  double yaw = 0;       ///< radians, positive looks left
};

class PinholeCamera {
 public:
  /// Throws std::invalid_argument for a size outside 1..kMaxImageSide (image.hpp), a non-positive
  /// focal length, a mount below the ground, or non-finite values.
  PinholeCamera(const PinholeIntrinsics& intrinsics, const CameraMount& mount);

  /// The same camera for another image size: focal lengths and principal point scale with the
  /// width (fx, fy) and the size (cx, cy), distortion stays.
  PinholeCamera resized(int width, int height) const;

  const PinholeIntrinsics& intrinsics() const { return intrinsics_; }
  const CameraMount& mount() const { return mount_; }
  int width() const { return intrinsics_.width; }
  int height() const { return intrinsics_.height; }

  /// Camera position and rotation (camera-to-field) for a robot pose.
  Vec3 position_in_field(const RobotPose& pose) const;
  Matrix3 rotation_to_field(const RobotPose& pose) const;

  /// A 3D field point (z up) to a pixel.
  Projection project(const RobotPose& pose, const Vec3& field_point) const;
  /// A ground point (z = 0).
  Projection project(const RobotPose& pose, const FieldPoint& ground) const {
    return project(pose, Vec3{ground.x, ground.y, 0});
  }

  /// The viewing ray through a pixel, as a unit direction in the field frame.
  Vec3 ray_direction(const RobotPose& pose, ImagePoint pixel) const;
  /// The ground point a pixel sees; nullopt at or above the horizon.
  std::optional<FieldPoint> pixel_to_ground(const RobotPose& pose, ImagePoint pixel) const;

  /// OpenCV's distortion of normalised coordinates, and its inverse by fixed-point iteration
  /// (as cv::undistortPoints does; 20 iterations, exact to ~1e-12 for moderate distortion).
  std::array<double, 2> distort(double x, double y) const;
  std::array<double, 2> undistort(double x, double y) const;

 private:
  PinholeIntrinsics intrinsics_;
  CameraMount mount_;
  Matrix3 camera_to_robot_{};
  double max_radius_squared_ = 0;  ///< normalised radius^2 up to which the distortion is monotonic
};

/// An omnidirectional camera looking into a mirror: the ground distance of a point depends only
/// on its pixel radius from the image centre, through a monotonic table.
struct OmniCalibration {
  double centre_u = 0, centre_v = 0;    ///< image position of the robot's centre axis
  std::vector<double> pixel_radius;     ///< strictly increasing, pixels
  std::vector<double> ground_distance;  ///< strictly increasing, metres, same length (>= 2)
  double rotation = 0;                  ///< image angle of the robot's forward direction, radians, counter-clockwise
                                        ///< from the +u axis as seen in the image (v up)
  int width = 0, height = 0;
};

class OmniCamera {
 public:
  /// Throws std::invalid_argument if the tables differ in length, have fewer than 2 entries, or
  /// are not strictly increasing.
  explicit OmniCamera(const OmniCalibration& calibration);
  const OmniCalibration& calibration() const { return calibration_; }

  /// Linear interpolation in the table; nullopt outside its range.
  std::optional<double> distance_at_radius(double pixel_radius) const;
  std::optional<double> radius_at_distance(double ground_distance) const;

  Projection project(const RobotPose& pose, const FieldPoint& ground) const;
  std::optional<FieldPoint> pixel_to_ground(const RobotPose& pose, ImagePoint pixel) const;

 private:
  OmniCalibration calibration_;
};

/// The widest stripe a painted line of `line_width` metres can make along a scan line, per image
/// row (camera.height() entries): the line's projected width across the image's rows and columns
/// at the image's central column, times `slack` (oblique crossings, blur), plus 2 px. Rows at or
/// above the horizon get the value of the highest row that sees the ground. For
/// RobustParams::stripes.max_width_by_row. The robot's pose does not matter on a flat field.
std::vector<float> expected_stripe_widths(const PinholeCamera& camera, double line_width, double slack = 2.5);

/// Field point to robot frame and back (ground plane).
FieldPoint field_to_robot(const RobotPose& pose, const FieldPoint& field_point);
FieldPoint robot_to_field(const RobotPose& pose, const FieldPoint& robot_point);

}  // namespace fieldline
