#include "fieldline/geometry/camera.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "fieldline/image.hpp"

namespace fieldline {

namespace {

Matrix3 multiply(const Matrix3& a, const Matrix3& b) {
  Matrix3 c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) c[i][j] += a[i][k] * b[k][j];
  return c;
}

Vec3 rotate(const Matrix3& m, const Vec3& v) {
  return {m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
          m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z};
}

Vec3 rotate_inverse(const Matrix3& m, const Vec3& v) {
  return {m[0][0] * v.x + m[1][0] * v.y + m[2][0] * v.z, m[0][1] * v.x + m[1][1] * v.y + m[2][1] * v.z,
          m[0][2] * v.x + m[1][2] * v.y + m[2][2] * v.z};
}

Matrix3 rotation_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {{{c, -s, 0}, {s, c, 0}, {0, 0, 1}}};
}
Matrix3 rotation_y(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}};
}

void require_finite(double value, const char* name) {
  if (!std::isfinite(value)) throw std::invalid_argument(std::string("camera: ") + name + " must be finite");
}

}  // namespace

FieldPoint field_to_robot(const RobotPose& pose, const FieldPoint& p) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  const double dx = p.x - pose.x, dy = p.y - pose.y;
  return {c * dx + s * dy, -s * dx + c * dy};
}

FieldPoint robot_to_field(const RobotPose& pose, const FieldPoint& p) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  return {pose.x + c * p.x - s * p.y, pose.y + s * p.x + c * p.y};
}

PinholeCamera::PinholeCamera(const PinholeIntrinsics& intrinsics, const CameraMount& mount)
    : intrinsics_(intrinsics), mount_(mount) {
  const PinholeIntrinsics& k = intrinsics_;
  // A camera is for an image the library can hold: expected_stripe_widths and resized() do work and
  // allocate per row, and a calibration claiming 2 billion rows must not cost 8 GB.
  if (k.width < 1 || k.height < 1 || k.width > kMaxImageSide || k.height > kMaxImageSide) {
    throw std::invalid_argument("camera: width and height must be in 1.." + std::to_string(kMaxImageSide) + ", got " +
                                std::to_string(k.width) + "x" + std::to_string(k.height));
  }
  for (const auto& [value, name] : {std::pair{k.fx, "fx"},
                                    {k.fy, "fy"},
                                    {k.cx, "cx"},
                                    {k.cy, "cy"},
                                    {k.k1, "k1"},
                                    {k.k2, "k2"},
                                    {k.p1, "p1"},
                                    {k.p2, "p2"},
                                    {k.k3, "k3"},
                                    {mount.height, "height"},
                                    {mount.pitch, "pitch"},
                                    {mount.roll, "roll"},
                                    {mount.yaw, "yaw"},
                                    {mount.x_offset, "x_offset"},
                                    {mount.y_offset, "y_offset"}}) {
    require_finite(value, name);
  }
  if (!(k.fx > 0 && k.fy > 0)) throw std::invalid_argument("camera: fx and fy must be positive");
  if (!(mount.height > 0)) throw std::invalid_argument("camera: the mount height must be above the ground (> 0 m)");
  // Camera axes in robot coordinates at zero angles: x right = -y, y down = -z, z forward = +x.
  const Matrix3 base{{{0, 0, 1}, {-1, 0, 0}, {0, -1, 0}}};
  const Matrix3 roll = rotation_z(mount.roll);  // about the optical axis, in the camera frame
  camera_to_robot_ = multiply(multiply(multiply(rotation_z(mount.yaw), rotation_y(mount.pitch)), base), roll);
  // Radial distortion folds back beyond the radius where r * (1 + k1 r^2 + k2 r^4 + k3 r^6) stops
  // growing; points past it would project onto wrong pixels, so they count as not visible.
  double radius = 0;
  const double step = 1e-3, limit = 3.0;
  while (radius < limit) {
    const double r2 = (radius + step) * (radius + step);
    const double derivative = 1 + 3 * k.k1 * r2 + 5 * k.k2 * r2 * r2 + 7 * k.k3 * r2 * r2 * r2;
    if (derivative <= 0) break;
    radius += step;
  }
  max_radius_squared_ = radius * radius;
}

