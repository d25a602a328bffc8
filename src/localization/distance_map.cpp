#include "fieldline/localization/distance_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fieldline {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;

// The nearest point of one primitive and the unit normal of its tangent line there (pointing
// towards the query point when it is off the line).
struct Foot {
  FieldPoint point;
  double nx = 0, ny = 1;
  double distance_squared = 0;
};

Foot make_foot(const FieldPoint& p, const FieldPoint& q, double fallback_nx, double fallback_ny) {
  Foot f;
  f.point = q;
  const double dx = p.x - q.x, dy = p.y - q.y;
  f.distance_squared = dx * dx + dy * dy;
  const double d = std::sqrt(f.distance_squared);
  if (d > 1e-12) {
    f.nx = dx / d;
    f.ny = dy / d;
  } else {
    f.nx = fallback_nx;
    f.ny = fallback_ny;
  }
  return f;
}

Foot foot_on_line(const FieldLine& line, const FieldPoint& p) {
  const double dx = line.end.x - line.start.x, dy = line.end.y - line.start.y;
  const double length_squared = dx * dx + dy * dy;
  double t = length_squared > 0 ? ((p.x - line.start.x) * dx + (p.y - line.start.y) * dy) / length_squared : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  const double length = std::sqrt(length_squared);
  const double nx = length > 0 ? -dy / length : 0.0, ny = length > 0 ? dx / length : 1.0;
  return make_foot(p, {line.start.x + t * dx, line.start.y + t * dy}, nx, ny);
}

Foot foot_on_arc(const FieldArc& arc, const FieldPoint& p) {
  const double dx = p.x - arc.centre.x, dy = p.y - arc.centre.y;
  const double span = arc.end_angle - arc.start_angle;
  const double r = std::hypot(dx, dy);
  if (r > 0) {
    bool within = span >= kTwoPi - 1e-12;
    if (!within && span <= kTwoPi / 2) {
      // Up to half a turn the span test needs no angle: the point lies counter-clockwise of the
      // start direction and clockwise of the end direction.
      const double sx = std::cos(arc.start_angle), sy = std::sin(arc.start_angle);
      const double ex = std::cos(arc.end_angle), ey = std::sin(arc.end_angle);
      within = sx * dy - sy * dx >= 0 && dx * ey - dy * ex >= 0;
    } else if (!within) {
      // The point's angle measured from the arc's start, in [0, 2 pi).
      double a = std::atan2(dy, dx) - arc.start_angle;
      a -= kTwoPi * std::floor(a / kTwoPi);
      within = a <= span;
    }
    if (within) {
      return make_foot(p, {arc.centre.x + arc.radius * dx / r, arc.centre.y + arc.radius * dy / r}, dx / r, dy / r);
    }
  }
  const FieldPoint first{arc.centre.x + arc.radius * std::cos(arc.start_angle),
                         arc.centre.y + arc.radius * std::sin(arc.start_angle)};
  const FieldPoint last{arc.centre.x + arc.radius * std::cos(arc.end_angle),
                        arc.centre.y + arc.radius * std::sin(arc.end_angle)};
  const Foot a = make_foot(p, first, std::cos(arc.start_angle), std::sin(arc.start_angle));
  const Foot b = make_foot(p, last, std::cos(arc.end_angle), std::sin(arc.end_angle));
  return a.distance_squared <= b.distance_squared ? a : b;
}

// The squared distance from a point to an axis-aligned box: a lower bound for any primitive
// inside it, so most primitives are skipped without computing their foot.
struct Box {
  double min_x, min_y, max_x, max_y;
  double distance_squared(const FieldPoint& p) const {
    const double dx = std::max({min_x - p.x, 0.0, p.x - max_x});
    const double dy = std::max({min_y - p.y, 0.0, p.y - max_y});
    return dx * dx + dy * dy;
  }
};

Box line_box(const FieldLine& l) {
  return {std::min(l.start.x, l.end.x), std::min(l.start.y, l.end.y), std::max(l.start.x, l.end.x),
          std::max(l.start.y, l.end.y)};
}

Box arc_box(const FieldArc& a) {
  return {a.centre.x - a.radius, a.centre.y - a.radius, a.centre.x + a.radius, a.centre.y + a.radius};
}

Foot nearest_foot(const FieldModel& field, const FieldPoint& point) {
  Foot best;
  best.distance_squared = std::numeric_limits<double>::infinity();
  best.point = {best.distance_squared, best.distance_squared};
  for (const FieldLine& line : field.lines) {
    const Foot f = foot_on_line(line, point);
    if (f.distance_squared < best.distance_squared) best = f;
  }
  for (const FieldArc& arc : field.arcs) {
    const Foot f = foot_on_arc(arc, point);
    if (f.distance_squared < best.distance_squared) best = f;
  }
  return best;
}

}  // namespace

FieldPoint nearest_line_point(const FieldModel& field, const FieldPoint& point) {
  return nearest_foot(field, point).point;
}

double distance_to_lines(const FieldModel& field, const FieldPoint& point) {
  return std::sqrt(nearest_foot(field, point).distance_squared);
}

