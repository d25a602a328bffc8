#include "fieldline/truth/feature_scoring.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace fieldline {

namespace {
double ratio(double part, double whole) { return whole > 0 ? part / whole : std::numeric_limits<double>::quiet_NaN(); }
}  // namespace

double FeatureScore::intersection_precision() const {
  return ratio(intersection_hits, detected_intersections - ignored_intersections);
}
double FeatureScore::intersection_recall() const { return ratio(intersection_hits, true_intersections); }
double FeatureScore::intersection_error() const { return ratio(intersection_error_sum, intersection_hits); }
double FeatureScore::ellipse_precision() const { return ratio(ellipse_hits, detected_ellipses - ignored_ellipses); }
double FeatureScore::ellipse_recall() const { return ratio(ellipse_hits, true_ellipses); }
double FeatureScore::centre_error() const { return ratio(centre_error_sum, ellipse_hits); }
double FeatureScore::axis_error() const { return ratio(axis_error_sum, ellipse_hits); }

FeatureScore& FeatureScore::operator+=(const FeatureScore& o) {
  true_intersections += o.true_intersections;
  detected_intersections += o.detected_intersections;
  intersection_hits += o.intersection_hits;
  wrong_type += o.wrong_type;
  ignored_intersections += o.ignored_intersections;
  intersection_error_sum += o.intersection_error_sum;
  true_ellipses += o.true_ellipses;
  detected_ellipses += o.detected_ellipses;
  ellipse_hits += o.ellipse_hits;
  ignored_ellipses += o.ignored_ellipses;
  centre_error_sum += o.centre_error_sum;
  axis_error_sum += o.axis_error_sum;
  return *this;
}

FeatureScore score_features(const GroundTruth& truth, const FieldFeatures& detected, const FeatureScoreParams& params) {
  FeatureScore score;
  const std::vector<TruthIntersection>& true_x = truth.features.intersections;
  for (const TruthIntersection& t : true_x) score.true_intersections += t.complete ? 1 : 0;
  score.detected_intersections = static_cast<int>(detected.intersections.size());
  // Greedy matching, nearest pairs first (a few dozen of each: the quadratic pair list is small).
  const double radius = params.radius_fraction * truth.width;
  struct Pair {
    double distance;
    std::size_t detection, truth;
  };
  std::vector<Pair> pairs;
  for (std::size_t d = 0; d < detected.intersections.size(); ++d) {
    for (std::size_t t = 0; t < true_x.size(); ++t) {
      const double distance =
          std::hypot(detected.intersections[d].at.x - true_x[t].u, detected.intersections[d].at.y - true_x[t].v);
      if (distance <= radius) pairs.push_back({distance, d, t});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.distance != b.distance ? a.distance < b.distance
                                    : (a.detection != b.detection ? a.detection < b.detection : a.truth < b.truth);
  });
  std::vector<char> detection_done(detected.intersections.size(), 0), truth_done(true_x.size(), 0);
  for (const Pair& p : pairs) {
    if (detection_done[p.detection] || truth_done[p.truth]) continue;
    detection_done[p.detection] = truth_done[p.truth] = 1;
    const TruthIntersection& t = true_x[p.truth];
    if (!t.complete) {
      ++score.ignored_intersections;
    } else if (t.type == detected.intersections[p.detection].type) {
      ++score.intersection_hits;
      score.intersection_error_sum += p.distance;
    } else {
      ++score.wrong_type;
    }
  }

  const std::vector<TruthEllipse>& true_e = truth.features.ellipses;
  const auto required = [&](const TruthEllipse& t) {
    return t.visible_fraction >= params.min_visible_fraction &&
           t.ellipse.semi_minor >= params.min_minor_fraction * truth.width &&
           t.ellipse.semi_major <= params.max_major_fraction * std::hypot(truth.width, truth.height);
  };
  for (const TruthEllipse& t : true_e) score.true_ellipses += required(t) ? 1 : 0;
  score.detected_ellipses = static_cast<int>(detected.ellipses.size());
  std::vector<char> ellipse_done(true_e.size(), 0);
  for (const FieldEllipse& d : detected.ellipses) {
    std::size_t best = true_e.size();
    double best_distance = std::numeric_limits<double>::infinity();
    for (std::size_t t = 0; t < true_e.size(); ++t) {
      if (ellipse_done[t]) continue;
      const FieldEllipse& e = true_e[t].ellipse;
      const double distance = std::hypot(d.centre.x - e.centre.x, d.centre.y - e.centre.y);
      if (distance > params.centre_fraction * e.semi_major) continue;
      if (std::abs(d.semi_major - e.semi_major) > params.axis_tolerance * e.semi_major ||
          std::abs(d.semi_minor - e.semi_minor) > params.axis_tolerance * e.semi_minor)
        continue;
      if (distance < best_distance) best_distance = distance, best = t;
    }
    if (best == true_e.size()) continue;
    ellipse_done[best] = 1;
    const FieldEllipse& e = true_e[best].ellipse;
    if (!required(true_e[best])) {
      ++score.ignored_ellipses;
      continue;
    }
    ++score.ellipse_hits;
    score.centre_error_sum += best_distance;
    score.axis_error_sum += (std::abs(d.semi_major - e.semi_major) + std::abs(d.semi_minor - e.semi_minor)) / 2;
  }
  return score;
}

}  // namespace fieldline
