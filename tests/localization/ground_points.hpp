#pragma once
// Test support: shared distance maps, the ground points a robot would see as observations, and
// simple error measures.

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fieldline/geometry/camera.hpp"
#include "fieldline/localization/distance_map.hpp"
#include "fieldline/localization/observations.hpp"
#include "fieldline/localization/pose_refinement.hpp"
#include "fieldline/truth/ground_points.hpp"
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

using ViewParams = LineView;

/// visible_line_points as observations (sigma at least 1 cm).
inline std::vector<GroundObservation> visible_points(const FieldModel& field, const RobotPose& pose,
                                                     const ViewParams& view = {}, std::uint64_t seed = 1) {
  std::vector<GroundObservation> out;
  for (const LinePoint& p : visible_line_points(field, pose, view, seed))
    out.push_back({p.point, std::max(0.01, p.sigma)});
  return out;
}

inline double position_error(const RobotPose& a, const RobotPose& b) { return std::hypot(a.x - b.x, a.y - b.y); }
inline double heading_error_deg(const RobotPose& a, const RobotPose& b) {
  return std::abs(wrap_angle(a.theta - b.theta)) * 180 / 3.14159265358979323846;
}

}  // namespace fieldline::test