void validate(const DistanceMapParams& params) {
  if (!(params.resolution >= 0.005 && params.resolution <= 0.5)) {
    throw std::invalid_argument("distance_map.resolution must be in 0.005..0.5 m, got " +
                                std::to_string(params.resolution));
  }
  if (!(params.margin >= 0 && params.margin <= 10)) {
    throw std::invalid_argument("distance_map.margin must be in 0..10 m, got " + std::to_string(params.margin));
  }
}

FieldDistanceMap::FieldDistanceMap(const FieldModel& field, const DistanceMapParams& params)
    : field_(field), params_(params) {
  validate(params);
  if (field.lines.empty() && field.arcs.empty()) throw std::invalid_argument("distance map: the field has no lines");
  if (!(field.carpet_half_length > 0 && field.carpet_half_width > 0 && field.carpet_half_length < 100 &&
        field.carpet_half_width < 100)) {
    throw std::invalid_argument("distance map: the field's carpet must be 0..200 m on each side");
  }
  const double half_x = field.carpet_half_length + params.margin;
  const double half_y = field.carpet_half_width + params.margin;
  columns_ = static_cast<int>(std::ceil(2 * half_x / params.resolution)) + 1;
  rows_ = static_cast<int>(std::ceil(2 * half_y / params.resolution)) + 1;
  min_x_ = -0.5 * (columns_ - 1) * params.resolution;
  min_y_ = -0.5 * (rows_ - 1) * params.resolution;
  inverse_resolution_ = 1.0 / params.resolution;
  nodes_.resize(static_cast<std::size_t>(columns_) * rows_);
  std::vector<Box> line_boxes, arc_boxes;
  for (const FieldLine& line : field.lines) line_boxes.push_back(line_box(line));
  for (const FieldArc& arc : field.arcs) arc_boxes.push_back(arc_box(arc));
  for (int row = 0; row < rows_; ++row) {
    const double y = min_y_ + row * params.resolution;
    for (int column = 0; column < columns_; ++column) {
      const double x = min_x_ + column * params.resolution;
      // nearest_foot with the box bound; the same result (tested against it).
      Foot f;
      f.distance_squared = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < field.lines.size(); ++i) {
        if (line_boxes[i].distance_squared({x, y}) >= f.distance_squared) continue;
        const Foot g = foot_on_line(field.lines[i], {x, y});
        if (g.distance_squared < f.distance_squared) f = g;
      }
      for (std::size_t i = 0; i < field.arcs.size(); ++i) {
        if (arc_boxes[i].distance_squared({x, y}) >= f.distance_squared) continue;
        const Foot g = foot_on_arc(field.arcs[i], {x, y});
        if (g.distance_squared < f.distance_squared) f = g;
      }
      nodes_[static_cast<std::size_t>(row) * columns_ + column] = {
          static_cast<float>(f.nx), static_cast<float>(f.ny), static_cast<float>(f.nx * f.point.x + f.ny * f.point.y)};
    }
  }
}

LineOffset FieldDistanceMap::offset(double x, double y) const {
  // The cell's corners, clamped to the grid; what lies beyond is added as plain displacement.
  const double gx = (x - min_x_) * inverse_resolution_;
  const double gy = (y - min_y_) * inverse_resolution_;
  // NaN (a non-finite point or pose) takes the first node instead of reaching the int conversion
  // below (undefined behaviour); the NaN then stays in the offset, as the displacement.
  const double cx = gx > 0 ? std::min(gx, columns_ - 1.000001) : 0.0;
  const double cy = gy > 0 ? std::min(gy, rows_ - 1.000001) : 0.0;
  const int column = static_cast<int>(cx), row = static_cast<int>(cy);
  const double px = min_x_ + cx * params_.resolution, py = min_y_ + cy * params_.resolution;
  const Node* corner = &nodes_[static_cast<std::size_t>(row) * columns_ + column];
  const Node* corners[4] = {corner, corner + 1, corner + columns_, corner + columns_ + 1};
  const Node* best = corners[0];
  double best_distance = corners[0]->nx * px + corners[0]->ny * py - corners[0]->c;
  for (int k = 1; k < 4; ++k) {
    const double d = corners[k]->nx * px + corners[k]->ny * py - corners[k]->c;
    if (std::abs(d) < std::abs(best_distance)) {
      best_distance = d;
      best = corners[k];
    }
  }
  LineOffset out;
  const double nx = best->nx, ny = best->ny;
  out.x = best_distance * nx + (x - px);
  out.y = best_distance * ny + (y - py);
  const bool inside_x = gx == cx, inside_y = gy == cy;
  out.jacobian[0] = inside_x ? nx * nx : 1.0;
  out.jacobian[1] = inside_y ? nx * ny : 0.0;
  out.jacobian[2] = inside_x ? ny * nx : 0.0;
  out.jacobian[3] = inside_y ? ny * ny : 1.0;
  return out;
}

double FieldDistanceMap::distance(double x, double y) const {
  const LineOffset o = offset(x, y);
  return std::hypot(o.x, o.y);
}

}  // namespace fieldline
