#pragma once
// Clipping a detected segment to the scored area before it is sampled, so that the number of
// samples is bounded by the image, not by the coordinates a file holds (-1e9..1e9 would be two
// billion samples). Computed in long double: differences of coordinates near the double range
// (1e308 - -1e308) stay finite.

#include <algorithm>
#include <cmath>

#include "fieldline/truth/scoring.hpp"

namespace fieldline::detail {

struct ClippedSegment {
  bool inside = false;  ///< false: no part of the segment lies in the area
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double length = 0;  ///< of the clipped part
};

/// Liang-Barsky clipping of `s` to [-pad, width + pad] x [-pad, height + pad].
inline ClippedSegment clip_segment(const DetectedSegment& s, int width, int height, double pad) {
  using L = long double;
  const L x0 = s.x0, y0 = s.y0, dx = L(s.x1) - x0, dy = L(s.y1) - y0;
  const L bounds[4][2] = {
      {-dx, x0 - L(-pad)}, {dx, L(width) + pad - x0}, {-dy, y0 - L(-pad)}, {dy, L(height) + pad - y0}};
  L t0 = 0, t1 = 1;
  for (const auto& [p, q] : bounds) {
    if (p == 0) {
      if (q < 0) return {};  // parallel to this border and outside it
      continue;
    }
    const L t = q / p;
    if (p < 0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
  }
  if (!(t0 <= t1)) return {};  // also rejects NaN
  ClippedSegment c;
  c.inside = true;
  c.x0 = static_cast<double>(x0 + t0 * dx);
  c.y0 = static_cast<double>(y0 + t0 * dy);
  c.x1 = static_cast<double>(x0 + t1 * dx);
  c.y1 = static_cast<double>(y0 + t1 * dy);
  c.length = std::hypot(c.x1 - c.x0, c.y1 - c.y0);
  return c;
}

/// Samples along a clipped segment: at least one, one per `step` pixels; the clipped length
/// is bounded by the area, so the count fits an int.
inline int sample_count(double length, double step) {
  const double n = std::ceil(length / step);
  return n >= 1 ? static_cast<int>(std::min(n, 1e8)) : 1;
}

/// The detected segment's full length, as a finite double where possible.
inline double segment_length(const DetectedSegment& s) {
  using L = long double;
  return static_cast<double>(std::hypot(L(s.x1) - L(s.x0), L(s.y1) - L(s.y0)));
}

}  // namespace fieldline::detail
