// Ground truth from per-pixel masks. Algorithms, written from their papers:
//  - exact Euclidean distance transform: Felzenszwalb & Huttenlocher, "Distance Transforms of
//    Sampled Functions" (2012), the 1-D lower envelope of parabolas applied per column, then row;
//  - thinning: Zhang & Suen, "A fast parallel algorithm for thinning digital patterns" (1984).

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "fieldline/truth/scoring.hpp"
#include "segment_clip.hpp"

namespace fieldline {

namespace {

constexpr double kInf = 1e20;
constexpr double kPi = 3.14159265358979323846;

// 1-D squared distance transform of f (0 at features, kInf elsewhere), in place.
void distance_1d(std::vector<double>& f, std::vector<double>& d, std::vector<int>& v, std::vector<double>& z) {
  const int n = static_cast<int>(f.size());
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = 1; q < n; ++q) {
    double s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * q - 2.0 * v[k]);
    while (s <= z[k]) {
      --k;
      s = ((f[q] + double(q) * q) - (f[v[k]] + double(v[k]) * v[k])) / (2.0 * q - 2.0 * v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    d[q] = double(q - v[k]) * (q - v[k]) + f[v[k]];
  }
  f = d;
}

// Euclidean distance from every pixel to the nearest pixel where `feature` is true.
std::vector<float> distance_transform(const std::vector<std::uint8_t>& feature, int width, int height) {
  std::vector<double> grid(static_cast<std::size_t>(width) * height);
  bool any = false;
  for (std::size_t i = 0; i < grid.size(); ++i) {
    grid[i] = feature[i] ? 0.0 : kInf;
    any = any || feature[i];
  }
  std::vector<float> out(grid.size(), std::numeric_limits<float>::infinity());
  if (!any) return out;
  const int longest = std::max(width, height);
  std::vector<double> f, d(longest);
  std::vector<int> v(longest);
  std::vector<double> z(longest + 1);
  for (int x = 0; x < width; ++x) {
    f.assign(height, 0);
    d.resize(height);
    for (int y = 0; y < height; ++y) f[y] = grid[static_cast<std::size_t>(y) * width + x];
    distance_1d(f, d, v, z);
    for (int y = 0; y < height; ++y) grid[static_cast<std::size_t>(y) * width + x] = f[y];
  }
  for (int y = 0; y < height; ++y) {
    f.assign(grid.begin() + static_cast<std::ptrdiff_t>(y) * width,
             grid.begin() + static_cast<std::ptrdiff_t>(y + 1) * width);
    d.resize(width);
    distance_1d(f, d, v, z);
    for (int x = 0; x < width; ++x) out[static_cast<std::size_t>(y) * width + x] = static_cast<float>(std::sqrt(f[x]));
  }
  return out;
}

// Zhang-Suen thinning of a binary image (1 = foreground), in place.
void thin(std::vector<std::uint8_t>& img, int width, int height) {
  const auto at = [&](int x, int y) -> int {
    return (x < 0 || y < 0 || x >= width || y >= height) ? 0 : img[static_cast<std::size_t>(y) * width + x];
  };
  std::vector<std::size_t> remove;
  bool changed = true;
  for (int iteration = 0; changed && iteration < 1000; ++iteration) {  // each pass peels a layer
    changed = false;
    for (int pass = 0; pass < 2; ++pass) {
      remove.clear();
      for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
          if (!at(x, y)) continue;
          // Neighbours P2..P9 clockwise from north.
          const int p[8] = {at(x, y - 1), at(x + 1, y - 1), at(x + 1, y), at(x + 1, y + 1),
                            at(x, y + 1), at(x - 1, y + 1), at(x - 1, y), at(x - 1, y - 1)};
          int b = 0, a = 0;
          for (int i = 0; i < 8; ++i) {
            b += p[i];
            a += (!p[i] && p[(i + 1) % 8]);
          }
          if (b < 2 || b > 6 || a != 1) continue;
          const bool ok = pass == 0 ? (!(p[0] && p[2] && p[4]) && !(p[2] && p[4] && p[6]))
                                    : (!(p[0] && p[2] && p[6]) && !(p[0] && p[4] && p[6]));
          if (ok) remove.push_back(static_cast<std::size_t>(y) * width + x);
        }
      }
      for (std::size_t i : remove) img[i] = 0;
      changed = changed || !remove.empty();
    }
  }
}

// The disc whose line pixels give a centre sample's direction: twice the half-width plus 3 px,
// at most kMaxDirectionRadius (a blob of paint has no direction worth a larger window, and the
// cap bounds the work per sample).
constexpr int kMaxDirectionRadius = 48;
int direction_radius(double half_width) {
  return static_cast<int>(std::min<double>(kMaxDirectionRadius, std::ceil(2 * half_width + 3)));
}

// Angle of the principal axis (about their centroid) of the `line` pixels within `radius` of (x, y).
double line_direction(const std::vector<std::uint8_t>& line, int width, int height, int x, int y, int radius) {
  double n = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  const int r2 = radius * radius;
  for (int dy = -radius; dy <= radius; ++dy) {
    const int ny = y + dy;
    if (ny < 0 || ny >= height) continue;
    for (int dx = -radius; dx <= radius; ++dx) {
      const int nx = x + dx;
      if (nx < 0 || nx >= width || dx * dx + dy * dy > r2 || !line[static_cast<std::size_t>(ny) * width + nx]) continue;
      n += 1, sx += dx, sy += dy, sxx += dx * dx, syy += dy * dy, sxy += dx * dy;
    }
  }
  const double mx = sx / n, my = sy / n;  // n >= 1: (x, y) itself is a line pixel
  const double cxx = sxx / n - mx * mx, cyy = syy / n - my * my, cxy = sxy / n - mx * my;
  return 0.5 * std::atan2(2 * cxy, cxx - cyy);
}

}  // namespace

