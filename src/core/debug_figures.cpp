#include "fieldline/debug_figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>

namespace fieldline {

void draw_pixel(Image& canvas, int x, int y, Rgb colour) {
  if (x < 0 || y < 0 || x >= canvas.width() || y >= canvas.height()) return;
  std::uint8_t* p = canvas.row(y) + 3 * x;
  p[0] = colour.red;
  p[1] = colour.green;
  p[2] = colour.blue;
}

void draw_line(Image& canvas, PixelPoint from, PixelPoint to, Rgb colour) {
  // Long lines from user data: clamp the span so that a wild coordinate cannot make this loop long.
  const auto clamp = [](int v) { return std::clamp(v, -2 * kMaxImageSide, 2 * kMaxImageSide); };
  std::vector<PixelPoint> pixels;
  append_bresenham({clamp(from.x), clamp(from.y)}, {clamp(to.x), clamp(to.y)}, pixels);
  for (const PixelPoint& p : pixels) draw_pixel(canvas, p.x, p.y, colour);
}

void draw_dot(Image& canvas, PixelPoint at, int radius, Rgb colour) {
  for (int dy = -radius; dy <= radius; ++dy)
    for (int dx = -radius; dx <= radius; ++dx) draw_pixel(canvas, at.x + dx, at.y + dy, colour);
}

Image to_rgb_canvas(const ImageView& image) {
  validate_image(image);
  Image canvas(image.width, image.height, PixelFormat::rgb8);
  for (int y = 0; y < image.height; ++y) {
    const std::uint8_t* in = image.row(y);
    std::uint8_t* out = canvas.row(y);
    for (int x = 0; x < image.width; ++x, out += 3) {
      switch (image.format) {
        case PixelFormat::grey8: out[0] = out[1] = out[2] = in[x]; break;
        case PixelFormat::rgb8: out[0] = in[3 * x], out[1] = in[3 * x + 1], out[2] = in[3 * x + 2]; break;
        case PixelFormat::bgr8: out[0] = in[3 * x + 2], out[1] = in[3 * x + 1], out[2] = in[3 * x]; break;
        case PixelFormat::rgba8: out[0] = in[4 * x], out[1] = in[4 * x + 1], out[2] = in[4 * x + 2]; break;
        case PixelFormat::bgra8: out[0] = in[4 * x + 2], out[1] = in[4 * x + 1], out[2] = in[4 * x]; break;
        case PixelFormat::yuyv8: {
          const std::uint8_t* pair = in + 4 * (x / 2);  // Y0 U Y1 V
          yuv_to_rgb(in[2 * x], pair[1], pair[3], out[0], out[1], out[2]);
          break;
        }
        case PixelFormat::uyvy8: {
          const std::uint8_t* pair = in + 4 * (x / 2);  // U Y0 V Y1
          yuv_to_rgb(in[2 * x + 1], pair[0], pair[2], out[0], out[1], out[2]);
          break;
        }
      }
    }
  }
  return canvas;
}

Rgb heat_colour(double value) {
  const double v = std::clamp(value, 0.0, 1.0) * 4.0;
  const auto byte = [](double f) { return static_cast<std::uint8_t>(std::clamp(f, 0.0, 1.0) * 255.0 + 0.5); };
  if (v < 1) return {0, byte(v), 255};
  if (v < 2) return {0, 255, byte(2 - v)};
  if (v < 3) return {byte(v - 2), 255, 0};
  return {255, byte(4 - v), 0};
}

namespace {
constexpr Rgb kRay{0, 200, 255};
constexpr Rgb kTransition{255, 40, 40};
constexpr Rgb kGrid{255, 255, 0};
constexpr Rgb kKept{255, 0, 255};
}  // namespace

Image draw_detection_lines_figure(const ImageView& image, const PaperResult& result) {
  Image canvas = to_rgb_canvas(image);
  for (const PixelPoint& end : result.ray_endpoints) draw_line(canvas, result.origin, end, kRay);
  return canvas;
}

Image draw_transitions_figure(const ImageView& image, const PaperResult& result) {
  Image canvas = to_rgb_canvas(image);
  for (const ScanPoint& p : result.transitions) draw_dot(canvas, {p.x, p.y}, 1, kTransition);
  return canvas;
}

Image draw_selection_grid_figure(const ImageView& image, const PaperResult& result, int cell_size) {
  Image canvas = to_rgb_canvas(image);
  if (cell_size >= 1) {
    for (int x = 0; x < image.width; x += cell_size) draw_line(canvas, {x, 0}, {x, image.height - 1}, kGrid);
    for (int y = 0; y < image.height; y += cell_size) draw_line(canvas, {0, y}, {image.width - 1, y}, kGrid);
  }
  for (const ScanPoint& p : result.points) draw_dot(canvas, {p.x, p.y}, 2, kKept);
  return canvas;
}

Image draw_segments_figure(const ImageView& image, const PaperResult& result) {
  Image canvas = to_rgb_canvas(image);
  int highest = 1;
  for (const Segment& s : result.segments) highest = std::max(highest, s.count);
  // Ranked highest first: draw in reverse so the strongest end up on top.
  for (auto it = result.segments.rbegin(); it != result.segments.rend(); ++it) {
    const double value = highest > 1 ? (it->count - 1.0) / (highest - 1.0) : 1.0;
    draw_line(canvas, it->start, it->end, heat_colour(value));
    draw_dot(canvas, it->start, 1, heat_colour(value));
    draw_dot(canvas, it->end, 1, heat_colour(value));
  }
  return canvas;
}

Rgb reject_colour(RejectReason reason) {
  switch (reason) {
    case RejectReason::above_field_boundary: return {60, 60, 255};
    case RejectReason::too_wide: return {255, 140, 0};
    case RejectReason::low_contrast: return {90, 90, 90};
    case RejectReason::not_white: return {255, 0, 255};
    case RejectReason::sides_not_green: return {0, 230, 230};
    case RejectReason::not_on_a_line: return {170, 170, 170};
    case RejectReason::light_band: return {255, 230, 120};
  }
  return {0, 0, 0};
}

namespace {
void draw_boundary(Image& canvas, const RobustResult& result) {
  const auto pixel = [](const SubpixelPoint& p) {
    return PixelPoint{static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
  };
  for (std::size_t i = 1; i < result.field_boundary.size(); ++i) {
    draw_line(canvas, pixel(result.field_boundary[i - 1]), pixel(result.field_boundary[i]), Rgb{0, 0, 255});
  }
}
}  // namespace

Image draw_robust_candidates_figure(const ImageView& image, const RobustResult& result) {
  Image canvas = to_rgb_canvas(image);
  draw_boundary(canvas, result);
  for (const RejectedCandidate& r : result.rejected) {
    draw_dot(canvas, {static_cast<int>(std::lround(r.at.x)), static_cast<int>(std::lround(r.at.y))}, 1,
             reject_colour(r.reason));
  }
  for (const LineCandidate& c : result.candidates) {
    draw_dot(canvas, {static_cast<int>(std::lround(c.at.x)), static_cast<int>(std::lround(c.at.y))}, 1,
             Rgb{255, 255, 0});
  }
  return canvas;
}

Image draw_robust_segments_figure(const ImageView& image, const RobustResult& result) {
  Image canvas = to_rgb_canvas(image);
  draw_boundary(canvas, result);
  for (auto it = result.segments.rbegin(); it != result.segments.rend(); ++it) {
    const PixelPoint a{static_cast<int>(std::lround(it->start.x)), static_cast<int>(std::lround(it->start.y))};
    const PixelPoint b{static_cast<int>(std::lround(it->end.x)), static_cast<int>(std::lround(it->end.y))};
    const Rgb colour = heat_colour(it->confidence);
    // Three pixels wide, so that thin lines stay visible in the figure.
    for (int offset = -1; offset <= 1; ++offset) {
      const bool steep = std::abs(b.y - a.y) > std::abs(b.x - a.x);
      const PixelPoint shift = steep ? PixelPoint{offset, 0} : PixelPoint{0, offset};
      draw_line(canvas, {a.x + shift.x, a.y + shift.y}, {b.x + shift.x, b.y + shift.y}, colour);
    }
    draw_dot(canvas, a, 2, colour);
    draw_dot(canvas, b, 2, colour);
  }
  return canvas;
}

Image draw_robust_features_figure(const ImageView& image, const RobustResult& result) {
  Image canvas = to_rgb_canvas(image);
  draw_boundary(canvas, result);
  const auto pixel = [](const SubpixelPoint& p) {
    return PixelPoint{static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
  };
  for (const RobustSegment& s : result.segments) {
    draw_line(canvas, pixel(s.start), pixel(s.end), s.circle >= 0 ? Rgb{255, 0, 255} : Rgb{150, 150, 150});
  }
  constexpr int kSteps = 360;  // per ellipse, as a polyline; long enough for a whole-image ellipse
  constexpr double kTwoPi = 6.28318530717958647692;
  for (const FieldEllipse& e : result.features.ellipses) {
    for (int k = 0; k < kSteps; ++k) {
      const double t0 = kTwoPi * k / kSteps, t1 = kTwoPi * (k + 1) / kSteps;
      const int bin = k * FieldEllipse::kArcBins / kSteps;
      const bool covered = (e.arc_bins >> bin) & 1u;
      draw_line(canvas, pixel(e.point_at(t0)), pixel(e.point_at(t1)), covered ? Rgb{0, 255, 255} : Rgb{0, 110, 110});
    }
    draw_dot(canvas, pixel(e.centre), 2, Rgb{0, 255, 255});
  }
  for (const FieldIntersection& x : result.features.intersections) {
    const Rgb colour = x.type == IntersectionType::l_corner     ? Rgb{255, 40, 40}
                       : x.type == IntersectionType::t_junction ? Rgb{255, 230, 0}
                                                                : Rgb{40, 90, 255};
    draw_dot(canvas, pixel(x.at), 4, Rgb{0, 0, 0});
    draw_dot(canvas, pixel(x.at), 3, colour);
  }
  return canvas;
}

}  // namespace fieldline
