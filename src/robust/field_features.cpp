// Robust mode's stage 8: the centre circle and corner arcs as ellipses, and L, T, X intersections.
//
// Why chains first: the grouping stage already turned the circle's candidates into short chords
// that meet end to end and turn a little at each joint. Following those chains gives a handful of
// hypotheses per frame (instead of a RANSAC over every candidate), and each is then fitted to the
// candidates themselves, refitted on every free candidate near the first fit, and accepted only on
// geometric evidence: a small residual and enough of the arc covered.

#include "field_features.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "intersection_classification.hpp"
#include "robust_stages.hpp"

namespace fieldline {

namespace {
constexpr double kPi = 3.14159265358979323846;
// An arc piece's confidence, as the grouping's for a segment: (1 - exp(-support / 8)) x
// exp(-rms / 1.5 px), with the ellipse's residual.
constexpr double kArcConfidenceSupport = 8.0;
constexpr double kArcConfidenceRmsPx = 1.5;
// Steps of an arc run beyond twice the pieces allowed (steps whose piece lies outside the image).
constexpr std::size_t kMaxArcStepsOutside = 64;

// An ellipse with the sine and cosine of its angle worked out once: FieldEllipse::point_at,
// ellipse_distance and ellipse_parameter are its one-off uses, the arc pieces' many evaluations
// keep one.
struct EllipseGeometry {
  explicit EllipseGeometry(const FieldEllipse& e)
      : cx(e.centre.x), cy(e.centre.y), a(e.semi_major), b(e.semi_minor), c(std::cos(e.angle)), s(std::sin(e.angle)) {}
  SubpixelPoint point(double t) const {
    const double u = a * std::cos(t), v = b * std::sin(t);
    return {cx + u * c - v * s, cy + u * s + v * c};
  }
  double distance(double x, double y) const {
    const double u = (x - cx) * c + (y - cy) * s, v = -(x - cx) * s + (y - cy) * c;
    const double a2 = a * a, b2 = b * b;
    const double q = u * u / a2 + v * v / b2 - 1;
    const double gradient = 2 * std::sqrt(u * u / (a2 * a2) + v * v / (b2 * b2));
    return gradient > 1e-12 ? std::abs(q) / gradient : b;  // at the centre: as far as the nearest side
  }
  double parameter(double x, double y) const {
    const double u = (x - cx) * c + (y - cy) * s, v = -(x - cx) * s + (y - cy) * c;
    const double t = std::atan2(v / b, u / a);
    return t < 0 ? t + 2 * kPi : t;
  }
  // |dP/dt| and the radius of curvature at t.
  double speed(double t) const { return std::hypot(a * std::sin(t), b * std::cos(t)); }
  double curvature_radius(double t) const {
    const double v = speed(t);
    return v * v * v / (a * b);
  }
  double cx, cy, a, b, c, s;
};
}  // namespace

double FieldEllipse::coverage() const {
  int bins = 0;
  for (int k = 0; k < kArcBins; ++k) bins += static_cast<int>((arc_bins >> k) & 1u);
  return static_cast<double>(bins) / kArcBins;
}

SubpixelPoint FieldEllipse::point_at(double t) const { return EllipseGeometry(*this).point(t); }

const char* intersection_type_name(IntersectionType type) {
  switch (type) {
    case IntersectionType::l_corner: return "L";
    case IntersectionType::t_junction: return "T";
    case IntersectionType::x_crossing: return "X";
  }
  return "?";
}

namespace {

using Matrix = std::array<std::array<double, 3>, 3>;
using Vector = std::array<double, 3>;

Vector cross(const Vector& a, const Vector& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm2(const Vector& a) { return a[0] * a[0] + a[1] * a[1] + a[2] * a[2]; }

double determinant(const Matrix& m) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

// The real roots of x^3 + a x^2 + b x + c (one or three), each polished by Newton steps.
int cubic_roots(double a, double b, double c, double roots[3]) {
  const double q = (a * a - 3 * b) / 9, r = (2 * a * a * a - 9 * a * b + 27 * c) / 54;
  int count = 0;
  if (r * r < q * q * q) {
    const double theta = std::acos(std::clamp(r / std::sqrt(q * q * q), -1.0, 1.0));
    const double m = -2 * std::sqrt(q);
    roots[0] = m * std::cos(theta / 3) - a / 3;
    roots[1] = m * std::cos((theta + 2 * kPi) / 3) - a / 3;
    roots[2] = m * std::cos((theta - 2 * kPi) / 3) - a / 3;
    count = 3;
  } else {
    const double big = -std::copysign(std::cbrt(std::abs(r) + std::sqrt(r * r - q * q * q)), r);
    const double small = big != 0 ? q / big : 0;
    roots[0] = big + small - a / 3;
    count = 1;
  }
  for (int i = 0; i < count; ++i) {
    for (int step = 0; step < 3; ++step) {
      const double x = roots[i];
      const double f = ((x + a) * x + b) * x + c, df = (3 * x + 2 * a) * x + b;
      if (df == 0) break;
      roots[i] = x - f / df;
    }
  }
  return count;
}

// Directions of a segment and its length.
struct SegmentLine {
  double x0, y0, ux, uy, length;
};
SegmentLine line_of(const RobustSegment& s) {
  const double dx = s.end.x - s.start.x, dy = s.end.y - s.start.y;
  const double length = std::hypot(dx, dy);
  if (length <= 0) return {s.start.x, s.start.y, 1, 0, 0};
  return {s.start.x, s.start.y, dx / length, dy / length, length};
}

const SubpixelPoint& end_point(const RobustSegment& s, int end) { return end == 0 ? s.start : s.end; }

// Within `reach` of the segment and of the stretch between its ends (each extended by `reach`).
bool near_segment(const SegmentLine& line, const SubpixelPoint& at, double reach) {
  const double along = (at.x - line.x0) * line.ux + (at.y - line.y0) * line.uy;
  if (along < -reach || along > line.length + reach) return false;
  return std::abs((at.x - line.x0) * -line.uy + (at.y - line.y0) * line.ux) <= reach;
}

}  // namespace

bool fit_ellipse(const SubpixelPoint* points, std::size_t count, FieldEllipse& out) {
  if (count < 6) return false;
  // Centred and scaled to a unit mean distance, so that the scatter matrices are well conditioned.
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < count; ++i) mx += points[i].x, my += points[i].y;
  mx /= static_cast<double>(count), my /= static_cast<double>(count);
  double spread = 0;
  for (std::size_t i = 0; i < count; ++i) spread += std::hypot(points[i].x - mx, points[i].y - my);
  spread /= static_cast<double>(count);
  if (!(spread > 1e-9) || !std::isfinite(spread)) return false;
  Matrix s1{}, s2{}, s3{};
  for (std::size_t i = 0; i < count; ++i) {
    const double x = (points[i].x - mx) / spread, y = (points[i].y - my) / spread;
    const Vector d1{x * x, x * y, y * y}, d2{x, y, 1};
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        s1[r][c] += d1[r] * d1[c];
        s2[r][c] += d1[r] * d2[c];
        s3[r][c] += d2[r] * d2[c];
      }
    }
  }
  const double det3 = determinant(s3);
  if (!(std::abs(det3) > 1e-12)) return false;
  Matrix inv3{};  // the adjugate over the determinant (s3 is symmetric)
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const int r1 = (c + 1) % 3, r2 = (c + 2) % 3, c1 = (r + 1) % 3, c2 = (r + 2) % 3;
      inv3[r][c] = (s3[r1][c1] * s3[r2][c2] - s3[r1][c2] * s3[r2][c1]) / det3;
    }
  }
  Matrix t{};  // t = -inv(S3) S2^T: the linear part (d, e, f) from the quadratic part (a, b, c)
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) t[r][c] -= inv3[r][k] * s2[c][k];
  Matrix m = s1;  // the reduced scatter matrix S1 + S2 T
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) m[r][c] += s2[r][k] * t[k][c];
  // Premultiplied by the inverse of the constraint matrix 4ac - b^2 = 1.
  const Matrix reduced{{{m[2][0] / 2, m[2][1] / 2, m[2][2] / 2},
                        {-m[1][0], -m[1][1], -m[1][2]},
                        {m[0][0] / 2, m[0][1] / 2, m[0][2] / 2}}};
  const double trace = reduced[0][0] + reduced[1][1] + reduced[2][2];
  const double minors = reduced[0][0] * reduced[1][1] - reduced[0][1] * reduced[1][0] + reduced[0][0] * reduced[2][2] -
                        reduced[0][2] * reduced[2][0] + reduced[1][1] * reduced[2][2] - reduced[1][2] * reduced[2][1];
  double roots[3];
  const int root_count = cubic_roots(-trace, minors, -determinant(reduced), roots);
  // The eigenvector that satisfies the constraint; with several, the one of the smallest
  // eigenvalue (its algebraic residual).
  Vector best{};
  double best_lambda = std::numeric_limits<double>::infinity();
  for (int i = 0; i < root_count; ++i) {
    Matrix shifted = reduced;
    for (int k = 0; k < 3; ++k) shifted[k][k] -= roots[i];
    const Vector rows[3] = {shifted[0], shifted[1], shifted[2]};
    Vector v = cross(rows[0], rows[1]);
    for (const Vector& candidate : {cross(rows[0], rows[2]), cross(rows[1], rows[2])}) {
      if (norm2(candidate) > norm2(v)) v = candidate;
    }
    if (!(norm2(v) > 0)) continue;
    if (4 * v[0] * v[2] - v[1] * v[1] <= 0) continue;
    if (roots[i] < best_lambda) best_lambda = roots[i], best = v;
  }
  if (!std::isfinite(best_lambda)) return false;
  double a = best[0], b = best[1], c = best[2];
  double d = 0, e = 0, f = 0;
  for (int k = 0; k < 3; ++k) {
    d += t[0][k] * best[k];
    e += t[1][k] * best[k];
    f += t[2][k] * best[k];
  }
  if (a + c < 0) a = -a, b = -b, c = -c, d = -d, e = -e, f = -f;
  const double den = 4 * a * c - b * b;
  if (!(den > 0)) return false;
  const double x0 = (b * e - 2 * c * d) / den, y0 = (b * d - 2 * a * e) / den;
  const double f0 = f + (d * x0 + e * y0) / 2;  // the conic's value at its centre
  const double mean = (a + c) / 2, radius = std::hypot((a - c) / 2, b / 2);
  const double l1 = mean - radius, l2 = mean + radius;  // 0 < l1 <= l2 for an ellipse
  if (!(l1 > 0) || !(f0 < 0)) return false;
  // The major axis is the eigenvector of the smaller eigenvalue.
  double vx = b / 2, vy = l1 - a;
  if (std::hypot(l1 - c, b / 2) > std::hypot(vx, vy)) vx = l1 - c, vy = b / 2;
  double angle = std::hypot(vx, vy) > 0 ? std::atan2(vy, vx) : 0;
  if (angle > kPi / 2) angle -= kPi;
  if (angle <= -kPi / 2) angle += kPi;
  out.centre = {mx + spread * x0, my + spread * y0};
  out.semi_major = spread * std::sqrt(-f0 / l1);
  out.semi_minor = spread * std::sqrt(-f0 / l2);
  out.angle = angle;
  return std::isfinite(out.semi_major) && std::isfinite(out.semi_minor) && out.semi_minor > 0;
}

