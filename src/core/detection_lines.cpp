#include "fieldline/detection_lines.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#include "param_ranges.hpp"

namespace fieldline {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

void validate(const DetectionLineParams& params) {
  detail::check_param_ranges(params);
  if (params.origin == RayOrigin::pixel && (params.origin_x < 0 || params.origin_y < 0)) {
    throw std::invalid_argument("detection_lines.origin must not be negative, got " + std::to_string(params.origin_x) +
                                "," + std::to_string(params.origin_y));
  }
}

PixelPoint ray_origin(int width, int height, const DetectionLineParams& params) {
  switch (params.origin) {
    case RayOrigin::bottom_centre: return {width / 2, height - 1};
    case RayOrigin::centre: return {width / 2, height / 2};
    case RayOrigin::pixel: break;
  }
  if (params.origin_x < 0 || params.origin_x >= width || params.origin_y < 0 || params.origin_y >= height) {
    throw std::invalid_argument("detection_lines.origin " + std::to_string(params.origin_x) + "," +
                                std::to_string(params.origin_y) + " lies outside the " + std::to_string(width) + "x" +
                                std::to_string(height) + " image");
  }
  return {params.origin_x, params.origin_y};
}

PixelPoint ray_endpoint(int width, int height, PixelPoint origin, double theta) {
  const double dx = std::cos(theta);
  const double dy = -std::sin(theta);
  // Distance along the ray to each border it heads for; the ray leaves at the nearer one.
  double t = std::numeric_limits<double>::infinity();
  if (dx > 0) t = std::min(t, (width - 1 - origin.x) / dx);
  if (dx < 0) t = std::min(t, -origin.x / dx);
  if (dy > 0) t = std::min(t, (height - 1 - origin.y) / dy);
  if (dy < 0) t = std::min(t, -origin.y / dy);
  if (!std::isfinite(t)) t = 0;  // unreachable for unit directions; keeps the contract total
  // std::round rounds half away from zero, as the contract asks.
  const auto x = static_cast<int>(std::round(origin.x + t * dx));
  const auto y = static_cast<int>(std::round(origin.y + t * dy));
  return {std::clamp(x, 0, width - 1), std::clamp(y, 0, height - 1)};
}

void append_bresenham(PixelPoint from, PixelPoint to, std::vector<PixelPoint>& pixels) {
  const int dx = std::abs(to.x - from.x);
  const int dy = -std::abs(to.y - from.y);
  const int sx = from.x < to.x ? 1 : -1;
  const int sy = from.y < to.y ? 1 : -1;
  int err = dx + dy;
  int x = from.x;
  int y = from.y;
  // The loop ends at `to` after exactly max(|dx|, |dy|) + 1 pixels.
  for (;;) {
    pixels.push_back({x, y});
    if (x == to.x && y == to.y) break;
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
  }
}

void make_detection_lines(int width, int height, const DetectionLineParams& params, DetectionLines& lines) {
  validate(params);
  if (width < 1 || height < 1) {
    throw std::invalid_argument("detection lines need an image of at least 1x1 pixels");
  }
  lines.width = width;
  lines.height = height;
  lines.origin = ray_origin(width, height, params);
  lines.endpoints.clear();
  lines.ray_begin.clear();
  lines.pixels.clear();
  const bool full_circle = params.origin == RayOrigin::centre;
  const int n = params.ray_count;
  for (int i = 0; i < n; ++i) {
    const double theta = full_circle ? 2.0 * kPi * i / n : kPi * i / (n - 1);
    const PixelPoint end = ray_endpoint(width, height, lines.origin, theta);
    lines.endpoints.push_back(end);
    lines.ray_begin.push_back(static_cast<std::uint32_t>(lines.pixels.size()));
    append_bresenham(lines.origin, end, lines.pixels);
  }
  lines.ray_begin.push_back(static_cast<std::uint32_t>(lines.pixels.size()));
}

}  // namespace fieldline
