// The features of a rendered scene (fieldline/truth/feature_truth.hpp), from the field model's
// line layout through the scene's camera. Kept apart from the renderer's drawing: ground_truth()
// calls it with the renderer's occlusion test.

#include "fieldline/truth/feature_truth.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "../robust/intersection_classification.hpp"

namespace fieldline {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kOnLine = 1e-6;  // metres: the field model's lines meet exactly, up to rounding
}  // namespace

FeatureTruth feature_truth(const Scene& scene, const std::function<bool(const FieldPoint&)>& occluded) {
  FeatureTruth out;
  const PinholeCamera& camera = scene.camera;
  const FieldModel& field = scene.field;
  const auto seen = [&](const FieldPoint& p, Projection& projection) {
    projection = camera.project(scene.pose, p);
    return projection.visible && !occluded(p);
  };

  // Intersections: every pair of straight lines that meet, by where each one meets the other.
  for (std::size_t i = 0; i < field.lines.size(); ++i) {
    const FieldLine& a = field.lines[i];
    const double la = std::hypot(a.end.x - a.start.x, a.end.y - a.start.y);
    if (la < kTruthMinLineLength) continue;
    for (std::size_t j = i + 1; j < field.lines.size(); ++j) {
      const FieldLine& b = field.lines[j];
      const double lb = std::hypot(b.end.x - b.start.x, b.end.y - b.start.y);
      if (lb < kTruthMinLineLength) continue;
      const double ux = (a.end.x - a.start.x) / la, uy = (a.end.y - a.start.y) / la;
      const double vx = (b.end.x - b.start.x) / lb, vy = (b.end.y - b.start.y) / lb;
      const double sine = ux * vy - uy * vx;
      if (std::abs(sine) < 1e-9) continue;  // parallel lines do not meet
      const double ox = b.start.x - a.start.x, oy = b.start.y - a.start.y;
      const double ta = (ox * vy - oy * vx) / sine, tb = (ox * uy - oy * ux) / sine;
      if (ta < -kOnLine || ta > la + kOnLine || tb < -kOnLine || tb > lb + kOnLine) continue;
      const bool a_ends = ta < kOnLine || ta > la - kOnLine, b_ends = tb < kOnLine || tb > lb - kOnLine;
      TruthIntersection x;
      x.first = a.name;
      x.second = b.name;
      x.type = detail::classify_intersection(a_ends, b_ends, x.first, x.second);
      const FieldPoint at{a.start.x + ta * ux, a.start.y + ta * uy};
      Projection junction;
      if (!seen(at, junction)) continue;
      x.u = junction.pixel.u;
      x.v = junction.pixel.v;
      // The arms: along each line away from the junction, one way where the line ends there, both
      // ways where it passes through.
      struct Arm {
        double dx, dy, length;
      };
      std::array<Arm, 4> arms{};
      std::size_t count = 0;
      const auto add_arms = [&](double dx, double dy, double t, double length, bool ends) {
        if (!ends || t < kOnLine) arms[count++] = {dx, dy, std::min(kTruthArmLength, length - t)};
        if (!ends || t > length - kOnLine) arms[count++] = {-dx, -dy, std::min(kTruthArmLength, t)};
      };
      add_arms(ux, uy, ta, la, a_ends);
      add_arms(vx, vy, tb, lb, b_ends);
      x.complete = true;
      for (std::size_t k = 0; k < count && x.complete; ++k) {
        for (double share : {0.5, 1.0}) {
          const FieldPoint p{at.x + arms[k].dx * arms[k].length * share, at.y + arms[k].dy * arms[k].length * share};
          Projection arm;
          if (!seen(p, arm)) {
            x.complete = false;
            break;
          }
          if (share == 1.0 && std::hypot(arm.pixel.u - x.u, arm.pixel.v - x.v) < kTruthArmPixels) x.complete = false;
        }
      }
      out.intersections.push_back(x);
    }
  }

  // Where an arc meets a straight line (the centre circle crosses the halfway line, a corner arc
  // ends on the touch and goal lines): a detector sees the arc as chords or as an ellipse, so the
  // junctions it reports there are right in place but of no defined type. They are listed, never
  // complete: finding one is neither required nor false.
  for (const FieldArc& arc : field.arcs) {
    for (const FieldLine& line : field.lines) {
      const double length = std::hypot(line.end.x - line.start.x, line.end.y - line.start.y);
      if (length < kTruthMinLineLength) continue;
      const double ux = (line.end.x - line.start.x) / length, uy = (line.end.y - line.start.y) / length;
      // |start + t u - centre| = radius: t^2 + 2 b t + c = 0.
      const double ox = line.start.x - arc.centre.x, oy = line.start.y - arc.centre.y;
      const double b = ox * ux + oy * uy, c = ox * ox + oy * oy - arc.radius * arc.radius;
      const double discriminant = b * b - c;
      if (discriminant < 0) continue;
      for (double sign : {-1.0, 1.0}) {
        const double t = -b + sign * std::sqrt(discriminant);
        if (t < -kOnLine || t > length + kOnLine) continue;
        const FieldPoint at{line.start.x + t * ux, line.start.y + t * uy};
        double angle = std::atan2(at.y - arc.centre.y, at.x - arc.centre.x);
        while (angle < arc.start_angle - kOnLine) angle += 2 * kPi;
        if (angle > arc.end_angle + kOnLine) continue;
        const bool arc_ends = arc.end_angle - arc.start_angle < 2 * kPi - kOnLine &&
                              (angle < arc.start_angle + kOnLine || angle > arc.end_angle - kOnLine);
        const bool line_ends = t < kOnLine || t > length - kOnLine;
        Projection junction;
        if (!seen(at, junction)) continue;
        TruthIntersection x;
        x.u = junction.pixel.u;
        x.v = junction.pixel.v;
        x.first = arc.name;
        x.second = line.name;
        x.type = detail::classify_intersection(arc_ends, line_ends, x.first, x.second);
        x.complete = false;
        out.intersections.push_back(x);
        if (discriminant == 0) break;  // a tangent touches once
      }
    }
  }

  // Ellipses: the whole circle of each arc must lie in front of the camera (else its image is not
  // an ellipse), and some of the arc itself must be seen.
  const Vec3 origin = camera.position_in_field(scene.pose);
  const Matrix3 rotation =
      camera.rotation_to_field(scene.pose);  // camera to field: its third column is the optical axis
  constexpr int kCirclePoints = 360;
  std::vector<SubpixelPoint> projected;
  for (const FieldArc& arc : field.arcs) {
    projected.clear();
    bool in_front = true;
    for (int k = 0; k < kCirclePoints && in_front; ++k) {
      const double t = 2 * kPi * k / kCirclePoints;
      const FieldPoint p{arc.centre.x + arc.radius * std::cos(t), arc.centre.y + arc.radius * std::sin(t)};
      const double depth =
          rotation[0][2] * (p.x - origin.x) + rotation[1][2] * (p.y - origin.y) + rotation[2][2] * (0 - origin.z);
      if (depth <= 1e-3) {
        in_front = false;
        break;
      }
      const Projection projection = camera.project(scene.pose, p);
      projected.push_back({projection.pixel.u, projection.pixel.v});
    }
    if (!in_front) continue;
    TruthEllipse truth;
    truth.arc = arc.name;
    if (!fit_ellipse(projected.data(), projected.size(), truth.ellipse)) continue;
    // The arc's own visible share, one sample per degree.
    const int samples = std::max(2, static_cast<int>(std::ceil((arc.end_angle - arc.start_angle) * 180 / kPi)));
    int visible = 0;
    for (int k = 0; k < samples; ++k) {
      const double t = arc.start_angle + (arc.end_angle - arc.start_angle) * (k + 0.5) / samples;
      Projection projection;
      if (seen({arc.centre.x + arc.radius * std::cos(t), arc.centre.y + arc.radius * std::sin(t)}, projection))
        ++visible;
    }
    truth.visible_fraction = static_cast<double>(visible) / samples;
    if (visible > 0) out.ellipses.push_back(truth);
  }
  return out;
}

}  // namespace fieldline
