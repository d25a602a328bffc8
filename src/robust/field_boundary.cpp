// Robust mode: the field boundary (the paper's "game field limits") from the vertical scan lines.

#include <algorithm>
#include <array>
#include <cmath>

#include "robust_stages.hpp"

namespace fieldline::robust {

int column_boundary(const PixelColour* colours, int count, int run_limit) {
  int top_green = -1, run = 0;
  for (int i = 0; i < count; ++i) {
    const PixelColour& c = colours[i];
    if (is_carpet_green(c)) {
      top_green = i;
      run = 0;
    } else if (!is_line_white(c) && top_green >= 0 && ++run >= run_limit) {  // lines are part of the carpet
      // Only after the carpet began: the bottom rows may be off it (the robot's own body, a
      // vignetted, colourless corner) without ending it.
      break;
    }
  }
  return top_green;
}

void replace_boundary_outliers(std::vector<SubpixelPoint>& points, int neighbours, double threshold,
                               std::vector<double>& scratch) {
  if (neighbours <= 0 || points.size() < 3) return;
  scratch.clear();
  for (const SubpixelPoint& p : points) scratch.push_back(p.y);
  const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(points.size());
  std::array<double, 2 * 8 + 1> window{};
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    const std::ptrdiff_t a = std::max<std::ptrdiff_t>(0, i - neighbours), e = std::min(n - 1, i + neighbours);
    std::size_t count = 0;
    for (std::ptrdiff_t k = a; k <= e; ++k) window[count++] = scratch[static_cast<std::size_t>(k)];
    // The upper median (the larger y of an even count): at an image edge two outliers of four
    // do not make the median.
    std::nth_element(window.begin(), window.begin() + static_cast<std::ptrdiff_t>(count / 2),
                     window.begin() + static_cast<std::ptrdiff_t>(count));
    const double median = window[count / 2];
    if (scratch[static_cast<std::size_t>(i)] < median - threshold) points[static_cast<std::size_t>(i)].y = median;
  }
}

void lower_hull(std::vector<SubpixelPoint>& points) {
  // Andrew's monotone chain, the chain with the smallest y (the top of the carpet region, which
  // the camera sees as a convex shape); dents where robots hide the carpet fall below it.
  std::size_t size = 0;
  for (const SubpixelPoint& p : points) {
    while (size >= 2) {
      const SubpixelPoint& o = points[size - 2];
      const SubpixelPoint& a = points[size - 1];
      const double cross = (a.x - o.x) * (p.y - o.y) - (a.y - o.y) * (p.x - o.x);
      if (cross > 0) break;  // a stays only if o -> a -> p turns the right way
      --size;
    }
    points[size++] = p;
  }
  points.resize(size);
}

void boundary_by_column(const std::vector<SubpixelPoint>& hull, int width, std::vector<float>& by_x) {
  by_x.assign(static_cast<std::size_t>(width), hull.empty() ? 0.0f : static_cast<float>(hull.front().y));
  if (hull.empty()) return;
  std::size_t segment = 0;
  for (int x = 0; x < width; ++x) {
    while (segment + 1 < hull.size() && hull[segment + 1].x < x) ++segment;
    if (x <= hull.front().x) {
      by_x[static_cast<std::size_t>(x)] = static_cast<float>(hull.front().y);
    } else if (segment + 1 >= hull.size()) {
      by_x[static_cast<std::size_t>(x)] = static_cast<float>(hull.back().y);
    } else {
      const SubpixelPoint& a = hull[segment];
      const SubpixelPoint& b = hull[segment + 1];
      const double t = b.x > a.x ? (x - a.x) / (b.x - a.x) : 0.0;
      by_x[static_cast<std::size_t>(x)] = static_cast<float>(a.y + t * (b.y - a.y));
    }
  }
}

}  // namespace fieldline::robust
