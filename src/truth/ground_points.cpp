#include "fieldline/truth/ground_points.hpp"

#include <algorithm>
#include <cmath>

#include "fieldline/truth/scene.hpp"

namespace fieldline {

namespace {

void add_if_visible(const RobotPose& pose, const FieldPoint& field_point, const LineView& view, SplitMix64& noise,
                    std::vector<LinePoint>& out) {
  FieldPoint q = field_to_robot(pose, field_point);
  const double range = std::hypot(q.x, q.y);
  if (range < view.min_range || range > view.max_range || std::abs(std::atan2(q.y, q.x)) > view.half_fov) return;
  q.x += view.sigma * noise.normal();
  q.y += view.sigma * noise.normal();
  out.push_back({q, view.sigma});
}

}  // namespace

std::vector<LinePoint> visible_line_points(const FieldModel& field, const RobotPose& pose, const LineView& view,
                                           std::uint64_t seed) {
  SplitMix64 noise(seed);
  std::vector<LinePoint> out;
  const double spacing = std::max(view.spacing, 1e-3);
  for (const FieldLine& line : field.lines) {
    const double length = std::hypot(line.end.x - line.start.x, line.end.y - line.start.y);
    const int n = std::max(1, static_cast<int>(std::min(1e6, length / spacing)));
    for (int i = 0; i <= n; ++i) {
      const double t = double(i) / n;
      add_if_visible(pose,
                     {line.start.x + t * (line.end.x - line.start.x), line.start.y + t * (line.end.y - line.start.y)},
                     view, noise, out);
    }
  }
  for (const FieldArc& arc : field.arcs) {
    const int n =
        std::max(1, static_cast<int>(std::min(1e6, arc.radius * (arc.end_angle - arc.start_angle) / spacing)));
    for (int i = 0; i <= n; ++i) {
      const double a = arc.start_angle + (arc.end_angle - arc.start_angle) * i / n;
      add_if_visible(pose, {arc.centre.x + arc.radius * std::cos(a), arc.centre.y + arc.radius * std::sin(a)}, view,
                     noise, out);
    }
  }
  return out;
}

}  // namespace fieldline
