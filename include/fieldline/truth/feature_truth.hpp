#pragma once
// The field features a rendered scene shows: the visible intersections of the field's straight
// lines and the image ellipses of its circle and arcs, from the field model projected through the
// scene's camera (the truth that robust mode's features, fieldline/field_features.hpp, are scored
// against).

#include <functional>
#include <string>
#include <vector>

#include "fieldline/field_features.hpp"
#include "fieldline/truth/scene.hpp"

namespace fieldline {

/// Where two of the field's lines meet, as the image shows it.
struct TruthIntersection {
  double u = 0, v = 0;  ///< pixels
  IntersectionType type = IntersectionType::l_corner;
  std::string first, second;  ///< the lines' names; for a T, `first` is the stem (the line that ends)
  /// Every arm (kTruthArmLength metres of each line away from the junction, or the whole line if
  /// shorter) is visible, unoccluded and at least kTruthArmPixels long in the image: a detector
  /// should find it. Otherwise only the junction is visible: finding it is neither required nor false.
  /// Where an arc meets a line (`first` or `second` names the arc) it is never complete.
  bool complete = false;
};

/// A painted circle or arc's image: the ellipse that its whole circle projects to.
struct TruthEllipse {
  std::string arc;  ///< the arc's name, e.g. "centre circle"
  /// Fitted to the projections of 360 points of the whole circle: exact for a camera without
  /// distortion (a circle on the ground projects to a conic), the best ellipse otherwise.
  FieldEllipse ellipse;
  double visible_fraction = 0;  ///< share of the arc's length that is visible and unoccluded
};

struct FeatureTruth {
  std::vector<TruthIntersection> intersections;
  std::vector<TruthEllipse> ellipses;  ///< only arcs whose whole circle is in front of the camera and partly visible
};

inline constexpr double kTruthArmLength = 0.3;  ///< metres
inline constexpr double kTruthArmPixels = 8;    ///< pixels
/// Lines shorter than this (a penalty mark's cross) make no intersections.
inline constexpr double kTruthMinLineLength = 0.5;  ///< metres

/// The features of `scene`; `occluded(p)` says whether something stands between the camera and
/// the ground point p (the renderer's own test). Called by ground_truth().
FeatureTruth feature_truth(const Scene& scene, const std::function<bool(const FieldPoint&)>& occluded);

}  // namespace fieldline