double ellipse_distance(const FieldEllipse& e, double x, double y) { return EllipseGeometry(e).distance(x, y); }

double ellipse_parameter(const FieldEllipse& e, double x, double y) { return EllipseGeometry(e).parameter(x, y); }

namespace robust {

void measure_ellipse(const SubpixelPoint* points, std::size_t count, FieldEllipse& e) {
  double sum = 0;
  e.arc_bins = 0;
  const EllipseGeometry geometry(e);
  for (std::size_t i = 0; i < count; ++i) {
    const double d = geometry.distance(points[i].x, points[i].y);
    sum += d * d;
    const int bin = std::min(FieldEllipse::kArcBins - 1, static_cast<int>(geometry.parameter(points[i].x, points[i].y) /
                                                                          (2 * kPi) * FieldEllipse::kArcBins));
    e.arc_bins |= std::uint64_t{1} << bin;
  }
  e.rms_px = count ? std::sqrt(sum / static_cast<double>(count)) : 0;
  e.points = static_cast<int>(count);
}

void find_intersections(const std::vector<RobustSegment>& segments, const FeatureParams& params,
                        std::vector<FieldIntersection>& out) {
  out.clear();
  const std::size_t n = std::min(segments.size(), static_cast<std::size_t>(params.max_segments));
  const double min_sin = std::sin(params.intersection_min_angle_deg * kPi / 180);
  const double gap = params.intersection_gap_px;
  for (std::size_t i = 0; i < n; ++i) {
    if (segments[i].circle >= 0) continue;
    const SegmentLine a = line_of(segments[i]);
    if (a.length <= 0) continue;
    for (std::size_t j = i + 1; j < n; ++j) {
      if (segments[j].circle >= 0) continue;
      const SegmentLine b = line_of(segments[j]);
      if (b.length <= 0) continue;
      const double sine = a.ux * b.uy - a.uy * b.ux;
      if (std::abs(sine) < min_sin) continue;  // near-parallel: the meeting point is ill-defined
      const double ox = b.x0 - a.x0, oy = b.y0 - a.y0;
      const double ta = (ox * b.uy - oy * b.ux) / sine, tb = (ox * a.uy - oy * a.ux) / sine;
      const double beyond_a = std::max({0.0, -ta, ta - a.length}), beyond_b = std::max({0.0, -tb, tb - b.length});
      if (beyond_a > gap || beyond_b > gap) continue;
      const bool a_ends = ta <= gap || ta >= a.length - gap, b_ends = tb <= gap || tb >= b.length - gap;
      FieldIntersection x;
      x.at = {a.x0 + ta * a.ux, a.y0 + ta * a.uy};
      x.first = static_cast<int>(i);
      x.second = static_cast<int>(j);
      x.type = detail::classify_intersection(a_ends, b_ends, x.first, x.second);
      x.angle_deg = std::asin(std::min(1.0, std::abs(sine))) * 180 / kPi;
      // One line split in two pieces meets a crossing line twice at one place: keep the first
      // (the pieces with the most support come first).
      bool duplicate = false;
      for (const FieldIntersection& seen : out) {
        if (std::hypot(seen.at.x - x.at.x, seen.at.y - x.at.y) <= gap) duplicate = true;
      }
      if (duplicate) continue;
      out.push_back(x);
      if (out.size() >= static_cast<std::size_t>(params.max_intersections)) return;
    }
  }
}

void FieldFeatureStage::gather_on_ellipse(const FeatureParams& params, const std::vector<LineCandidate>& candidates,
                                          const FieldEllipse& e) {
  points_.clear();
  members_.clear();
  const double reach = e.semi_major + params.inlier_px;
  const double cos_agree = std::cos(20 * kPi / 180);  // the grouping's own direction tolerance, a bit wider
  const EllipseGeometry geometry(e);
  const double c = geometry.c, s = geometry.s;
  for (std::uint32_t i = 0; i < candidates.size() && points_.size() < static_cast<std::size_t>(params.max_points);
       ++i) {
    if (taken_[i]) continue;
    const LineCandidate& k = candidates[i];
    if (std::abs(k.at.x - e.centre.x) > reach || std::abs(k.at.y - e.centre.y) > reach) continue;
    if (geometry.distance(k.at.x, k.at.y) > params.inlier_px) continue;
    // The tangent at the candidate: perpendicular to the conic's gradient.
    const double u = (k.at.x - e.centre.x) * c + (k.at.y - e.centre.y) * s;
    const double v = -(k.at.x - e.centre.x) * s + (k.at.y - e.centre.y) * c;
    const double gu = u / (e.semi_major * e.semi_major), gv = v / (e.semi_minor * e.semi_minor);
    const double gx = gu * c - gv * s, gy = gu * s + gv * c, g = std::hypot(gx, gy);
    if (g <= 0 || std::abs(k.dx * -gy + k.dy * gx) / g < cos_agree) continue;
    points_.push_back(k.at);
    members_.push_back(i);
  }
}

double FieldFeatureStage::points_rms(const FieldEllipse& e) const {
  double sum = 0;
  const EllipseGeometry geometry(e);
  for (const SubpixelPoint& p : points_) {
    const double d = geometry.distance(p.x, p.y);
    sum += d * d;
  }
  return points_.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(points_.size()));
}

