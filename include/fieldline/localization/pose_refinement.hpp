#pragma once
// Single-frame pose refinement: the robot pose (x, y, theta) that puts a frame's ground
// observations onto the field's lines, by Levenberg-Marquardt on the distance map with analytic
// Jacobians and an M-estimator that caps the pull of outliers (Tribots' error
// 1 - c^2 / (c^2 + e^2), iteratively reweighted), from a start pose and an optional prior.
//
// The covariance is the inverse of the information the observations carry (plus the prior's).
// One straight line constrains only the pose across it and the heading: along the line the
// information is zero, so the covariance there is the prior's (or, without a prior, the weak
// default prior's hundreds of metres), never a confident wrong pose.

#include <vector>

#include "fieldline/geometry/camera.hpp"
#include "fieldline/geometry/odometry.hpp"
#include "fieldline/localization/distance_map.hpp"
#include "fieldline/localization/observations.hpp"

namespace fieldline {

struct RefinementParams {
  /// The M-estimator's scale c, metres: an observation e metres from the nearest line weighs
  /// (c^2 / (c^2 + e^2))^2 of an exact one. Iterations start at robust_scale_start and halve
  /// down to robust_scale (a wide basin first, then outliers shut out).
  double robust_scale = 0.15;
  double robust_scale_start = 1.0;
  int max_iterations = 30;       ///< cap per refinement (1..200)
  double step_tolerance = 1e-4;  ///< stop when the step is below this (metres and radians)
  /// An observation counts towards quality as c^2 / (c^2 + e^2) with c = max(quality_scale,
  /// 2 sigma): quality is 1 when every point lies on a line, near 0 when none does.
  double quality_scale = 0.1;
  int min_observations = 6;  ///< fewer: no update, the estimate is the prior
  /// Used when no prior is given, so that a direction the observations leave open gets this
  /// standard deviation instead of a singular matrix.
  double weak_prior_position_sigma = 100;  ///< metres
  double weak_prior_heading_sigma = 100;   ///< radians
};

/// Throws std::invalid_argument naming the field.
void validate(const RefinementParams& params);

/// 3x3 over (x, y, theta), row-major; metres and radians.
using PoseCovariance = Matrix3;

struct PosePrior {
  RobotPose pose;
  PoseCovariance covariance{};
};

struct PoseEstimate {
  RobotPose pose;
  PoseCovariance covariance{};
  double quality = 0;    ///< in [0, 1], see RefinementParams::quality_scale
  int observations = 0;  ///< used in the fit
  int inliers = 0;       ///< within 2 sigma (and at least quality_scale) of a line at the end
  int iterations = 0;
  bool updated = false;  ///< false when there were too few observations (pose = prior or start)
};

/// One observation's residual (its offset from the nearest line, field frame) at a pose, and the
/// residual's Jacobian with respect to (x, y, theta), row-major 2x3.
struct ObservationResidual {
  double x = 0, y = 0;
  double jacobian[6] = {};
};
ObservationResidual observation_residual(const FieldDistanceMap& map, const RobotPose& pose,
                                         const FieldPoint& robot_point);

/// The field's point symmetry: the same lines seen from (-x, -y, theta + pi).
RobotPose mirrored(const RobotPose& pose);
/// The estimate's mirror image: the pose mirrored, the covariance's x-theta and y-theta terms
/// negated (x and y change sign, theta only shifts).
PoseEstimate mirrored(const PoseEstimate& estimate);

class PoseRefiner {
 public:
  /// Keeps a reference to `map`, which must outlive the refiner. Throws for bad params.
  PoseRefiner(const FieldDistanceMap& map, const RefinementParams& params = {});

  /// Allocates nothing.
  PoseEstimate refine(const std::vector<GroundObservation>& observations, const RobotPose& start,
                      const PosePrior* prior = nullptr) const;

  /// Quality of a pose without moving it (see RefinementParams::quality_scale).
  double quality(const std::vector<GroundObservation>& observations, const RobotPose& pose) const;

  const RefinementParams& params() const { return params_; }
  const FieldDistanceMap& map() const { return map_; }

 private:
  const FieldDistanceMap& map_;
  RefinementParams params_;
};

}  // namespace fieldline
