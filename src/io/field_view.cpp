#include "fieldline/io/field_view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "fieldline/debug_figures.hpp"

namespace fieldline::io {

namespace {

constexpr double kPi = 3.14159265358979323846;

constexpr Rgb kMarginColour{70, 70, 70};
constexpr Rgb kCarpetColour{20, 110, 40};
constexpr Rgb kLineColour{255, 255, 255};
constexpr Rgb kEstimateColour{30, 90, 255};
constexpr Rgb kUncertaintyColour{140, 190, 255};
constexpr Rgb kTruthColour{0, 255, 0};
constexpr Rgb kObservationColour{255, 0, 0};
constexpr Rgb kHypothesisColour{255, 140, 0};
constexpr Rgb kKidnapColour{255, 0, 0};

constexpr double kRobotRadius = 0.15;    // metres: a robot marker's size at the scale...
constexpr double kMinMarkerRadius = 4;   // ...but never smaller than this many pixels
constexpr double kMaxMarkerRadius = 64;  // ...nor larger (a close-up stays readable)
constexpr int kEllipseSteps = 256;       // polygon corners of the covariance ellipse
constexpr int kWedgeSteps = 64;          // corners of the heading wedge's arc
constexpr int kMinArcSteps = 8;
constexpr int kMaxArcSteps = 720;
constexpr double kArcStepPixels = 3;  // arc chords this long look round at any scale
// Beyond this a pixel coordinate is not worth reporting and might not fit an int.
constexpr double kMaxReportedPixel = 1e9;

std::string describe(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

// A point in view pixels (u right, v down), before rounding: drawing stays in floating point until
// a primitive is clipped to the image, so a far-away point never reaches an int conversion.
struct ViewPoint {
  double u = 0;
  double v = 0;
};

bool is_finite(ViewPoint p) { return std::isfinite(p.u) && std::isfinite(p.v); }
bool is_finite(const RobotPose& pose) {
  return std::isfinite(pose.x) && std::isfinite(pose.y) && std::isfinite(pose.theta);
}
bool is_finite(const FieldPoint& p) { return std::isfinite(p.x) && std::isfinite(p.y); }

struct View {
  int width = 0;
  int height = 0;
  double centre_u = 0;  // the field's origin, a pixel centre
  double centre_v = 0;
  double scale = 0;  // pixels per metre

  ViewPoint at(FieldPoint p) const { return {centre_u + p.x * scale, centre_v - p.y * scale}; }
  // A direction in the field (counter-clockwise angle from +x) as a view offset of `length` pixels.
  ViewPoint offset(ViewPoint from, double angle, double length) const {
    return {from.u + length * std::cos(angle), from.v - length * std::sin(angle)};
  }
};

void require_field_option(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

View make_view(const FieldModel& field, const FieldViewOptions& options) {
  const double scale = options.pixels_per_metre;
  require_field_option(std::isfinite(scale) && scale > 0,
                       "FieldViewOptions::pixels_per_metre must be finite and positive, got " + describe(scale));
  require_field_option(std::isfinite(options.margin) && options.margin >= 0,
                       "FieldViewOptions::margin must be finite and >= 0 metres, got " + describe(options.margin));
  require_field_option(
      std::isfinite(field.carpet_half_length) && field.carpet_half_length > 0,
      "FieldModel::carpet_half_length must be finite and positive, got " + describe(field.carpet_half_length));
  require_field_option(
      std::isfinite(field.carpet_half_width) && field.carpet_half_width > 0,
      "FieldModel::carpet_half_width must be finite and positive, got " + describe(field.carpet_half_width));
  require_field_option(std::isfinite(field.line_width) && field.line_width >= 0,
                       "FieldModel::line_width must be finite and >= 0, got " + describe(field.line_width));
  // Odd sides (2 * half + 1) put the field's centre exactly on the centre pixel.
  const double half_u = std::round((field.carpet_half_length + options.margin) * scale);
  const double half_v = std::round((field.carpet_half_width + options.margin) * scale);
  const double side_u = 2 * half_u + 1, side_v = 2 * half_v + 1;
  require_field_option(side_u <= kMaxFieldViewSide && side_v <= kMaxFieldViewSide,
                       "FieldViewOptions::pixels_per_metre = " + describe(scale) + " makes a " + describe(side_u) +
                           " x " + describe(side_v) + " px field view, over the " + std::to_string(kMaxFieldViewSide) +
                           " px cap");
  View view;
  view.width = static_cast<int>(side_u);
  view.height = static_cast<int>(side_v);
  view.centre_u = half_u;
  view.centre_v = half_v;
  view.scale = scale;
  return view;
}

// ---- Rasterising in view coordinates, clipped to the image. -----------------------------------

struct PixelRange {
  int first = 0;
  int last = -1;  // empty when last < first
};

// The pixels whose centres lie in [low, high], within 0..size-1. Clamping happens in floating
// point, so the int conversion always sees a value inside the image.
PixelRange pixel_range(double low, double high, int size) {
  if (!(low <= high)) return {};  // also NaN
  const double first = std::max(0.0, std::ceil(low));
  const double last = std::min(size - 1.0, std::floor(high));
  if (!(first <= last)) return {};
  return {static_cast<int>(first), static_cast<int>(last)};
}

// Every pixel whose centre is within `radius` of the segment a-b (a disc when a == b): lines with
// a width and round ends, so that lines meeting at a corner join without a notch.
void fill_capsule(Image& canvas, ViewPoint a, ViewPoint b, double radius, Rgb colour) {
  if (!is_finite(a) || !is_finite(b) || !std::isfinite(radius) || radius < 0) return;
  const PixelRange rows = pixel_range(std::min(a.v, b.v) - radius, std::max(a.v, b.v) + radius, canvas.height());
  const PixelRange columns = pixel_range(std::min(a.u, b.u) - radius, std::max(a.u, b.u) + radius, canvas.width());
  const double du = b.u - a.u, dv = b.v - a.v;
  const double length_squared = du * du + dv * dv;
  const double radius_squared = radius * radius;
  for (int y = rows.first; y <= rows.last; ++y) {
    for (int x = columns.first; x <= columns.last; ++x) {
      double t = length_squared > 0 ? ((x - a.u) * du + (y - a.v) * dv) / length_squared : 0.0;
      t = std::clamp(t, 0.0, 1.0);
      const double eu = x - (a.u + t * du), ev = y - (a.v + t * dv);
      if (eu * eu + ev * ev <= radius_squared) draw_pixel(canvas, x, y, colour);
    }
  }
}

void fill_disc(Image& canvas, ViewPoint centre, double radius, Rgb colour) {
  fill_capsule(canvas, centre, centre, radius, colour);
}

void fill_ring(Image& canvas, ViewPoint centre, double inner, double outer, Rgb colour) {
  if (!is_finite(centre)) return;
  const PixelRange rows = pixel_range(centre.v - outer, centre.v + outer, canvas.height());
  const PixelRange columns = pixel_range(centre.u - outer, centre.u + outer, canvas.width());
  for (int y = rows.first; y <= rows.last; ++y) {
    for (int x = columns.first; x <= columns.last; ++x) {
      const double d2 = (x - centre.u) * (x - centre.u) + (y - centre.v) * (y - centre.v);
      if (d2 >= inner * inner && d2 <= outer * outer) draw_pixel(canvas, x, y, colour);
    }
  }
}

// A one-pixel line. Clipped (Liang-Barsky) to one pixel beyond the image in floating point first:
// draw_line clamps far coordinates, which would bend a line that starts far outside the image.
void draw_segment(Image& canvas, ViewPoint a, ViewPoint b, Rgb colour) {
  if (!is_finite(a) || !is_finite(b)) return;
  const double du = b.u - a.u, dv = b.v - a.v;
  if (!std::isfinite(du) || !std::isfinite(dv)) return;
  double t0 = 0, t1 = 1;
  // Keeps the part of the segment where p * t <= q.
  const auto clip = [&](double p, double q) {
    if (p == 0) return q >= 0;
    const double t = q / p;
    if (p < 0) {
      if (t > t1) return false;
      t0 = std::max(t0, t);
    } else {
      if (t < t0) return false;
      t1 = std::min(t1, t);
    }
    return true;
  };
  const double low = -1, right = canvas.width(), bottom = canvas.height();
  if (!clip(-du, a.u - low) || !clip(du, right - a.u) || !clip(-dv, a.v - low) || !clip(dv, bottom - a.v)) return;
  const auto pixel = [](double u, double v) {
    return PixelPoint{static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v))};
  };
  draw_line(canvas, pixel(a.u + t0 * du, a.v + t0 * dv), pixel(a.u + t1 * du, a.v + t1 * dv), colour);
}

// ---- The field. ---------------------------------------------------------------------------------

// Rows written directly: the background is most of the image's pixels, up to 4096 x 4096 of them.
void fill_rectangle(Image& canvas, PixelRange rows, PixelRange columns, Rgb colour) {
  for (int y = rows.first; y <= rows.last; ++y) {
    std::uint8_t* p = canvas.row(y) + 3 * columns.first;
    for (int x = columns.first; x <= columns.last; ++x, p += 3) {
      p[0] = colour.red;
      p[1] = colour.green;
      p[2] = colour.blue;
    }
  }
}

Image draw_field(const FieldModel& field, const View& view) {
  Image canvas(view.width, view.height, PixelFormat::rgb8);
  fill_rectangle(canvas, {0, canvas.height() - 1}, {0, canvas.width() - 1}, kMarginColour);
  const ViewPoint carpet_corner_low = view.at({-field.carpet_half_length, field.carpet_half_width});
  const ViewPoint carpet_corner_high = view.at({field.carpet_half_length, -field.carpet_half_width});
  fill_rectangle(canvas, pixel_range(carpet_corner_low.v, carpet_corner_high.v, canvas.height()),
                 pixel_range(carpet_corner_low.u, carpet_corner_high.u, canvas.width()), kCarpetColour);

  // At least one pixel wide, so that thin lines at a small scale stay visible.
  const double half_line = std::max(0.5, field.line_width * view.scale / 2);
  for (const FieldLine& line : field.lines) {
    if (!is_finite(line.start) || !is_finite(line.end)) continue;
    fill_capsule(canvas, view.at(line.start), view.at(line.end), half_line, kLineColour);
  }
  for (const FieldArc& arc : field.arcs) {
    if (!is_finite(arc.centre) || !std::isfinite(arc.radius) || arc.radius <= 0) continue;
    if (!std::isfinite(arc.start_angle) || !std::isfinite(arc.end_angle) || !(arc.end_angle > arc.start_angle))
      continue;
    const double span = std::min(arc.end_angle - arc.start_angle, 2 * kPi);
    const double arc_pixels = span * arc.radius * view.scale;
    const int steps = static_cast<int>(
        std::clamp(std::ceil(arc_pixels / kArcStepPixels), double{kMinArcSteps}, double{kMaxArcSteps}));
    const ViewPoint centre = view.at(arc.centre);
    const double radius = arc.radius * view.scale;
    ViewPoint previous = view.offset(centre, arc.start_angle, radius);
    for (int i = 1; i <= steps; ++i) {
      const ViewPoint next = view.offset(centre, arc.start_angle + span * i / steps, radius);
      fill_capsule(canvas, previous, next, half_line, kLineColour);
      previous = next;
    }
  }
  for (const FieldSpot& spot : field.spots) {
    if (!is_finite(spot.centre) || !std::isfinite(spot.radius)) continue;
    fill_disc(canvas, view.at(spot.centre), std::max(0.5, spot.radius * view.scale), kLineColour);
  }
  return canvas;
}

// ---- The frame's content. -------------------------------------------------------------------------

double marker_radius(const View& view) {
  return std::clamp(kRobotRadius * view.scale, kMinMarkerRadius, kMaxMarkerRadius);
}

// A robot seen from above: its outline and a heading line from its centre out past the outline.
void draw_robot_marker(Image& canvas, const View& view, const RobotPose& pose, Rgb colour) {
  if (!is_finite(pose)) return;
  const double radius = marker_radius(view);
  const ViewPoint centre = view.at({pose.x, pose.y});
  fill_ring(canvas, centre, radius - 1.5, radius, colour);
  fill_capsule(canvas, centre, view.offset(centre, pose.theta, 1.8 * radius), 1.0, colour);
}

struct Ellipse {
  double major = 0;  // semi-axes
  double minor = 0;
  double angle = 0;  // of the major axis, counter-clockwise from +x
};

// The 2-sigma ellipse of the (x, y) block, by the closed-form eigen-decomposition of a symmetric
// 2x2 matrix. Off-diagonal terms are averaged (a covariance that is slightly asymmetric from
// rounding), negative eigenvalues (not quite positive semi-definite) count as zero.
std::optional<Ellipse> two_sigma_ellipse(const Matrix3& covariance) {
  const double xx = covariance[0][0], yy = covariance[1][1];
  const double xy = 0.5 * covariance[0][1] + 0.5 * covariance[1][0];
  if (!std::isfinite(xx) || !std::isfinite(yy) || !std::isfinite(xy)) return std::nullopt;
  const double mean = 0.5 * xx + 0.5 * yy;
  const double spread = std::hypot(0.5 * xx - 0.5 * yy, xy);
  const double larger = std::max(0.0, mean + spread), smaller = std::max(0.0, mean - spread);
  if (!std::isfinite(larger)) return std::nullopt;
  return Ellipse{2 * std::sqrt(larger), 2 * std::sqrt(smaller), 0.5 * std::atan2(2 * xy, xx - yy)};
}

void draw_uncertainty(Image& canvas, const View& view, const RobotPose& estimate, const Matrix3& covariance) {
  const ViewPoint centre = view.at({estimate.x, estimate.y});
  if (!is_finite(centre)) return;
  if (const std::optional<Ellipse> ellipse = two_sigma_ellipse(covariance)) {
    // Every image point is within `reach` of the centre. Capping a semi-axis at 2 * reach moves the
    // curve inside the image by at most 13 % of the other semi-axis (sqrt(1 - 1/4) = 0.87) and keeps
    // the polygon's coordinates and chords moderate however large the covariance.
    const double reach =
        std::hypot(std::max(centre.u, canvas.width() - centre.u), std::max(centre.v, canvas.height() - centre.v));
    const double cap = 2 * reach;
    const double major = std::min(ellipse->major * view.scale, cap);
    const double minor = std::min(ellipse->minor * view.scale, cap);
    const double c = std::cos(ellipse->angle), s = std::sin(ellipse->angle);
    const auto corner = [&](int i) {
      const double t = 2 * kPi * i / kEllipseSteps;
      const double along = major * std::cos(t), across = minor * std::sin(t);
      return ViewPoint{centre.u + along * c - across * s, centre.v - (along * s + across * c)};
    };
    for (int i = 0; i < kEllipseSteps; ++i) draw_segment(canvas, corner(i), corner(i + 1), kUncertaintyColour);
  }
  const double heading_variance = covariance[2][2];
  if (std::isfinite(heading_variance) && heading_variance >= 0) {
    // Beyond +-pi the wedge would wrap onto itself: all headings are possible.
    const double half_angle = std::min(2 * std::sqrt(heading_variance), kPi);
    const double radius = 3 * marker_radius(view);
    const double first = estimate.theta - half_angle;
    ViewPoint previous = view.offset(centre, first, radius);
    draw_segment(canvas, centre, previous, kUncertaintyColour);
    for (int i = 1; i <= kWedgeSteps; ++i) {
      const ViewPoint next = view.offset(centre, first + 2 * half_angle * i / kWedgeSteps, radius);
      draw_segment(canvas, previous, next, kUncertaintyColour);
      previous = next;
    }
    draw_segment(canvas, centre, previous, kUncertaintyColour);
  }
}

void draw_hypotheses(Image& canvas, const View& view, const std::vector<FieldViewHypothesis>& hypotheses) {
  double heaviest = 0;
  for (const FieldViewHypothesis& h : hypotheses)
    if (std::isfinite(h.weight)) heaviest = std::max(heaviest, h.weight);
  for (const FieldViewHypothesis& h : hypotheses) {
    if (!is_finite(h.pose)) continue;
    const double relative = heaviest > 0 && std::isfinite(h.weight) ? std::clamp(h.weight / heaviest, 0.0, 1.0) : 0.0;
    const double brightness = 0.35 + 0.65 * relative;  // the lightest stay visible on the carpet
    const auto dim = [brightness](std::uint8_t channel) {
      return static_cast<std::uint8_t>(std::lround(channel * brightness));
    };
    const Rgb colour{dim(kHypothesisColour.red), dim(kHypothesisColour.green), dim(kHypothesisColour.blue)};
    const double radius = 1.5 + 3 * relative;
    const ViewPoint centre = view.at({h.pose.x, h.pose.y});
    fill_disc(canvas, centre, radius, colour);
    fill_capsule(canvas, centre, view.offset(centre, h.pose.theta, 2.2 * radius), 0.5, colour);
  }
}

void draw_cross(Image& canvas, ViewPoint centre, double half_size, Rgb colour) {
  fill_capsule(canvas, {centre.u - half_size, centre.v - half_size}, {centre.u + half_size, centre.v + half_size}, 1.0,
               colour);
  fill_capsule(canvas, {centre.u - half_size, centre.v + half_size}, {centre.u + half_size, centre.v - half_size}, 1.0,
               colour);
}

const FieldModel& required_field(const FieldModel* field, const char* owner) {
  if (field == nullptr) throw std::invalid_argument(std::string(owner) + "::field is null");
  return *field;
}

}  // namespace

PixelPoint field_to_view_pixel(const FieldModel& field, const FieldViewOptions& options, const FieldPoint& p) {
  const View view = make_view(field, options);
  if (!is_finite(p)) {
    throw std::invalid_argument("field_to_view_pixel: the point (" + describe(p.x) + ", " + describe(p.y) +
                                ") is not finite");
  }
  const ViewPoint at = view.at(p);
  if (!(std::abs(at.u) <= kMaxReportedPixel && std::abs(at.v) <= kMaxReportedPixel)) {
    throw std::invalid_argument("field_to_view_pixel: the point (" + describe(p.x) + ", " + describe(p.y) +
                                ") is too far from the field for a pixel coordinate");
  }
  return {static_cast<int>(std::lround(at.u)), static_cast<int>(std::lround(at.v))};
}

Image draw_field_view(const FieldViewFrame& frame, const FieldViewOptions& options) {
  const FieldModel& field = required_field(frame.field, "FieldViewFrame");
  const View view = make_view(field, options);
  Image canvas = draw_field(field, view);
  // Back to front: the hypotheses are context, the estimate and what it explains go on top.
  draw_hypotheses(canvas, view, frame.hypotheses);
  if (frame.truth) draw_robot_marker(canvas, view, *frame.truth, kTruthColour);
  if (frame.estimate && is_finite(*frame.estimate)) {
    if (frame.covariance) draw_uncertainty(canvas, view, *frame.estimate, *frame.covariance);
    draw_robot_marker(canvas, view, *frame.estimate, kEstimateColour);
    for (const FieldPoint& observation : frame.observations) {
      if (!is_finite(observation)) continue;
      fill_disc(canvas, view.at(robot_to_field(*frame.estimate, observation)), 1.5, kObservationColour);
    }
  }
  return canvas;
}

Image draw_trajectory_plot(const TrajectoryPlot& plot, const FieldViewOptions& options) {
  const FieldModel& field = required_field(plot.field, "TrajectoryPlot");
  const View view = make_view(field, options);
  std::vector<bool> kidnapped(plot.truth.size(), false);
  for (const int frame : plot.kidnap_frames) {
    if (frame < 0 || static_cast<std::size_t>(frame) >= plot.truth.size()) {
      throw std::invalid_argument("TrajectoryPlot::kidnap_frames: frame " + std::to_string(frame) + " is outside the " +
                                  std::to_string(plot.truth.size()) + " true poses");
    }
    kidnapped[static_cast<std::size_t>(frame)] = true;
  }
  Image canvas = draw_field(field, view);
  const auto at = [&view](const RobotPose& pose) { return view.at({pose.x, pose.y}); };
  for (std::size_t i = 1; i < plot.truth.size(); ++i) {
    // The robot was carried, not driven, into a kidnap frame's pose.
    if (kidnapped[i] || !is_finite(plot.truth[i - 1]) || !is_finite(plot.truth[i])) continue;
    draw_segment(canvas, at(plot.truth[i - 1]), at(plot.truth[i]), kTruthColour);
  }
  for (std::size_t i = 1; i < plot.estimate.size(); ++i) {
    const std::optional<RobotPose>& from = plot.estimate[i - 1];
    const std::optional<RobotPose>& to = plot.estimate[i];
    if (!from || !to || !is_finite(*from) || !is_finite(*to)) continue;
    draw_segment(canvas, at(*from), at(*to), kEstimateColour);
  }
  for (const int frame : plot.kidnap_frames) {
    const RobotPose& pose = plot.truth[static_cast<std::size_t>(frame)];
    if (is_finite(pose)) draw_cross(canvas, at(pose), marker_radius(view), kKidnapColour);
  }
  return canvas;
}

}  // namespace fieldline::io