void FieldFeatureStage::append_segment_candidates(const FeatureParams& params, const RobustResult& result,
                                                  std::size_t index, std::vector<SubpixelPoint>& points,
                                                  std::vector<std::uint32_t>& members) const {
  const SegmentLine line = line_of(result.segments[index]);
  for (std::uint32_t i = 0; i < result.candidates.size() && points.size() < static_cast<std::size_t>(params.max_points);
       ++i) {
    if (taken_[i]) continue;
    const SubpixelPoint& at = result.candidates[i].at;
    if (!near_segment(line, at, params.chord_px)) continue;
    points.push_back(at);
    members.push_back(i);
  }
}

void FieldFeatureStage::grow_by_segments(const FeatureParams& params, const RobustResult& result, std::size_t n,
                                         double diagonal, FieldEllipse& ellipse) {
  if (params.grow_gate_fraction <= 0) return;
  // The chains' segments are in already.
  in_hypothesis_.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int chain = segment_chain_[i];
    if (result.segments[i].circle >= 0 || (chain >= 0 && chain_used_[static_cast<std::size_t>(chain)]))
      in_hypothesis_[i] = 1;
  }
  for (int tried = 0; tried < params.max_grow_segments; ++tried) {
    if (ellipse.semi_major > params.max_axis_fraction * diagonal) return;
    const EllipseGeometry geometry(ellipse);
    const double gate = params.grow_gate_fraction * ellipse.semi_minor + params.chord_px;
    std::size_t nearest = n;
    double nearest_distance = gate;
    for (std::size_t i = 0; i < n; ++i) {
      if (in_hypothesis_[i]) continue;
      const RobustSegment& s = result.segments[i];
      const double distance = std::max({geometry.distance(s.start.x, s.start.y), geometry.distance(s.end.x, s.end.y),
                                        geometry.distance((s.start.x + s.end.x) / 2, (s.start.y + s.end.y) / 2)});
      if (distance <= nearest_distance) nearest_distance = distance, nearest = i;
    }
    if (nearest == n) return;
    in_hypothesis_[nearest] = 1;
    const std::size_t before = points_.size();
    append_segment_candidates(params, result, nearest, points_, members_);
    FieldEllipse joint;
    if (points_.size() > before && fit_ellipse(points_.data(), points_.size(), joint) &&
        points_rms(joint) <= params.max_rms_px) {
      ellipse = joint;
    } else {
      points_.resize(before);
      members_.resize(before);
    }
  }
}

