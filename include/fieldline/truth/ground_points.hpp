#pragma once
// The ground points a robot would see of a field's lines (robot frame), sampled along the line
// centres, with a fixed-seed noise: observations for localization tests and benchmarks that do
// not need images.

#include <cstdint>
#include <vector>

#include "fieldline/geometry/camera.hpp"
#include "fieldline/geometry/field_model.hpp"

namespace fieldline {

struct LineView {
  double min_range = 0.3, max_range = 6.0;  ///< metres from the robot
  double half_fov = 1.0;                    ///< radians each side of the heading (pi: all around)
  double spacing = 0.1;                     ///< metres between samples along the lines
  double sigma = 0.0;                       ///< Gaussian noise on each coordinate, metres
};

struct LinePoint {
  FieldPoint point;  ///< robot frame
  double sigma = 0;  ///< the view's sigma (what the point was drawn with)
};

/// Every line and arc of `field`, sampled every `view.spacing` metres, as seen from `pose`.
/// Deterministic for the seed (SplitMix64).
std::vector<LinePoint> visible_line_points(const FieldModel& field, const RobotPose& pose, const LineView& view = {},
                                           std::uint64_t seed = 1);

}  // namespace fieldline
