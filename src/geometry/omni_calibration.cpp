#include "fieldline/geometry/omni_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fieldline {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Bilinear grey value; -1 outside the image.
double sample(const ImageView& grey, double u, double v) {
  if (u < 0 || v < 0 || u > grey.width - 1 || v > grey.height - 1) return -1;
  const int x = std::min(static_cast<int>(u), grey.width - 2), y = std::min(static_cast<int>(v), grey.height - 2);
  const double fx = u - x, fy = v - y;
  const std::uint8_t* r0 = grey.row(y);
  const std::uint8_t* r1 = grey.row(y + 1);
  return (r0[x] * (1 - fx) + r0[x + 1] * fx) * (1 - fy) + (r1[x] * (1 - fx) + r1[x + 1] * fx) * fy;
}

double max_radius_of(const ImageView& grey, double cu, double cv, const RingSearchParams& params) {
  if (params.max_radius > 0) return params.max_radius;
  return std::max(0.0, std::min({cu, cv, grey.width - 1 - cu, grey.height - 1 - cv}));
}

bool in_sectors(double angle, const std::vector<std::pair<double, double>>& sectors) {
  if (sectors.empty()) return true;
  for (const auto& [from, to] : sectors) {
    if (angle >= from && angle < to) return true;
  }
  return false;
}

}  // namespace

RadialProfile radial_profile(const ImageView& grey, double cu, double cv, const RingSearchParams& params,
                             const std::vector<std::pair<double, double>>& sectors) {
  if (grey.format != PixelFormat::grey8) throw std::invalid_argument("radial_profile needs a grey image");
  RadialProfile profile;
  const double max_radius = max_radius_of(grey, cu, cv, params);
  std::vector<double> column;
  for (double r = params.min_radius; r <= max_radius; r += params.radial_step) {
    column.clear();
    for (int a = 0; a < params.angle_steps; ++a) {
      const double angle = 2 * kPi * a / params.angle_steps;
      if (!in_sectors(angle, sectors)) continue;
      const double value = sample(grey, cu + r * std::cos(angle), cv - r * std::sin(angle));
      if (value >= 0) column.push_back(value);
    }
    if (column.empty()) continue;
    std::nth_element(column.begin(), column.begin() + static_cast<std::ptrdiff_t>(column.size() / 2), column.end());
    profile.radius.push_back(r);
    profile.value.push_back(column[column.size() / 2]);
  }
  return profile;
}

std::vector<double> find_ring_radii(const RadialProfile& profile, const RingSearchParams& params) {
  const auto& v = profile.value;
  const std::size_t n = v.size();
  std::vector<std::pair<double, double>> radii;  // (radius, peak value)
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (!(v[i] > v[i - 1] && v[i] >= v[i + 1])) continue;
    // Prominence: walk down each side to the lowest point before the profile rises above this peak.
    double left = v[i], right = v[i];
    for (std::size_t j = i; j-- > 0 && v[j] <= v[i];) left = std::min(left, v[j]);
    for (std::size_t j = i + 1; j < n && v[j] <= v[i]; ++j) right = std::min(right, v[j]);
    if (v[i] - std::max(left, right) < params.min_prominence) continue;
    // Flat tops (saturated rings): the peak is the middle of the plateau.
    std::size_t end = i;
    while (end + 1 < n && v[end + 1] == v[i]) ++end;
    double offset = 0;
    if (end == i) {
      const double denominator = v[i - 1] - 2 * v[i] + v[i + 1];
      if (denominator < 0) offset = 0.5 * (v[i - 1] - v[i + 1]) / denominator;
    } else {
      offset = static_cast<double>(end - i) / 2.0;
    }
    const double radius = profile.radius[i] + offset * params.radial_step;
    // Two maxima within 2 px are one ring split by noise: keep the brighter.
    if (!radii.empty() && radius - radii.back().first < 2.0) {
      if (v[i] > radii.back().second) radii.back() = {radius, v[i]};
    } else {
      radii.push_back({radius, v[i]});
    }
    i = end;
  }
  std::vector<double> result;
  for (const auto& [radius, value] : radii) result.push_back(radius);
  return result;
}

