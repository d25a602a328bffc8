#pragma once
// Test support: the ground points a robot would see of a field's lines (robot frame), with a
// fixed-seed noise, and simple error measures.

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fieldline/geometry/camera.hpp"
#include "fieldline/localization/distance_map.hpp"
#include "fieldline/localization/observations.hpp"
#include "fieldline/localization/pose_refinement.hpp"
#include "fieldline/truth/scene.hpp"

namespace fieldline::test {

/// One distance map per preset for the whole test program (building one takes a fraction of a
/// second; the maps are immutable).
inline const FieldDistanceMap& preset_map(const std::string& preset) {
  static std::map<std::string, std::unique_ptr<FieldDistanceMap>> maps;
  auto& slot = maps[preset];
  if (!slot) slot = std::make_unique<FieldDistanceMap>(field_preset(preset));
  return *slot;
}

struct ViewParams {
  double min_range = 0.3, max_range = 6.0;
  double half_fov = 1.0;   ///< radians each side of the heading (pi: all around)
  double spacing = 0.1;    ///< metres along the lines
  double sigma = 0.0;      ///< Gaussian noise on each point, metres
};

inline void add_if_visible(const RobotPose& pose, const FieldPoint& field_point, const ViewParams& view,
                           SplitMix64& noise, std::vector<GroundObservation>& out) {
  FieldPoint q = field_to_robot(pose, field_point);
  const double range = std::hypot(q.x, q.y);
  if (range < view.min_range || range > view.max_range || std::abs(std::atan2(q.y, q.x)) > view.half_fov) return;
  q.x += view.sigma * noise.normal();
  q.y += view.sigma * noise.normal();
  out.push_back({q, std::max(0.01, view.sigma)});
}

/// Every line and arc of `field`, sampled every `view.spacing` metres, as seen from `pose`.
inline std::vector<GroundObservation> visible_points(const FieldModel& field, const RobotPose& pose,
                                                     const ViewParams& view = {}, std::uint64_t seed = 1) {
  SplitMix64 noise(seed);
  std::vector<GroundObservation> out;
  for (const FieldLine& line : field.lines) {
    const double length = std::hypot(line.end.x - line.start.x, line.end.y - line.start.y);
    const int n = std::max(1, static_cast<int>(length / view.spacing));
    for (int i = 0; i <= n; ++i) {
      const double t = double(i) / n;
      add_if_visible(pose, {line.start.x + t * (line.end.x - line.start.x), line.start.y + t * (line.end.y - line.start.y)},
                     view, noise, out);
    }
  }
  for (const FieldArc& arc : field.arcs) {
    const int n = std::max(1, static_cast<int>(arc.radius * (arc.end_angle - arc.start_angle) / view.spacing));
    for (int i = 0; i <= n; ++i) {
      const double a = arc.start_angle + (arc.end_angle - arc.start_angle) * i / n;
      add_if_visible(pose, {arc.centre.x + arc.radius * std::cos(a), arc.centre.y + arc.radius * std::sin(a)}, view,
                     noise, out);
    }
  }
  return out;
}

inline double position_error(const RobotPose& a, const RobotPose& b) { return std::hypot(a.x - b.x, a.y - b.y); }
inline double heading_error_deg(const RobotPose& a, const RobotPose& b) {
  return std::abs(wrap_angle(a.theta - b.theta)) * 180 / 3.14159265358979323846;
}

}  // namespace fieldline::test