void FieldFeatureStage::find_ellipses(const FeatureParams& params, RobustResult& result) {
  std::vector<RobustSegment>& segments = result.segments;
  const std::vector<LineCandidate>& candidates = result.candidates;
  const std::size_t n = std::min(segments.size(), static_cast<std::size_t>(params.max_segments));
  const double turn_min = params.chain_turn_min_deg * kPi / 180, turn_max = params.chain_turn_max_deg * kPi / 180;
  const double diagonal = std::hypot(result.width, result.height);
  // Each segment end's best continuation: the nearest end of another segment within the gap where
  // the direction turns by a plausible amount (arriving along one, leaving along the other).
  neighbour_.assign(2 * n, End{});
  for (std::size_t i = 0; i < n; ++i) {
    for (int ei = 0; ei < 2; ++ei) {
      const RobustSegment& a = segments[i];
      const SubpixelPoint& at = end_point(a, ei);
      const SubpixelPoint& from = end_point(a, 1 - ei);
      double best = params.chain_gap_px * params.chain_gap_px;  // squared distances
      for (std::size_t j = 0; j < n; ++j) {
        if (j == i) continue;
        for (int ej = 0; ej < 2; ++ej) {
          const RobustSegment& b = segments[j];
          const SubpixelPoint& to = end_point(b, ej);
          const double distance = (to.x - at.x) * (to.x - at.x) + (to.y - at.y) * (to.y - at.y);
          if (distance > best) continue;
          const SubpixelPoint& away = end_point(b, 1 - ej);
          const double ax = at.x - from.x, ay = at.y - from.y, bx = away.x - to.x, by = away.y - to.y;
          const double turn = std::atan2(std::abs(ax * by - ay * bx), ax * bx + ay * by);
          if (turn < turn_min || turn > turn_max) continue;
          best = distance;
          neighbour_[2 * i + static_cast<std::size_t>(ei)] = {static_cast<int>(j), ej};
        }
      }
    }
  }
  // Only mutual best continuations link.
  for (std::size_t k = 0; k < 2 * n; ++k) {
    const End other = neighbour_[k];
    if (other.segment < 0) continue;
    const End back = neighbour_[2 * static_cast<std::size_t>(other.segment) + static_cast<std::size_t>(other.end)];
    if (back.segment != static_cast<int>(k / 2) || back.end != static_cast<int>(k % 2)) neighbour_[k] = End{};
  }

  visited_.assign(n, 0);
  segment_chain_.assign(n, -1);
  taken_.assign(candidates.size(), 0);
  ellipse_members_.clear();
  ellipse_begin_[0] = 0;
  chain_points_.clear();
  chain_members_.clear();
  chain_begin_.assign(1, 0);
  for (std::size_t seed = 0; seed < n && chain_begin_.size() <= static_cast<std::size_t>(params.max_chains); ++seed) {
    if (visited_[seed] || segments[seed].circle >= 0) continue;
    if (neighbour_[2 * seed].segment < 0 && neighbour_[2 * seed + 1].segment < 0) continue;
    // Walk back from the seed to one end of its chain (or around a closed one), then forward.
    int first = static_cast<int>(seed), leave = 1;  // the chain leaves `first` through end `leave`
    for (std::size_t steps = 0; steps < n; ++steps) {
      const End previous = neighbour_[2 * static_cast<std::size_t>(first) + static_cast<std::size_t>(1 - leave)];
      if (previous.segment < 0 || previous.segment == static_cast<int>(seed)) break;
      first = previous.segment;
      leave = previous.end;
    }
    chain_.clear();
    chain_end_.clear();
    for (int at = first, out = leave; at >= 0 && chain_.size() < n;) {
      if (visited_[static_cast<std::size_t>(at)]) break;
      visited_[static_cast<std::size_t>(at)] = 1;
      chain_.push_back(at);
      chain_end_.push_back(static_cast<std::uint8_t>(out));
      const End next = neighbour_[2 * static_cast<std::size_t>(at) + static_cast<std::size_t>(out)];
      at = next.segment;
      out = 1 - next.end;
    }
    if (chain_.size() < static_cast<std::size_t>(params.chain_min_segments)) continue;
    // A convex curve turns one way: the chain's turns must share a sign, and add up to the spread.
    double total_turn = 0;
    int sign = 0;
    bool convex = true;
    for (std::size_t k = 0; k + 1 < chain_.size(); ++k) {
      const RobustSegment& a = segments[static_cast<std::size_t>(chain_[k])];
      const RobustSegment& b = segments[static_cast<std::size_t>(chain_[k + 1])];
      const int ea = chain_end_[k], eb = chain_end_[k + 1];
      const double ax = end_point(a, ea).x - end_point(a, 1 - ea).x, ay = end_point(a, ea).y - end_point(a, 1 - ea).y;
      const double bx = end_point(b, eb).x - end_point(b, 1 - eb).x, by = end_point(b, eb).y - end_point(b, 1 - eb).y;
      const double turn = std::atan2(ax * by - ay * bx, ax * bx + ay * by);
      const int s = turn > 0 ? 1 : -1;
      if (sign != 0 && s != sign) convex = false;
      sign = s;
      total_turn += std::abs(turn);
    }
    if (!convex || total_turn < params.chain_spread_min_deg * kPi / 180) continue;
    // The chain's own candidates: within chord_px of one of its segments.
    const std::size_t chain_start = chain_points_.size();
    for (std::uint32_t i = 0;
         i < candidates.size() && chain_points_.size() - chain_start < static_cast<std::size_t>(params.max_points);
         ++i) {
      const LineCandidate& k = candidates[i];
      for (int index : chain_) {
        if (!near_segment(line_of(segments[static_cast<std::size_t>(index)]), k.at, params.chord_px)) continue;
        chain_points_.push_back(k.at);
        chain_members_.push_back(i);
        break;
      }
    }
    for (int index : chain_)
      segment_chain_[static_cast<std::size_t>(index)] = static_cast<int>(chain_begin_.size() - 1);
    chain_begin_.push_back(chain_points_.size());
  }

  // Hypotheses, the chain with the most candidates first: fitted with every other chain that the
  // joint fit keeps within max_rms_px (a far circle's near and far sides are two chains, each too
  // flat to fix the ellipse alone), then refitted on every free candidate near the fit.
  const std::size_t chains = chain_begin_.size() - 1;
  chain_used_.assign(chains, 0);
  const auto chain_size = [&](std::size_t c) { return chain_begin_[c + 1] - chain_begin_[c]; };
  const auto append_chain = [&](std::size_t c) {
    for (std::size_t k = chain_begin_[c]; k < chain_begin_[c + 1]; ++k) {
      if (points_.size() >= static_cast<std::size_t>(params.max_points)) return;
      if (taken_[chain_members_[k]]) continue;
      points_.push_back(chain_points_[k]);
      members_.push_back(chain_members_[k]);
    }
  };
  for (std::size_t attempt = 0; attempt < chains; ++attempt) {
    std::size_t seed_chain = chains;
    for (std::size_t c = 0; c < chains; ++c) {
      if (!chain_used_[c] && (seed_chain == chains || chain_size(c) > chain_size(seed_chain))) seed_chain = c;
    }
    if (seed_chain == chains) break;
    chain_used_[seed_chain] = 1;
    points_.clear();
    members_.clear();
    append_chain(seed_chain);
    if (points_.size() < static_cast<std::size_t>(params.min_points) / 2) continue;  // mostly on an earlier ellipse
    for (bool grown = true; grown;) {
      grown = false;
      for (std::size_t c = 0; c < chains; ++c) {
        if (chain_used_[c]) continue;
        const std::size_t before = points_.size();
        append_chain(c);
        FieldEllipse joint;
        if (points_.size() > before && fit_ellipse(points_.data(), points_.size(), joint) &&
            points_rms(joint) <= params.max_rms_px) {
          chain_used_[c] = 1;
          grown = true;
        } else {
          points_.resize(before);
          members_.resize(before);
        }
      }
    }
    FieldEllipse ellipse;
    if (!fit_ellipse(points_.data(), points_.size(), ellipse)) continue;
    // A chain over a short arc fixes the ellipse poorly, and the refit below only gathers near
    // that fit: the single chords near it, nearest first, extend it where no chain reaches.
    grow_by_segments(params, result, n, diagonal, ellipse);
    // Refit on every free candidate near the fit (twice: the chain's chords miss the arc's ends).
    bool fitted = true;
    for (int round = 0; round < 2 && fitted; ++round) {
      if (ellipse.semi_major > params.max_axis_fraction * diagonal) break;
      gather_on_ellipse(params, candidates, ellipse);
      fitted = fit_ellipse(points_.data(), points_.size(), ellipse);
    }
    if (!fitted) continue;
    gather_on_ellipse(params, candidates, ellipse);
    measure_ellipse(points_.data(), points_.size(), ellipse);
    if (ellipse.points < params.min_points || ellipse.rms_px > params.max_rms_px ||
        ellipse.coverage() < params.min_coverage || ellipse.semi_minor < 2 ||
        ellipse.semi_major > params.max_axis_ratio * ellipse.semi_minor ||
        ellipse.semi_major > params.max_axis_fraction * diagonal) {
      continue;
    }
    const int index = static_cast<int>(result.features.ellipses.size());
    for (std::uint32_t i : members_) taken_[i] = 1;
    ellipse_members_.insert(ellipse_members_.end(), members_.begin(), members_.end());
    ellipse_begin_[static_cast<std::size_t>(index) + 1] = ellipse_members_.size();
    // Chords: every segment whose ends and middle lie on the ellipse (the chain's and any other).
    const EllipseGeometry geometry(ellipse);
    for (std::size_t i = 0; i < n; ++i) {
      RobustSegment& segment = segments[i];
      if (segment.circle >= 0) continue;
      const double mx = (segment.start.x + segment.end.x) / 2, my = (segment.start.y + segment.end.y) / 2;
      if (geometry.distance(segment.start.x, segment.start.y) <= params.chord_px &&
          geometry.distance(segment.end.x, segment.end.y) <= params.chord_px &&
          geometry.distance(mx, my) <= params.chord_px) {
        segment.circle = index;
        ++ellipse.chords;
      }
    }
    result.features.ellipses.push_back(ellipse);
    if (result.features.ellipses.size() >= static_cast<std::size_t>(params.max_ellipses)) break;
  }
  // Best first: most candidates (an insertion sort of at most kMaxEllipses; chords follow their ellipse).
  std::vector<FieldEllipse>& found = result.features.ellipses;
  for (std::size_t k = 0; k < found.size(); ++k) found_order_[k] = static_cast<int>(k);
  if (found.size() > 1) {
    std::array<int, kMaxEllipses> order{}, rank{};
    for (std::size_t k = 0; k < found.size(); ++k) {
      std::size_t j = k;
      for (; j > 0 && found[static_cast<std::size_t>(order[j - 1])].points < found[k].points; --j)
        order[j] = order[j - 1];
      order[j] = static_cast<int>(k);
    }
    std::array<FieldEllipse, kMaxEllipses> sorted{};
    for (std::size_t r = 0; r < found.size(); ++r) {
      rank[static_cast<std::size_t>(order[r])] = static_cast<int>(r);
      sorted[r] = found[static_cast<std::size_t>(order[r])];
    }
    std::copy(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(found.size()), found.begin());
    std::copy(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(found.size()), found_order_.begin());
    for (std::size_t k = 0; k < n; ++k) {
      if (segments[k].circle >= 0) segments[k].circle = rank[static_cast<std::size_t>(segments[k].circle)];
    }
  }
}