MaskTruth mask_truth(const ImageView& mask, int line_value) {
  validate_image(mask);
  if (mask.format != PixelFormat::grey8) throw std::invalid_argument("mask must be a grey image");
  const int width = mask.width, height = mask.height;
  MaskTruth truth;
  truth.width = width;
  truth.height = height;
  const std::size_t n = static_cast<std::size_t>(width) * height;
  std::vector<std::uint8_t> line(n), boundary(n);
  std::size_t line_pixels = 0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const int value = mask.row(y)[x];
      line[static_cast<std::size_t>(y) * width + x] = value == line_value;
      line_pixels += value == line_value;
      // A field pixel next to an outside pixel lies on the field's boundary.
      if (value != 0) {
        for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          const int nx = x + dx, ny = y + dy;
          if (nx >= 0 && ny >= 0 && nx < width && ny < height && mask.row(ny)[nx] == 0) {
            boundary[static_cast<std::size_t>(y) * width + x] = 1;
          }
        }
      }
    }
  }
  if (line_pixels == 0) {
    throw std::invalid_argument("mask has no line pixels of value " + std::to_string(line_value));
  }
  truth.line_distance = distance_transform(line, width, height);
  truth.limit_distance = distance_transform(boundary, width, height);
  std::vector<std::uint8_t> not_line(n);
  for (std::size_t i = 0; i < n; ++i) not_line[i] = !line[i];
  const std::vector<float> inside = distance_transform(not_line, width, height);
  std::vector<std::uint8_t> skeleton = line;
  thin(skeleton, width, height);
  // Recall is counted at the skeleton's pixels, but their direction comes from the line's own
  // pixels: the principal axis of the line-mask pixels within a disc of twice the local
  // half-width plus 3 px. On ragged real masks (grass through the paint) the skeleton zigzags
  // and its local step is often more than 15 degrees off the painted line; the mask's pixels
  // over a width-sized disc are not.
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (!skeleton[static_cast<std::size_t>(y) * width + x]) continue;
      // Distance from a centre pixel to the nearest non-line pixel is the half-width plus half a pixel.
      const double half_width = std::max(0.0, inside[static_cast<std::size_t>(y) * width + x] - 0.5);
      const double angle = line_direction(line, width, height, x, y, direction_radius(half_width));
      truth.centre.push_back({double(x), double(y), half_width, std::cos(angle), std::sin(angle)});
    }
  }
  return truth;
}

Score score_against_mask(const MaskTruth& truth, const std::vector<DetectedSegment>& segments,
                         const ScoreParams& params) {
  Score score;
  score.segments = static_cast<int>(segments.size());
  const auto lookup = [&](const std::vector<float>& field, double u, double v) {
    // Range-checked in floating point first: lround of 1e308 has no int to return.
    if (!(u > -1 && v > -1 && u < truth.width && v < truth.height)) return std::numeric_limits<float>::infinity();
    const int x = static_cast<int>(std::lround(u)), y = static_cast<int>(std::lround(v));
    if (x < 0 || y < 0 || x >= truth.width || y >= truth.height) return std::numeric_limits<float>::infinity();
    return field[static_cast<std::size_t>(y) * truth.width + x];
  };
  for (const DetectedSegment& s : segments) {
    score.detected_length += detail::segment_length(s);
    // Only samples inside the mask can be correct: the segment is clipped to it (plus a pixel)
    // before sampling, so the work is bounded by the image, not by the coordinates.
    const detail::ClippedSegment c = detail::clip_segment(s, truth.width, truth.height, 1.0);
    if (!c.inside) continue;
    const double length = c.length;
    const int n = detail::sample_count(length, params.sample_step_px);
    for (int i = 0; i < n; ++i) {
      const double t = (i + 0.5) / n;
      const double u = c.x0 + t * (c.x1 - c.x0), v = c.y0 + t * (c.y1 - c.y0);
      if (lookup(truth.line_distance, u, v) <= params.margin_px ||
          lookup(truth.limit_distance, u, v) <= params.margin_px) {
        score.correct_length += length / n;
      }
    }
  }
  const double tolerance = std::cos(params.angle_tolerance_deg * kPi / 180);
  for (const MaskTruth::CentreSample& c : truth.centre) {
    if (2 * c.half_width < params.min_width_px) continue;
    score.truth_length += 1;
    for (const DetectedSegment& s : segments) {
      const double eu = s.x1 - s.x0, ev = s.y1 - s.y0, norm = std::hypot(eu, ev);
      if (norm <= 0) continue;
      const double eu_n = eu / norm, ev_n = ev / norm;
      const double du = c.u - s.x0, dv = c.v - s.y0;
      const double t = std::clamp((du * eu + dv * ev) / (norm * norm), 0.0, 1.0);
      const double distance = std::hypot(c.u - (s.x0 + t * eu), c.v - (s.y0 + t * ev));
      if (distance <= c.half_width + params.margin_px &&
          std::abs(eu_n * c.direction_u + ev_n * c.direction_v) >= tolerance) {
        score.covered_length += 1;
        break;
      }
    }
  }
  return score;
}

}  // namespace fieldline
