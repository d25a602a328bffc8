#pragma once
// Scoring detected field features (fieldline/field_features.hpp) against a rendered scene's
// feature truth (fieldline/truth/feature_truth.hpp).
//
//  - intersections: a detection matches the nearest unmatched true intersection within
//    radius_fraction x the image width (greedy, nearest pairs first). Matching a complete true
//    intersection of the same type is a hit; of another type, a wrong type (counted false); an
//    incomplete one (only its junction visible) is ignored either way. Precision = hits /
//    (detections - ignored), recall = hits / complete true intersections.
//  - ellipses: a true ellipse is required when visible_fraction >= min_visible_fraction and its
//    semi-minor axis is at least min_minor_fraction x the image width (a far arc seen edge-on is
//    a thin sliver, not an ellipse anyone can fit) and its semi-major axis at most
//    max_major_fraction x the image diagonal; a
//    detection matches one when the centres are within centre_fraction of its semi-major axis
//    and both semi-axes within axis_tolerance (relative); matching an ellipse that is not
//    required is ignored. Centre and axis errors are averaged over the matches.
//
// Totals are kept beside the ratios, so that suites add up.

#include "fieldline/field_features.hpp"
#include "fieldline/truth/renderer.hpp"

namespace fieldline {

struct FeatureScoreParams {
  double radius_fraction = 0.025;  ///< intersection match radius, of the image width (16 px at 640)
  double min_visible_fraction = 0.3;
  double min_minor_fraction = 0.01;  ///< of the image width (6.4 px at 640)
  /// A circle passing close to the camera images to an ellipse many times the image's size, of
  /// which the image shows a nearly straight piece: required only up to this x the image diagonal.
  double max_major_fraction = 2;
  double centre_fraction = 0.25;
  double axis_tolerance = 0.35;
};

struct FeatureScore {
  int true_intersections = 0;      ///< complete ones (required)
  int detected_intersections = 0;  ///< all detections
  int intersection_hits = 0;
  int wrong_type = 0;  ///< matched a complete one of another type
  int ignored_intersections = 0;
  double intersection_error_sum = 0;  ///< pixels, over hits
  int true_ellipses = 0;              ///< required
  int detected_ellipses = 0;
  int ellipse_hits = 0;
  int ignored_ellipses = 0;
  double centre_error_sum = 0;  ///< pixels, over hits
  double axis_error_sum = 0;    ///< pixels, mean of both semi-axes' errors, over hits

  double intersection_precision() const;  ///< NaN without counted detections
  double intersection_recall() const;     ///< NaN without required truth
  double intersection_error() const;      ///< NaN without hits
  double ellipse_precision() const;
  double ellipse_recall() const;
  double centre_error() const;
  double axis_error() const;
  FeatureScore& operator+=(const FeatureScore& other);
};

FeatureScore score_features(const GroundTruth& truth, const FieldFeatures& detected,
                            const FeatureScoreParams& params = {});

}  // namespace fieldline