namespace {
// The length of the arc from t0 to t1 (t1 >= t0), as chords of at most 5 degrees of t.
double arc_length(const EllipseGeometry& e, double t0, double t1) {
  const int steps = std::clamp(static_cast<int>(std::ceil((t1 - t0) / (kPi / 36))), 1, 72);
  double length = 0;
  SubpixelPoint from = e.point(t0);
  for (int k = 1; k <= steps; ++k) {
    const SubpixelPoint to = e.point(t0 + (t1 - t0) * k / steps);
    length += std::hypot(to.x - from.x, to.y - from.y);
    from = to;
  }
  return length;
}

// How far the chord between the points at t0 and t1 strays from the arc: the arc's point halfway
// (in t) from the chord, or the chord's middle from the ellipse (ellipse_distance, which the
// pieces are judged by), whichever is larger.
double sagitta(const EllipseGeometry& e, double t0, double t1) {
  const SubpixelPoint a = e.point(t0), b = e.point(t1), m = e.point((t0 + t1) / 2);
  const double dx = b.x - a.x, dy = b.y - a.y, length = std::hypot(dx, dy);
  if (!(length > 0)) return std::hypot(m.x - a.x, m.y - a.y);
  return std::max(std::abs((m.x - a.x) * -dy + (m.y - a.y) * dx) / length,
                  e.distance((a.x + b.x) / 2, (a.y + b.y) / 2));
}

// The parametric angle `length` px of arc beyond t (direction +1 or -1), in steps of at most
// 2.5 degrees of t (a first-order step overshoots at the tips of a thin ellipse), to within
// kWalkTolerancePx (a chord is a little shorter than its arc, so what is left shrinks fast but
// would never reach 0).
constexpr double kWalkTolerancePx = 0.01;
double walk_arc(const EllipseGeometry& e, double t, double length, int direction) {
  for (int step = 0; step < 144 && length > kWalkTolerancePx; ++step) {
    const double dt = std::min(kPi / 72, length / std::max(e.speed(t), 1e-9));
    const double next = t + direction * dt;
    const SubpixelPoint a = e.point(t), b = e.point(next);
    length -= std::hypot(b.x - a.x, b.y - a.y);
    t = next;
  }
  return t;
}

}  // namespace

