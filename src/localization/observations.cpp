#include "fieldline/localization/observations.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "validation.hpp"

namespace fieldline {

using detail::require;

namespace {

double segment_length(const ImageSegment& s) { return std::hypot(s.end.u - s.start.u, s.end.v - s.start.v); }

// The number of samples a segment gets at a spacing: endpoints included.
int sample_count(const ImageSegment& s, double spacing) {
  const double length = segment_length(s);
  if (!std::isfinite(length)) return 0;
  return 1 + static_cast<int>(std::min(1e6, std::floor(length / spacing)));
}

// Every segment sampled at the params' spacing, or wider when the samples would exceed the cap
// (the cap is then met within one sample per segment).
template <typename Camera, typename Sigma>
void project_samples(const std::vector<ImageSegment>& segments, const Camera& camera, const ObservationParams& params,
                     Sigma&& sigma_at, std::vector<GroundObservation>& out) {
  out.clear();
  if (segments.empty()) return;
  double spacing = params.sample_spacing_px;
  long total = 0;
  for (const ImageSegment& s : segments) total += sample_count(s, spacing);
  if (total > params.max_observations) {
    double length = 0;
    for (const ImageSegment& s : segments) length += std::isfinite(segment_length(s)) ? segment_length(s) : 0.0;
    spacing = std::max(spacing, length / std::max(1.0, double(params.max_observations - long(segments.size()))));
  }
  const RobotPose robot{};  // the robot's own frame
  for (const ImageSegment& s : segments) {
    const int n = sample_count(s, spacing);
    for (int i = 0; i < n && static_cast<int>(out.size()) < params.max_observations; ++i) {
      const double t = n == 1 ? 0.5 : double(i) / (n - 1);
      const ImagePoint pixel{s.start.u + t * (s.end.u - s.start.u), s.start.v + t * (s.end.v - s.start.v)};
      const auto ground = camera.pixel_to_ground(robot, pixel);
      if (!ground) continue;
      const double range = std::hypot(ground->x, ground->y);
      if (!(range <= params.max_range)) continue;
      const double sigma = sigma_at(pixel, *ground, range);
      if (!(sigma <= params.max_sigma)) continue;
      out.push_back({*ground, sigma});
    }
  }
}

double combined_sigma(double projected, double range, const ObservationParams& params) {
  const double calibration = params.range_sigma_fraction * range;
  return std::sqrt(projected * projected + calibration * calibration + params.min_sigma * params.min_sigma);
}

}  // namespace

void validate(const ObservationParams& p) {
  require(p.sample_spacing_px >= 1 && p.sample_spacing_px <= 1000, "observations.sample_spacing_px", "in 1..1000",
          p.sample_spacing_px);
  require(p.pixel_sigma >= 0 && p.pixel_sigma <= 100, "observations.pixel_sigma", "in 0..100", p.pixel_sigma);
  require(p.min_sigma >= 0.001 && p.min_sigma <= 1, "observations.min_sigma", "in 0.001..1", p.min_sigma);
  require(p.range_sigma_fraction >= 0 && p.range_sigma_fraction <= 1, "observations.range_sigma_fraction", "in 0..1",
          p.range_sigma_fraction);
  require(p.max_range > 0 && p.max_range <= 100, "observations.max_range", "in (0, 100]", p.max_range);
  require(p.max_sigma > 0 && p.max_sigma <= 10, "observations.max_sigma", "in (0, 10]", p.max_sigma);
  require(p.max_observations >= 1 && p.max_observations <= 10000, "observations.max_observations", "in 1..10000",
          p.max_observations);
}

double pinhole_ground_sigma(double range, double height, double focal_px, const ObservationParams& params) {
  const double projected = params.pixel_sigma * (range * range + height * height) / (height * focal_px);
  return combined_sigma(projected, range, params);
}

void observations_from_segments(const std::vector<ImageSegment>& segments, const PinholeCamera& camera,
                                const ObservationParams& params, std::vector<GroundObservation>& out) {
  const CameraMount& mount = camera.mount();
  const double focal = std::min(camera.intrinsics().fx, camera.intrinsics().fy);
  project_samples(
      segments, camera, params,
      [&](const ImagePoint&, const FieldPoint& ground, double) {
        const double range = std::hypot(ground.x - mount.x_offset, ground.y - mount.y_offset);
        return pinhole_ground_sigma(range, mount.height, focal, params);
      },
      out);
}

void observations_from_segments(const std::vector<ImageSegment>& segments, const OmniCamera& camera,
                                const ObservationParams& params, std::vector<GroundObservation>& out) {
  const OmniCalibration& c = camera.calibration();
  project_samples(
      segments, camera, params,
      [&](const ImagePoint& pixel, const FieldPoint&, double range) {
        // The table's slope (metres per pixel of radius) is the radial error; across,
        // a pixel moves the point by range / radius.
        const double radius = std::hypot(pixel.u - c.centre_u, pixel.v - c.centre_v);
        const auto inner = camera.distance_at_radius(std::max(c.pixel_radius.front(), radius - 0.5));
        const auto outer = camera.distance_at_radius(std::min(c.pixel_radius.back(), radius + 0.5));
        const double radial = inner && outer ? (*outer - *inner) : 0.0;
        const double across = radius > 0 ? range / radius : 0.0;
        return combined_sigma(params.pixel_sigma * std::max(radial, across), range, params);
      },
      out);
}

void image_segments(const std::vector<RobustSegment>& segments, std::vector<ImageSegment>& out) {
  out.clear();
  for (const RobustSegment& s : segments) out.push_back({{s.start.x, s.start.y}, {s.end.x, s.end.y}});
}

void image_segments(const std::vector<Segment>& segments, std::vector<ImageSegment>& out) {
  out.clear();
  for (const Segment& s : segments) {
    out.push_back({{double(s.start.x), double(s.start.y)}, {double(s.end.x), double(s.end.y)}});
  }
}

void validate(const GroundPointNoise& n) {
  require(n.sigma_at_zero >= 0.001 && n.sigma_at_zero <= 10, "ground_points.sigma_at_zero", "in 0.001..10",
          n.sigma_at_zero);
  require(n.sigma_per_metre >= 0 && n.sigma_per_metre <= 10, "ground_points.sigma_per_metre", "in 0..10",
          n.sigma_per_metre);
  require(n.max_range > 0 && n.max_range <= 100, "ground_points.max_range", "in (0, 100]", n.max_range);
  require(n.max_observations >= 1 && n.max_observations <= 10000, "ground_points.max_observations", "in 1..10000",
          n.max_observations);
}

void observations_from_ground_points(const std::vector<FieldPoint>& robot_points, const GroundPointNoise& noise,
                                     std::vector<GroundObservation>& out) {
  out.clear();
  // Over the cap, keep an even spread rather than the first points (which may all be one line).
  const std::size_t n = robot_points.size();
  const std::size_t cap = static_cast<std::size_t>(noise.max_observations);
  const double stride = n > cap ? double(n) / double(cap) : 1.0;
  for (double k = 0; k < double(n) && out.size() < cap; k += stride) {
    const FieldPoint& p = robot_points[static_cast<std::size_t>(k)];
    const double range = std::hypot(p.x, p.y);
    if (!std::isfinite(range) || range > noise.max_range) continue;
    out.push_back({p, noise.sigma_at_zero + noise.sigma_per_metre * range});
  }
}

}  // namespace fieldline