PinholeCamera PinholeCamera::resized(int width, int height) const {
  PinholeIntrinsics k = intrinsics_;
  const double sx = static_cast<double>(width) / k.width, sy = static_cast<double>(height) / k.height;
  // Square pixels stay square: both focal lengths follow the width; the principal point keeps its
  // relative position.
  k.fx *= sx;
  k.fy *= sx;
  k.cx = (k.cx + 0.5) * sx - 0.5;
  k.cy = (k.cy + 0.5) * sy - 0.5;
  k.width = width;
  k.height = height;
  return PinholeCamera(k, mount_);
}

Vec3 PinholeCamera::position_in_field(const RobotPose& pose) const {
  const FieldPoint p = robot_to_field(pose, {mount_.x_offset, mount_.y_offset});
  return {p.x, p.y, mount_.height};
}

Matrix3 PinholeCamera::rotation_to_field(const RobotPose& pose) const {
  return multiply(rotation_z(pose.theta), camera_to_robot_);
}

std::array<double, 2> PinholeCamera::distort(double x, double y) const {
  const PinholeIntrinsics& k = intrinsics_;
  const double r2 = x * x + y * y;
  const double radial = 1 + k.k1 * r2 + k.k2 * r2 * r2 + k.k3 * r2 * r2 * r2;
  return {x * radial + 2 * k.p1 * x * y + k.p2 * (r2 + 2 * x * x),
          y * radial + k.p1 * (r2 + 2 * y * y) + 2 * k.p2 * x * y};
}

std::array<double, 2> PinholeCamera::undistort(double xd, double yd) const {
  const PinholeIntrinsics& k = intrinsics_;
  double x = xd, y = yd;
  for (int iteration = 0; iteration < 20; ++iteration) {
    const double r2 = x * x + y * y;
    const double radial = 1 + k.k1 * r2 + k.k2 * r2 * r2 + k.k3 * r2 * r2 * r2;
    const double dx = 2 * k.p1 * x * y + k.p2 * (r2 + 2 * x * x);
    const double dy = k.p1 * (r2 + 2 * y * y) + 2 * k.p2 * x * y;
    x = (xd - dx) / radial;
    y = (yd - dy) / radial;
  }
  return {x, y};
}

Projection PinholeCamera::project(const RobotPose& pose, const Vec3& field_point) const {
  const Vec3 origin = position_in_field(pose);
  const Vec3 relative{field_point.x - origin.x, field_point.y - origin.y, field_point.z - origin.z};
  const Vec3 in_camera = rotate_inverse(rotation_to_field(pose), relative);
  Projection result;
  if (in_camera.z <= 1e-9) return result;  // behind the camera
  const double x = in_camera.x / in_camera.z, y = in_camera.y / in_camera.z;
  const auto [xd, yd] = distort(x, y);
  result.pixel = {intrinsics_.fx * xd + intrinsics_.cx, intrinsics_.fy * yd + intrinsics_.cy};
  result.visible = x * x + y * y <= max_radius_squared_ && result.pixel.u >= -0.5 &&
                   result.pixel.u < intrinsics_.width - 0.5 && result.pixel.v >= -0.5 &&
                   result.pixel.v < intrinsics_.height - 0.5;
  return result;
}

Vec3 PinholeCamera::ray_direction(const RobotPose& pose, ImagePoint pixel) const {
  const auto [x, y] =
      undistort((pixel.u - intrinsics_.cx) / intrinsics_.fx, (pixel.v - intrinsics_.cy) / intrinsics_.fy);
  const double norm = std::sqrt(x * x + y * y + 1);
  return rotate(rotation_to_field(pose), Vec3{x / norm, y / norm, 1 / norm});
}

std::optional<FieldPoint> PinholeCamera::pixel_to_ground(const RobotPose& pose, ImagePoint pixel) const {
  const Vec3 direction = ray_direction(pose, pixel);
  if (direction.z >= -1e-9) return std::nullopt;  // at or above the horizon
  const Vec3 origin = position_in_field(pose);
  const double t = -origin.z / direction.z;
  return FieldPoint{origin.x + t * direction.x, origin.y + t * direction.y};
}