// One ellipse's pieces, appended to pieces_: its candidates by t, cut into runs at the gaps along
// the arc wider than arc_gap_px (the widest gap is where the walk round the ellipse starts; with
// none, the run is the closed ellipse), each run's ends extended along the arc, then walked in
// pieces as long as the curvature allows for arc_sagitta_px. False if more than `budget` pieces
// would be needed (the ellipse keeps its chords).
bool FieldFeatureStage::arc_pieces_of(const FeatureParams& params, const RobustResult& result, std::size_t r,
                                      std::size_t budget) {
  const FieldEllipse& ellipse = result.features.ellipses[r];
  const EllipseGeometry e(ellipse);
  const std::size_t found = static_cast<std::size_t>(found_order_[r]);
  arc_.clear();
  for (std::size_t m = ellipse_begin_[found]; m < ellipse_begin_[found + 1]; ++m) {
    const LineCandidate& c = result.candidates[ellipse_members_[m]];
    const double t = e.parameter(c.at.x, c.at.y);
    arc_.push_back({t, c.width, e.point(t)});
  }
  const std::size_t n = arc_.size();
  if (n < 2) return false;
  std::sort(arc_.begin(), arc_.end(), [](const ArcSample& a, const ArcSample& b) { return a.t < b.t; });
  // gaps_[i]: the arc from sample i to the next (the last to the first, round the wrap).
  gaps_.resize(n);
  std::size_t widest = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = i + 1 < n ? i + 1 : 0;
    const double next = j > 0 ? arc_[j].t : arc_[0].t + 2 * kPi;
    // Neighbours within 5 degrees of t: the chord between their points on the ellipse is the arc.
    gaps_[i] = next - arc_[i].t <= kPi / 36
                   ? std::hypot(arc_[j].on_arc.x - arc_[i].on_arc.x, arc_[j].on_arc.y - arc_[i].on_arc.y)
                   : arc_length(e, arc_[i].t, next);
    if (gaps_[i] > gaps_[widest]) widest = i;
  }
  const bool closed = gaps_[widest] <= params.arc_gap_px;
  // Unwrapped: the walk starts after the widest gap, and t grows along it.
  const std::size_t first = (widest + 1) % n;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = (first + k) % n;
    if (i < first) arc_[i].t += 2 * kPi;
  }
  const double right = result.width - 1, bottom = result.height - 1;
  const std::size_t before = pieces_.size();
  std::size_t run_begin = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = (first + k) % n;
    if (k + 1 < n && gaps_[i] <= params.arc_gap_px) continue;
    const std::size_t run_size = k - run_begin + 1;
    const std::size_t a = (first + run_begin) % n;
    run_begin = k + 1;
    if (run_size < 2 && !closed) continue;
    double t0 = arc_[a].t, t1 = arc_[i].t;
    if (closed) {
      t1 = t0 + 2 * kPi;
    } else {
      t0 = walk_arc(e, t0, params.arc_extend_px, -1);
      t1 = std::min(walk_arc(e, t1, params.arc_extend_px, +1), t0 + 2 * kPi);
    }
    widths_.clear();
    for (std::size_t m = 0; m < run_size; ++m) widths_.push_back(arc_[(a + m) % n].width);
    std::nth_element(widths_.begin(), widths_.begin() + static_cast<std::ptrdiff_t>(widths_.size() / 2), widths_.end());
    const double width = widths_[widths_.size() / 2];
    std::size_t m = 0;  // the run's samples, walked along with the pieces
    // Pieces wholly outside the image are not kept, so the steps are capped as well as the pieces.
    std::size_t steps = 0;
    for (double ta = t0; ta < t1; ++steps) {
      if (pieces_.size() - before >= budget || steps > 2 * budget + kMaxArcStepsOutside) return false;
      // As long as the curvature allows (sagitta ~ L^2 / (8 rho)), checked and halved if not.
      const double rho = std::min(e.curvature_radius(ta), e.curvature_radius(std::min(t1, ta + kPi / 36)));
      double tb = std::min(t1, ta + std::sqrt(8 * rho * params.arc_sagitta_px) / std::max(e.speed(ta), 1e-9));
      for (int halving = 0; halving < 16 && sagitta(e, ta, tb) > params.arc_sagitta_px; ++halving) tb = (ta + tb) / 2;
      if (!(tb > ta)) break;  // no progress (rounding): the run ends here
      int support = 0;
      for (; m < run_size && (arc_[(a + m) % n].t < tb || tb >= t1); ++m) ++support;
      SubpixelPoint from = e.point(ta), to = e.point(tb);
      ta = tb;
      if (!clip_segment(from, to, right, bottom) || std::hypot(to.x - from.x, to.y - from.y) < 1) continue;
      RobustSegment piece;
      piece.start = from;
      piece.end = to;
      piece.width = width;
      piece.support = support;
      piece.confidence =
          (1 - std::exp(-support / kArcConfidenceSupport)) * std::exp(-ellipse.rms_px / kArcConfidenceRmsPx);
      piece.circle = static_cast<int>(r);
      pieces_.push_back(piece);
    }
  }
  return pieces_.size() > before;  // none (every run a single candidate): the chords stay
}