std::pair<double, double> refine_ring_centre(const ImageView& grey, double cu, double cv,
                                             const RingSearchParams& params) {
  for (int round = 0; round < 3; ++round) {
    const RadialProfile profile = radial_profile(grey, cu, cv, params);
    const std::vector<double> rings = find_ring_radii(profile, params);
    if (rings.empty()) break;
    const double first = rings.front();
    // The threshold halfway between the ring's peak and the dark carpet just inside it.
    double peak = 0, inside = 255;
    for (std::size_t i = 0; i < profile.radius.size(); ++i) {
      if (std::abs(profile.radius[i] - first) < 2) peak = std::max(peak, profile.value[i]);
      if (profile.radius[i] > first - 15 && profile.radius[i] < first - 5) inside = std::min(inside, profile.value[i]);
    }
    const double threshold = (peak + inside) / 2;
    std::vector<std::pair<double, double>> points;
    for (int a = 0; a < params.angle_steps; ++a) {
      const double angle = 2 * kPi * a / params.angle_steps;
      const double c = std::cos(angle), s = -std::sin(angle);
      double rise = -1, fall = -1;
      for (double r = first - 12; r <= first + 12; r += params.radial_step) {
        const double value = sample(grey, cu + r * c, cv + r * s);
        if (rise < 0 && value >= threshold) rise = r;
        if (rise >= 0 && value < threshold) {
          fall = r;
          break;
        }
      }
      if (rise >= 0 && fall >= 0) {
        const double r = (rise + fall) / 2;
        points.push_back({cu + r * c, cv + r * s});
      }
    }
    if (points.size() < 10) break;
    // Kasa fit: x^2 + y^2 + D x + E y + F = 0, twice with outliers over 2 px removed.
    double fit_u = cu, fit_v = cv, fit_r = first;
    for (int pass = 0; pass < 2; ++pass) {
      double m[3][4] = {};
      int used = 0;
      for (const auto& [x, y] : points) {
        if (pass > 0 && std::abs(std::hypot(x - fit_u, y - fit_v) - fit_r) > 2) continue;
        const double row[3] = {x, y, 1}, rhs = -(x * x + y * y);
        for (int i = 0; i < 3; ++i) {
          for (int j = 0; j < 3; ++j) m[i][j] += row[i] * row[j];
          m[i][3] += row[i] * rhs;
        }
        ++used;
      }
      if (used < 10) break;
      for (int col = 0; col < 3; ++col) {  // Gaussian elimination with partial pivoting
        int pivot = col;
        for (int r = col + 1; r < 3; ++r)
          if (std::abs(m[r][col]) > std::abs(m[pivot][col])) pivot = r;
        for (int k = 0; k < 4; ++k) std::swap(m[col][k], m[pivot][k]);
        if (std::abs(m[col][col]) < 1e-12) return {cu, cv};
        for (int r = 0; r < 3; ++r) {
          if (r == col) continue;
          const double f = m[r][col] / m[col][col];
          for (int k = col; k < 4; ++k) m[r][k] -= f * m[col][k];
        }
      }
      const double d = m[0][3] / m[0][0], e = m[1][3] / m[1][1], f = m[2][3] / m[2][2];
      fit_u = -d / 2;
      fit_v = -e / 2;
      fit_r = std::sqrt(std::max(0.0, fit_u * fit_u + fit_v * fit_v - f));
    }
    cu = fit_u;
    cv = fit_v;
  }
  return {cu, cv};
}

OmniCalibration omni_calibration_from_rings(const std::vector<double>& ring_radii, const std::vector<double>& distances,
                                            double cu, double cv, int width, int height) {
  if (ring_radii.size() != distances.size()) {
    throw std::invalid_argument("found " + std::to_string(ring_radii.size()) + " rings but " +
                                std::to_string(distances.size()) + " distances are given");
  }
  OmniCalibration calibration;
  calibration.centre_u = cu;
  calibration.centre_v = cv;
  calibration.width = width;
  calibration.height = height;
  calibration.pixel_radius.push_back(0);
  calibration.ground_distance.push_back(0);
  for (std::size_t i = 0; i < ring_radii.size(); ++i) {
    calibration.pixel_radius.push_back(ring_radii[i]);
    calibration.ground_distance.push_back(distances[i]);
  }
  OmniCamera check(calibration);  // throws if not strictly increasing
  return calibration;
}

}  // namespace fieldline
