#pragma once
// Observations on the ground: points of the painted lines in the robot's frame (metres, x forward,
// y left), each with a standard deviation. They come from a detector's image segments projected
// through a camera model, or directly from a robot whose vision already works on the ground (as
// in the Falcons' MRA files).

#include <vector>

#include "fieldline/collinearity.hpp"
#include "fieldline/geometry/camera.hpp"
#include "fieldline/robust_detector.hpp"

namespace fieldline {

struct GroundObservation {
  FieldPoint point;     ///< robot frame, metres
  double sigma = 0.05;  ///< 1-sigma position uncertainty, metres (isotropic, conservative)
};

/// How image segments become ground points.
struct ObservationParams {
  double sample_spacing_px = 8;  ///< distance between samples along a segment (1..1000 px)
  /// The detector's centre-line noise, pixels: propagated through the projection, it makes far
  /// points less certain (their ground distance changes fast per pixel).
  double pixel_sigma = 1.0;
  double min_sigma = 0.03;  ///< metres, added in quadrature (map resolution, calibration)
  /// Calibration error that grows with range (a mount pitch off by a fraction of a degree moves far
  /// points most): sigma += range * this, in quadrature.
  double range_sigma_fraction = 0.01;
  double max_range = 9.0;      ///< metres from the robot; farther points (near the horizon) are dropped
  double max_sigma = 0.5;      ///< metres; points less certain than this are dropped
  int max_observations = 400;  ///< cap per frame: samples are spread evenly over all segments
};

/// Throws std::invalid_argument naming the field.
void validate(const ObservationParams& params);

/// An image segment by its two endpoints, pixels.
struct ImageSegment {
  ImagePoint start, end;
};

/// Samples every segment evenly (endpoints included), projects each sample to the ground through
/// the camera (robot frame: the camera's mount is relative to the robot) and keeps the points
/// in front of the horizon, inside max_range and max_sigma. `out` is overwritten; its capacity is
/// reused, so a caller that keeps it across frames allocates nothing after the first.
void observations_from_segments(const std::vector<ImageSegment>& segments, const PinholeCamera& camera,
                                const ObservationParams& params, std::vector<GroundObservation>& out);
void observations_from_segments(const std::vector<ImageSegment>& segments, const OmniCamera& camera,
                                const ObservationParams& params, std::vector<GroundObservation>& out);

/// The segments of either detector as image segments (out overwritten, capacity reused).
void image_segments(const std::vector<RobustSegment>& segments, std::vector<ImageSegment>& out);
void image_segments(const std::vector<Segment>& segments, std::vector<ImageSegment>& out);

/// The standard deviation of a ground point seen `range` metres from the camera's foot by a
/// pinhole camera `height` metres up with focal length `focal_px`: a pixel of error along the
/// image's vertical moves the point by (range^2 + height^2) / (height * focal) metres, which
/// dominates the error across.
double pinhole_ground_sigma(double range, double height, double focal_px, const ObservationParams& params);

/// Points already on the ground (robot frame): sigma = sigma_at_zero + sigma_per_metre * range.
struct GroundPointNoise {
  double sigma_at_zero = 0.02;
  double sigma_per_metre = 0.01;
  double max_range = 20.0;  ///< metres (an MSL field's diagonal is 26 m)
  int max_observations = 400;
};
void validate(const GroundPointNoise& noise);
void observations_from_ground_points(const std::vector<FieldPoint>& robot_points, const GroundPointNoise& noise,
                                     std::vector<GroundObservation>& out);

}  // namespace fieldline
