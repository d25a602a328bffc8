// Robust mode: the field boundary (the paper's "game field limits") from the vertical scan lines.

#include <algorithm>
#include <array>
#include <cmath>

#include "robust_stages.hpp"

namespace fieldline::robust {

namespace {
// The topmost carpet sample before `run_limit` samples that are neither carpet nor line, counted
// from the first carpet sample on (lines are part of the carpet).
template <typename IsCarpet, typename IsLine>
int topmost_carpet(const PixelColour* colours, int count, int run_limit, IsCarpet is_carpet, IsLine is_line) {
  int top = -1, run = 0;
  for (int i = 0; i < count; ++i) {
    const PixelColour& c = colours[i];
    if (is_carpet(c)) {
      top = i;
      run = 0;
    } else if (!is_line(c) && top >= 0 && ++run >= run_limit) {
      // Only after the carpet began: the bottom rows may be off it (the robot's own body, a
      // vignetted, colourless corner) without ending it.
      break;
    }
  }
  return top;
}
}  // namespace

int column_boundary(const PixelColour* colours, int count, int run_limit) {
  return topmost_carpet(colours, count, run_limit, is_carpet_green, is_line_white);
}

int column_boundary_grey(const PixelColour* samples, int count, int run_limit, GreyCarpetBand band) {
  // The carpet's level follows the column up (vignetting, shadows, a lighting gradient change it
  // slowly); a step beyond the tolerance is not carpet, brighter is a line, darker ends it.
  // The level in 1/16 grey levels, so that it moves on steps smaller than 4 too.
  int level16 = 16 * band.level, top = -1, run = 0, bright_run = 0;
  for (int i = 0; i < count; ++i) {
    const int grey16 = 16 * samples[i].luma;
    if (std::abs(grey16 - level16) <= 16 * band.tolerance) {
      top = i;
      run = bright_run = 0;
      level16 += (grey16 - level16) / 4;
    } else if (top >= 0 && (grey16 > level16 ? ++bright_run >= 2 * run_limit : ++run >= run_limit)) {
      break;
    }
  }
  return top;
}

GreyCarpetBand grey_carpet_band(const PixelColour* samples, std::size_t columns, int samples_per_column,
                                double band_sigmas, std::uint32_t* histogram) {
  // The lower half of every column: mostly carpet, whatever stands above it.
  const int lower = std::max(2, samples_per_column / 2);
  std::array<std::uint32_t, 256> steps{};
  std::fill(histogram, histogram + 256, 0u);
  std::uint64_t total = 0;
  for (std::size_t k = 0; k < columns; ++k) {
    const PixelColour* c = samples + k * static_cast<std::size_t>(samples_per_column);
    for (int i = 0; i < std::min(lower, samples_per_column); ++i) {
      ++histogram[c[i].luma];
      if (i > 0) ++steps[static_cast<std::size_t>(std::abs(c[i].luma - c[i - 1].luma))];
    }
    total += static_cast<std::uint64_t>(std::min(lower, samples_per_column));
  }
  const auto median_of = [](const std::uint32_t* h, std::uint64_t n) {
    std::uint64_t seen = 0;
    for (int v = 0; v < 256; ++v) {
      seen += h[v];
      if (2 * seen >= n) return v;
    }
    return 255;
  };
  // The step between neighbouring samples: the carpet's noise and texture, robust to its lines
  // and to slow changes of its level (a difference of two samples has sqrt(2) x their sigma).
  const double sigma =
      std::max(kMinGreyCarpetSigma, kMadToSigma * median_of(steps.data(), total - columns) / std::sqrt(2.0));
  return {median_of(histogram, total), static_cast<int>(std::lround(band_sigmas * sigma))};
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