OmniCamera::OmniCamera(const OmniCalibration& calibration) : calibration_(calibration) {
  const auto& r = calibration_.pixel_radius;
  const auto& d = calibration_.ground_distance;
  if (r.size() != d.size() || r.size() < 2) {
    throw std::invalid_argument("omni camera: the radius and distance tables need the same length, at least 2");
  }
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (!std::isfinite(r[i]) || !std::isfinite(d[i]) || r[i] < 0 || d[i] < 0) {
      throw std::invalid_argument("omni camera: table entries must be finite and non-negative");
    }
    if (i > 0 && (r[i] <= r[i - 1] || d[i] <= d[i - 1])) {
      throw std::invalid_argument("omni camera: the table must be strictly increasing (entry " + std::to_string(i) +
                                  ")");
    }
  }
}

namespace {
std::optional<double> interpolate(const std::vector<double>& from, const std::vector<double>& to, double value) {
  if (!(value >= from.front() && value <= from.back())) return std::nullopt;
  const auto upper = std::upper_bound(from.begin(), from.end(), value);
  const std::size_t i = upper == from.end() ? from.size() - 1 : static_cast<std::size_t>(upper - from.begin());
  const std::size_t lo = i - 1;
  const double f = (value - from[lo]) / (from[i] - from[lo]);
  return to[lo] + f * (to[i] - to[lo]);
}
}  // namespace

std::optional<double> OmniCamera::distance_at_radius(double pixel_radius) const {
  return interpolate(calibration_.pixel_radius, calibration_.ground_distance, pixel_radius);
}

std::optional<double> OmniCamera::radius_at_distance(double ground_distance) const {
  return interpolate(calibration_.ground_distance, calibration_.pixel_radius, ground_distance);
}

Projection OmniCamera::project(const RobotPose& pose, const FieldPoint& ground) const {
  const FieldPoint p = field_to_robot(pose, ground);
  Projection result;
  const auto radius = radius_at_distance(std::hypot(p.x, p.y));
  if (!radius) return result;
  const double angle = calibration_.rotation + std::atan2(p.y, p.x);
  result.pixel = {calibration_.centre_u + *radius * std::cos(angle), calibration_.centre_v - *radius * std::sin(angle)};
  result.visible = calibration_.width <= 0 || (result.pixel.u >= -0.5 && result.pixel.u < calibration_.width - 0.5 &&
                                               result.pixel.v >= -0.5 && result.pixel.v < calibration_.height - 0.5);
  return result;
}

std::optional<FieldPoint> OmniCamera::pixel_to_ground(const RobotPose& pose, ImagePoint pixel) const {
  const double du = pixel.u - calibration_.centre_u, dv = -(pixel.v - calibration_.centre_v);
  const auto distance = distance_at_radius(std::hypot(du, dv));
  if (!distance) return std::nullopt;
  const double angle = std::atan2(dv, du) - calibration_.rotation;
  return robot_to_field(pose, {*distance * std::cos(angle), *distance * std::sin(angle)});
}

std::vector<float> expected_stripe_widths(const PinholeCamera& camera, double line_width, double slack) {
  const int h = camera.height();
  std::vector<float> widths(static_cast<std::size_t>(h), 0.0f);
  const RobotPose pose{};
  const double u = camera.intrinsics().cx;
  int highest_ground = -1;
  for (int v = h - 1; v >= 0; --v) {
    const auto ground = camera.pixel_to_ground(pose, ImagePoint{u, double(v)});
    if (!ground) break;
    const Projection here = camera.project(pose, *ground);
    // Away from the camera (the image's vertical) and across (its horizontal), on the ground.
    const double range = std::hypot(ground->x, ground->y);
    const double fx = ground->x / range, fy = ground->y / range;
    const Projection along = camera.project(pose, FieldPoint{ground->x + fx * line_width, ground->y + fy * line_width});
    const Projection across =
        camera.project(pose, FieldPoint{ground->x - fy * line_width, ground->y + fx * line_width});
    double width = 0;
    if (along.pixel.v == along.pixel.v) width = std::max(width, std::abs(along.pixel.v - here.pixel.v));
    if (across.pixel.u == across.pixel.u) width = std::max(width, std::abs(across.pixel.u - here.pixel.u));
    widths[static_cast<std::size_t>(v)] = static_cast<float>(std::min(4096.0, std::max(1.0, width * slack + 2)));
    highest_ground = v;
  }
  const float top = highest_ground >= 0 ? widths[static_cast<std::size_t>(highest_ground)] : 4.0f;
  for (int v = 0; v < (highest_ground >= 0 ? highest_ground : h); ++v) widths[static_cast<std::size_t>(v)] = top;
  return widths;
}

}  // namespace fieldline