void FieldFeatureStage::replace_chords_by_arcs(const FeatureParams& params, RobustResult& result) {
  std::vector<FieldEllipse>& ellipses = result.features.ellipses;
  std::vector<RobustSegment>& segments = result.segments;
  if (!params.arc_pieces || ellipses.empty()) return;
  // The best ellipse first: each takes its pieces from what is left of max_arc_pieces, or, if
  // they do not fit, keeps its chords.
  pieces_.clear();
  std::array<bool, kMaxEllipses> replaced{};
  std::size_t budget = static_cast<std::size_t>(params.max_arc_pieces);
  for (std::size_t r = 0; r < ellipses.size(); ++r) {
    const std::size_t before = pieces_.size();
    replaced[r] = arc_pieces_of(params, result, r, budget);
    if (!replaced[r]) pieces_.resize(before);
    budget -= pieces_.size() - before;
  }
  segments.erase(std::remove_if(segments.begin(), segments.end(),
                                [&](const RobustSegment& s) {
                                  return s.circle >= 0 && replaced[static_cast<std::size_t>(s.circle)];
                                }),
                 segments.end());
  for (std::size_t r = 0; r < ellipses.size(); ++r) {
    if (replaced[r]) ellipses[r].chords = 0;
  }
  const std::size_t straight = segments.size();
  for (const RobustSegment& piece : pieces_) {
    segments.push_back(piece);
    ++ellipses[static_cast<std::size_t>(piece.circle)].chords;
  }
  // By support, highest first, as the grouping leaves them: the pieces (after the other
  // segments) are inserted in order, ties keeping theirs.
  insert_by_support(segments, straight);
}

// Timed by the detector (RobustStage::features).
void FieldFeatureStage::run(const FeatureParams& params, RobustResult& result) {
  result.features.clear();
  for (RobustSegment& segment : result.segments) segment.circle = -1;
  if (params.enabled) {
    find_ellipses(params, result);
    replace_chords_by_arcs(params, result);
    find_intersections(result.segments, params, result.features.intersections);
  }
}

}  // namespace robust

}  // namespace fieldline
