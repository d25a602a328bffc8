#include "scan_line_layout.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "../core/param_ranges.hpp"

namespace fieldline {

void validate(const ScanLineParams& params) {
  detail::check_param_ranges(params);  // the rays' count too, as scan.rays
  validate(params.radial);
}

void make_scan_lines(const ImageView& image, const ScanLineParams& params, ScanLines& lines) {
  validate(params);
  const int w = image.width, h = image.height;
  lines.width = w;
  lines.height = h;
  lines.stride = image.stride;
  lines.format = image.format;
  lines.pixels.clear();
  lines.begin.clear();
  lines.vertical.clear();
  lines.start.clear();
  lines.step.clear();
  lines.unit.clear();
  lines.column_step = params.pattern == ScanPattern::grid ? params.column_step : 1;
  const auto close_line = [&](bool vertical, PixelPoint step) {
    lines.vertical.push_back(vertical ? 1 : 0);
    lines.start.push_back(lines.pixels[lines.begin.back()]);
    lines.step.push_back(step);
    lines.begin.push_back(static_cast<std::uint32_t>(lines.pixels.size()));
  };
  lines.begin.push_back(0);
  if (params.pattern == ScanPattern::radial) {
    DetectionLines rays;
    make_detection_lines(w, h, params.radial, rays);
    for (int r = 0; r < rays.ray_count(); ++r) {
      for (std::uint32_t p = rays.ray_begin[r]; p < rays.ray_begin[r + 1]; ++p) lines.pixels.push_back(rays.pixels[p]);
      close_line(false, {0, 0});
    }
  } else {
    const int column_spacing = params.column_spacing > 0 ? params.column_spacing : std::max(4, w / 64);
    for (int x = column_spacing / 2; x < w; x += column_spacing) {
      for (int y = h - 1; y >= 0; y -= params.column_step) lines.pixels.push_back({x, y});
      close_line(true, {0, -params.column_step});
    }
    const double bottom = params.row_spacing > 0 ? params.row_spacing : std::max(4, h / 30);
    double y = h - 1 - bottom / 2;
    while (y >= 0) {
      const int row = static_cast<int>(std::lround(y));
      for (int x = 0; x < w; ++x) lines.pixels.push_back({x, row});
      close_line(false, {1, 0});
      // Spacing shrinks linearly from `bottom` at the bottom row to the fraction at the top.
      const double t = h > 1 ? y / (h - 1) : 1.0;
      y -= std::max(1.0, bottom * (params.top_row_spacing_fraction + (1 - params.top_row_spacing_fraction) * t));
    }
  }
  for (std::size_t s = 0; s < lines.vertical.size(); ++s) {
    double dx = lines.step[s].x, dy = lines.step[s].y;
    if (dx == 0 && dy == 0) {
      const PixelPoint a = lines.pixels[lines.begin[s]], e = lines.pixels[lines.begin[s + 1] - 1];
      dx = e.x - a.x, dy = e.y - a.y;
    }
    const double norm = std::sqrt(dx * dx + dy * dy);  // pixel steps: no overflow for hypot to guard
    lines.unit.push_back(norm > 0 ? SubpixelPoint{dx / norm, dy / norm} : SubpixelPoint{1.0, 0.0});
  }
  const std::ptrdiff_t bpp = bytes_per_pixel(image.format);
  lines.offsets.resize(lines.pixels.size());
  for (std::size_t p = 0; p < lines.pixels.size(); ++p) {
    lines.offsets[p] = lines.pixels[p].y * image.stride + lines.pixels[p].x * bpp;
  }
}

}  // namespace fieldline
