#include "fieldline/localization/pose_refinement.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

#include "localization_math.hpp"

#include "validation.hpp"

namespace fieldline {

using detail::require;

namespace {

double robust_weight(double distance_squared, double scale) {
  const double c2 = scale * scale;
  const double r = c2 / (c2 + distance_squared);
  return r * r;
}

// The robust cost whose IRLS weights are robust_weight: sum of c^2 e^2 / (c^2 + e^2) / sigma^2.
// Its limit c^2 for a residual that overflowed (a point near the double range): inf / inf is NaN.
double robust_cost(double distance_squared, double scale) {
  const double c2 = scale * scale;
  if (distance_squared > 1e300) return c2;
  return c2 * distance_squared / (c2 + distance_squared);
}

// An observation the fit can use: finite coordinates and a sigma of at least a micrometre whose
// information 1 / sigma^2 is positive. The others (NaN or infinite coordinates; a sigma that is
// NaN, infinite, 0 or below a micrometre) are left out of the fit, the quality and the counts: one
// such point would otherwise turn the pose, covariance and quality into NaN, and a tracker's prior
// with them for good. (An information above 1e12, from sigma 1e-150 say, overflows the cost's sum
// to infinity, and then every step, however wild, looks no worse.)
bool usable(const GroundObservation& ob) {
  return std::isfinite(ob.point.x) && std::isfinite(ob.point.y) && std::abs(ob.sigma) >= 1e-6 &&
         1 / (ob.sigma * ob.sigma) > 0;
}

int usable_count(const std::vector<GroundObservation>& observations) {
  return static_cast<int>(std::count_if(observations.begin(), observations.end(), usable));
}

}  // namespace

void validate(const RefinementParams& p) {
  require(p.robust_scale >= 0.01 && p.robust_scale <= 5, "refinement.robust_scale", "in 0.01..5 m", p.robust_scale);
  require(p.robust_scale_start >= p.robust_scale && p.robust_scale_start <= 10, "refinement.robust_scale_start",
          "in robust_scale..10 m", p.robust_scale_start);
  require(p.max_iterations >= 1 && p.max_iterations <= 200, "refinement.max_iterations", "in 1..200", p.max_iterations);
  require(p.step_tolerance > 0 && p.step_tolerance <= 0.1, "refinement.step_tolerance", "in (0, 0.1]",
          p.step_tolerance);
  require(p.quality_scale >= 0.01 && p.quality_scale <= 5, "refinement.quality_scale", "in 0.01..5 m", p.quality_scale);
  require(p.min_observations >= 3 && p.min_observations <= 10000, "refinement.min_observations", "in 3..10000",
          p.min_observations);
  require(p.weak_prior_position_sigma >= 1 && p.weak_prior_position_sigma <= 1e4,
          "refinement.weak_prior_position_sigma", "in 1..10000 m", p.weak_prior_position_sigma);
  require(p.weak_prior_heading_sigma >= 1 && p.weak_prior_heading_sigma <= 1e4, "refinement.weak_prior_heading_sigma",
          "in 1..10000 rad", p.weak_prior_heading_sigma);
}

RobotPose mirrored(const RobotPose& pose) {
  constexpr double kPi = 3.14159265358979323846;
  return {-pose.x, -pose.y, wrap_angle(pose.theta + kPi)};
}

PoseEstimate mirrored(const PoseEstimate& estimate) {
  PoseEstimate out = estimate;
  out.pose = mirrored(estimate.pose);
  for (int k = 0; k < 2; ++k) {
    out.covariance[k][2] = -estimate.covariance[k][2];
    out.covariance[2][k] = -estimate.covariance[2][k];
  }
  return out;
}

namespace {

// The residual with the heading's cosine and sine given: the fit evaluates every observation at
// one pose, so they are computed once per pass, not once per observation.
ObservationResidual residual_at(const FieldDistanceMap& map, const RobotPose& pose, double c, double s,
                                const FieldPoint& q) {
  const double px = pose.x + c * q.x - s * q.y, py = pose.y + s * q.x + c * q.y;
  const LineOffset o = map.offset(px, py);
  // d(field point)/d(pose) = [[1, 0, -s qx - c qy], [0, 1, c qx - s qy]]; chain with the map's.
  const double dpx_dtheta = -s * q.x - c * q.y, dpy_dtheta = c * q.x - s * q.y;
  ObservationResidual r;
  r.x = o.x;
  r.y = o.y;
  for (int k = 0; k < 2; ++k) {
    const double a = o.jacobian[2 * k], b = o.jacobian[2 * k + 1];
    r.jacobian[3 * k] = a;
    r.jacobian[3 * k + 1] = b;
    r.jacobian[3 * k + 2] = a * dpx_dtheta + b * dpy_dtheta;
  }
  return r;
}

}  // namespace

ObservationResidual observation_residual(const FieldDistanceMap& map, const RobotPose& pose, const FieldPoint& q) {
  return residual_at(map, pose, std::cos(pose.theta), std::sin(pose.theta), q);
}

PoseRefiner::PoseRefiner(const FieldDistanceMap& map, const RefinementParams& params) : map_(map), params_(params) {
  validate(params);
}

double PoseRefiner::quality(const std::vector<GroundObservation>& observations, const RobotPose& pose) const {
  const int count = usable_count(observations);
  if (count == 0) return 0;
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  double sum = 0;
  for (const GroundObservation& ob : observations) {
    if (!usable(ob)) continue;
    const double d = map_.distance(pose.x + c * ob.point.x - s * ob.point.y, pose.y + s * ob.point.x + c * ob.point.y);
    const double scale = std::max(params_.quality_scale, 2 * ob.sigma);
    sum += scale * scale / (scale * scale + d * d);
  }
  return sum / double(count);
}

PoseEstimate PoseRefiner::refine(const std::vector<GroundObservation>& observations, const RobotPose& start,
                                 const PosePrior* prior) const {
  using detail::Matrix3d;
  using detail::Vector3d;
  Matrix3d prior_information = Matrix3d::Zero();
  Vector3d prior_mean(start.x, start.y, start.theta);
  if (prior) {
    prior_information = detail::inverse_covariance(detail::to_eigen(prior->covariance));
    prior_mean = Vector3d(prior->pose.x, prior->pose.y, prior->pose.theta);
  } else {
    const double p = 1 / (params_.weak_prior_position_sigma * params_.weak_prior_position_sigma);
    const double h = 1 / (params_.weak_prior_heading_sigma * params_.weak_prior_heading_sigma);
    prior_information.diagonal() << p, p, h;
  }
  auto prior_error = [&](const Vector3d& x) {
    Vector3d e = x - prior_mean;
    e(2) = wrap_angle(e(2));
    return e;
  };

  PoseEstimate estimate;
  estimate.pose = start;
  estimate.observations = usable_count(observations);
  if (estimate.observations < params_.min_observations) {
    estimate.pose = prior ? prior->pose : start;
    estimate.covariance = detail::from_eigen(detail::inverse_covariance(prior_information));
    estimate.quality = quality(observations, estimate.pose);
    return estimate;
  }

  // Cost and (optionally) normal equations at a pose for one robust scale.
  auto evaluate = [&](const Vector3d& x, double scale, Matrix3d* hessian, Vector3d* gradient) {
    const RobotPose pose{x(0), x(1), x(2)};
    const double c = std::cos(pose.theta), s = std::sin(pose.theta);
    double cost = 0;
    if (hessian) {
      hessian->setZero();
      gradient->setZero();
    }
    for (const GroundObservation& ob : observations) {
      if (!usable(ob)) continue;
      const double information = 1 / (ob.sigma * ob.sigma);
      if (!hessian) {
        // The cost alone needs no Jacobian.
        const LineOffset o =
            map_.offset(pose.x + c * ob.point.x - s * ob.point.y, pose.y + s * ob.point.x + c * ob.point.y);
        cost += information * robust_cost(o.x * o.x + o.y * o.y, scale);
        continue;
      }
      const ObservationResidual r = residual_at(map_, pose, c, s, ob.point);
      const double d2 = r.x * r.x + r.y * r.y;
      cost += information * robust_cost(d2, scale);
      // A weight of 0 (an overflowed residual) adds nothing, also not 0 * inf = NaN.
      if (robust_weight(d2, scale) > 0) {
        const double w = information * robust_weight(d2, scale);
        const Eigen::Map<const Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j(r.jacobian);
        *hessian += w * j.transpose() * j;
        *gradient += w * j.transpose() * Eigen::Vector2d(r.x, r.y);
      }
    }
    const Vector3d e = prior_error(x);
    cost += e.dot(prior_information * e);
    if (hessian) {
      *hessian += prior_information;
      *gradient += prior_information * e;
    }
    return cost;
  };

  Vector3d x(start.x, start.y, start.theta);
  double scale = params_.robust_scale_start;
  double lambda = 1e-3;
  Matrix3d hessian;
  Vector3d gradient;
  int iteration = 0;
  for (; iteration < params_.max_iterations; ++iteration) {
    const double cost = evaluate(x, scale, &hessian, &gradient);
    bool accepted = false;
    Vector3d step = Vector3d::Zero();
    for (int attempt = 0; attempt < 8 && !accepted; ++attempt) {
      Matrix3d damped = hessian;
      damped.diagonal() += lambda * hessian.diagonal().cwiseMax(1e-9);
      step = -damped.ldlt().solve(gradient);
      if (!step.allFinite()) break;
      Vector3d candidate = x + step;
      candidate(2) = wrap_angle(candidate(2));
      if (evaluate(candidate, scale, nullptr, nullptr) <= cost) {
        x = candidate;
        lambda = std::max(1e-7, lambda / 3);
        accepted = true;
      } else {
        lambda = std::min(1e7, lambda * 4);
      }
    }
    const bool small_step =
        !accepted || (std::abs(step(0)) < params_.step_tolerance && std::abs(step(1)) < params_.step_tolerance &&
                      std::abs(step(2)) < params_.step_tolerance);
    if (scale > params_.robust_scale) {
      scale = std::max(params_.robust_scale, scale * 0.5);
    } else if (small_step) {
      ++iteration;
      break;
    }
  }

  // Covariance from the information at the end, with the data's part deflated when the residuals
  // scatter more than their sigmas say (reduced chi-square of the weighted fit above 1).
  const RobotPose pose{x(0), x(1), wrap_angle(x(2))};
  const double cosine = std::cos(pose.theta), sine = std::sin(pose.theta);
  Matrix3d data_information = Matrix3d::Zero();
  double chi_square = 0, weight_sum = 0, quality_sum = 0;
  int inliers = 0;
  for (const GroundObservation& ob : observations) {
    if (!usable(ob)) continue;
    const ObservationResidual r = residual_at(map_, pose, cosine, sine, ob.point);
    const double d2 = r.x * r.x + r.y * r.y;
    const double w = robust_weight(d2, scale);
    if (w > 0) {
      const Eigen::Map<const Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j(r.jacobian);
      data_information += (w / (ob.sigma * ob.sigma)) * j.transpose() * j;
      chi_square += w * d2 / (ob.sigma * ob.sigma);
    }
    weight_sum += w;
    const double q = std::max(params_.quality_scale, 2 * ob.sigma);
    quality_sum += q * q / (q * q + d2);
    if (d2 <= q * q) ++inliers;
  }
  const double reduced_chi_square = weight_sum > 3 ? chi_square / (weight_sum - 3) : 1.0;
  if (reduced_chi_square > 1) data_information /= reduced_chi_square;
  estimate.pose = pose;
  estimate.covariance = detail::from_eigen(detail::inverse_covariance(data_information + prior_information));
  estimate.quality = quality_sum / double(estimate.observations);
  estimate.inliers = inliers;
  estimate.iterations = iteration;
  estimate.updated = true;
  return estimate;
}

}  // namespace fieldline
