#include "fieldline/localization/tracker.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "localization_math.hpp"

#include "validation.hpp"

namespace fieldline {

using detail::require;

namespace {

constexpr double kPi = 3.14159265358979323846;
using Clock = std::chrono::steady_clock;

double microseconds(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::micro>(to - from).count();
}

Odometry scaled(const Odometry& m, double fraction) { return {m.dx * fraction, m.dy * fraction, m.dtheta * fraction}; }

double log_sum_exp(double a, double b) {
  const double high = std::max(a, b);
  return high + std::log(std::exp(a - high) + std::exp(b - high));
}

}  // namespace

const char* tracker_status_name(TrackerStatus status) {
  switch (status) {
    case TrackerStatus::tracking: return "tracking";
    case TrackerStatus::predicting: return "predicting";
    case TrackerStatus::searching: return "searching";
    case TrackerStatus::stale: return "stale";
    case TrackerStatus::uninitialised: return "uninitialised";
  }
  return "unknown";
}

void validate(const TrackerParams& p) {
  validate(p.refinement);
  validate(p.global);
  validate(p.odometry);
  require(p.max_hypotheses >= 1 && p.max_hypotheses <= 32, "tracker.max_hypotheses", "in 1..32", p.max_hypotheses);
  require(p.merge_distance >= 0 && p.merge_distance <= 5, "tracker.merge_distance", "in 0..5 m", p.merge_distance);
  require(p.merge_angle_deg >= 0 && p.merge_angle_deg <= 180, "tracker.merge_angle_deg", "in 0..180",
          p.merge_angle_deg);
  require(p.min_weight >= 0 && p.min_weight < 1, "tracker.min_weight", "in [0, 1)", p.min_weight);
  require(p.weight_memory >= 0 && p.weight_memory <= 1, "tracker.weight_memory", "in 0..1", p.weight_memory);
  require(p.weight_gain >= 0 && p.weight_gain <= 100, "tracker.weight_gain", "in 0..100", p.weight_gain);
  require(p.quality_smoothing > 0 && p.quality_smoothing <= 1, "tracker.quality_smoothing", "in (0, 1]",
          p.quality_smoothing);
  require(p.confident_quality >= 0 && p.confident_quality <= 1, "tracker.confident_quality", "in 0..1",
          p.confident_quality);
  require(p.doubt_handicap >= 0 && p.doubt_handicap <= 100, "tracker.doubt_handicap", "in 0..100", p.doubt_handicap);
  require(p.lost_quality >= 0 && p.lost_quality <= 1, "tracker.lost_quality", "in 0..1", p.lost_quality);
  require(p.lost_frames >= 1 && p.lost_frames <= 10000, "tracker.lost_frames", "in 1..10000", p.lost_frames);
  require(p.min_observations >= 3 && p.min_observations <= 10000, "tracker.min_observations", "in 3..10000",
          p.min_observations);
  require(p.decided_weight > 0 && p.decided_weight <= 1, "tracker.decided_weight", "in (0, 1]", p.decided_weight);
  require(p.research_frames >= 1 && p.research_frames <= 10000, "tracker.research_frames", "in 1..10000",
          p.research_frames);
  require(p.odometry_buffer >= 1 && p.odometry_buffer <= 100000, "tracker.odometry_buffer", "in 1..100000",
          p.odometry_buffer);
}

PoseTracker::PoseTracker(const PoseRefiner& refiner, const TrackerParams& params)
    : refiner_(refiner), params_(params), global_(refiner, params.global) {
  validate(params);
  hypotheses_.reserve(
      static_cast<std::size_t>(params.max_hypotheses + params.global.max_hypotheses));  // the bank's room
  global_results_.reserve(static_cast<std::size_t>(2 * params.global.refined_candidates));
  pending_.reserve(static_cast<std::size_t>(params.odometry_buffer));
}

void PoseTracker::reset(const RobotPose& pose, const PoseCovariance& covariance, double time) {
  hypotheses_.clear();
  TrackedHypothesis h;
  h.pose = pose;
  h.covariance = covariance;
  h.weight = 1;
  h.id = next_id_++;
  hypotheses_.push_back(h);
  pending_.clear();
  filter_time_ = odometry_time_ = time;
  frames_since_search_ = 0;
}

void PoseTracker::reset_global(double time) {
  hypotheses_.clear();
  pending_.clear();
  filter_time_ = odometry_time_ = time;
  frames_since_search_ = 0;
}

void PoseTracker::predict(TrackedHypothesis& h, const Odometry& m) const {
  using detail::Matrix3d;
  const double c = std::cos(h.pose.theta), s = std::sin(h.pose.theta);
  Matrix3d f = Matrix3d::Identity();  // d(new pose)/d(pose)
  f(0, 2) = -s * m.dx - c * m.dy;
  f(1, 2) = c * m.dx - s * m.dy;
  Matrix3d g = Matrix3d::Identity();  // d(new pose)/d(motion)
  g(0, 0) = c;
  g(0, 1) = -s;
  g(1, 0) = s;
  g(1, 1) = c;
  const double translation = params_.odometry.translation_sd(m);
  const double rotation = params_.odometry.rotation_sd(m);
  const Eigen::Vector3d q(translation * translation, translation * translation, rotation * rotation);
  const Matrix3d p = detail::to_eigen(h.covariance);
  h.covariance = detail::from_eigen(f * p * f.transpose() + g * q.asDiagonal() * g.transpose());
  h.pose = apply_odometry(h.pose, m);
}

void PoseTracker::add_odometry(double time, const Odometry& motion) {
  if (!(time > odometry_time_) || !std::isfinite(motion.dx) || !std::isfinite(motion.dy) ||
      !std::isfinite(motion.dtheta)) {
    return;
  }
  if (static_cast<int>(pending_.size()) >= params_.odometry_buffer) {
    // Full: the oldest increment moves into the bank for good.
    for (TrackedHypothesis& h : hypotheses_) predict(h, pending_.front().motion);
    filter_time_ = pending_.front().time;
    pending_.erase(pending_.begin());
  }
  pending_.push_back({time, motion});
  odometry_time_ = time;
}

void PoseTracker::advance_to(double time) {
  // Apply buffered increments up to `time`; an increment that spans it is split in proportion
  // (constant velocity within one increment) and its rest stays buffered.
  std::size_t used = 0;
  double from = filter_time_;
  for (; used < pending_.size(); ++used) {
    TimedOdometry& step = pending_[used];
    if (step.time <= time) {
      for (TrackedHypothesis& h : hypotheses_) predict(h, step.motion);
      from = step.time;
      continue;
    }
    const double span = step.time - from;
    const double fraction = span > 0 ? (time - from) / span : 0.0;
    if (fraction > 0) {
      for (TrackedHypothesis& h : hypotheses_) predict(h, scaled(step.motion, fraction));
      step.motion = scaled(step.motion, 1 - fraction);
    }
    break;
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(used));
  filter_time_ = time;
}

TrackedHypothesis PoseTracker::current() const {
  if (hypotheses_.empty()) return {};
  TrackedHypothesis best = hypotheses_.front();
  for (const TimedOdometry& step : pending_) predict(best, step.motion);
  return best;
}

void PoseTracker::normalise_and_prune() {
  if (hypotheses_.empty()) return;
  // Merge close pairs into the heavier one.
  const double merge_angle = params_.merge_angle_deg * kPi / 180;
  // Stable, so that between equal weights (a mirror pair) the order stays; an insertion sort
  // because std::stable_sort allocates and the bank holds a few dozen at most.
  for (std::size_t i = 1; i < hypotheses_.size(); ++i) {
    for (std::size_t j = i; j > 0 && hypotheses_[j].log_weight > hypotheses_[j - 1].log_weight; --j) {
      std::swap(hypotheses_[j], hypotheses_[j - 1]);
    }
  }
  for (std::size_t i = 0; i < hypotheses_.size(); ++i) {
    for (std::size_t j = i + 1; j < hypotheses_.size();) {
      const TrackedHypothesis& a = hypotheses_[i];
      const TrackedHypothesis& b = hypotheses_[j];
      if (std::hypot(a.pose.x - b.pose.x, a.pose.y - b.pose.y) < params_.merge_distance &&
          std::abs(wrap_angle(a.pose.theta - b.pose.theta)) < merge_angle) {
        hypotheses_[i].log_weight = log_sum_exp(a.log_weight, b.log_weight);
        hypotheses_[i].age = std::max(a.age, b.age);
        hypotheses_.erase(hypotheses_.begin() + static_cast<std::ptrdiff_t>(j));
      } else {
        ++j;
      }
    }
  }
  const double top = hypotheses_.front().log_weight;
  double total = 0;
  for (TrackedHypothesis& h : hypotheses_) {
    h.log_weight -= top;  // keeps the numbers bounded over a long game
    total += std::exp(h.log_weight);
  }
  for (TrackedHypothesis& h : hypotheses_) h.weight = std::exp(h.log_weight) / total;
  std::size_t keep = 1;
  while (keep < hypotheses_.size() && keep < static_cast<std::size_t>(params_.max_hypotheses) &&
         hypotheses_[keep].weight >= params_.min_weight) {
    ++keep;
  }
  hypotheses_.resize(keep);
  total = 0;
  for (const TrackedHypothesis& h : hypotheses_) total += h.weight;
  for (TrackedHypothesis& h : hypotheses_) h.weight /= total;
  // Ties for the lead (a mirror pair) keep the hypothesis reported before in front.
  for (std::size_t i = 1; i < hypotheses_.size(); ++i) {
    if (hypotheses_[i].id == reported_id_ && hypotheses_[i].weight >= 0.999 * hypotheses_[0].weight) {
      std::rotate(hypotheses_.begin(), hypotheses_.begin() + static_cast<std::ptrdiff_t>(i),
                  hypotheses_.begin() + static_cast<std::ptrdiff_t>(i) + 1);
      break;
    }
  }
}

void PoseTracker::add_global_hypotheses(const std::vector<GroundObservation>& observations, double log_weight,
                                        TrackerTimings& timing) {
  GlobalSearchTimings global_timing;
  global_.search(observations, global_results_, &global_timing);
  timing.global_us = global_timing.total_us;
  // The bank's room is what the constructor reserved, not hypotheses_.capacity(): a copy of a
  // tracker need not keep the capacity, and an empty copy would never take a global search's finds.
  const std::size_t room = static_cast<std::size_t>(params_.max_hypotheses + params_.global.max_hypotheses);
  for (const PoseHypothesis& g : global_results_) {
    if (hypotheses_.size() >= room) break;
    TrackedHypothesis h;
    h.pose = g.estimate.pose;
    h.covariance = g.estimate.covariance;
    h.quality = g.estimate.quality;
    h.log_weight = log_weight + std::log(std::max(1e-300, g.weight));
    h.id = next_id_++;
    hypotheses_.push_back(h);
  }
  frames_since_search_ = 0;
}

TrackerUpdate PoseTracker::add_observations(double time, const std::vector<GroundObservation>& observations) {
  const Clock::time_point start = Clock::now();
  TrackerUpdate update;
  update.time = time;
  update.observations = static_cast<int>(observations.size());
  if (time < filter_time_ || !std::isfinite(time)) {
    ++refused_frames_;
    update.status = TrackerStatus::stale;
  } else {
    advance_to(time);
    const Clock::time_point predicted = Clock::now();
    update.timing.predict_us = microseconds(start, predicted);
    const bool enough = static_cast<int>(observations.size()) >= params_.min_observations;
    if (hypotheses_.empty()) {
      if (enough) {
        add_global_hypotheses(observations, 0, update.timing);
        update.global_search = true;
      }
    } else if (enough) {
      const Clock::time_point update_start = Clock::now();
      double best_quality = 0, best_predicted = 0;
      for (TrackedHypothesis& h : hypotheses_) {
        // The weight follows how well the prediction explains the frame, before the fit moves it:
        // a hypothesis that must slide every frame to fit (a wrong place with a loose covariance)
        // then loses to one that odometry carries onto the lines.
        h.predicted_quality = refiner_.quality(observations, h.pose);
        const PosePrior prior{h.pose, h.covariance};
        const PoseEstimate e = refiner_.refine(observations, h.pose, &prior);
        h.pose = e.pose;
        h.covariance = e.covariance;
        h.quality = e.quality;
        h.smoothed_quality = h.smoothed_quality < 0 ? e.quality
                                                    : params_.quality_smoothing * e.quality +
                                                          (1 - params_.quality_smoothing) * h.smoothed_quality;
        h.poor_frames = h.smoothed_quality < params_.lost_quality ? h.poor_frames + 1 : 0;
        ++h.age;
        best_quality = std::max(best_quality, e.quality);
        best_predicted = std::max(best_predicted, h.predicted_quality);
      }
      const double gain = params_.weight_gain * double(observations.size());
      for (TrackedHypothesis& h : hypotheses_) {
        h.log_weight = params_.weight_memory * h.log_weight + gain * (h.predicted_quality - best_predicted);
      }
      update.timing.update_us = microseconds(update_start, Clock::now());
      normalise_and_prune();
      ++frames_since_search_;
      // Kidnap suspected: the heaviest hypothesis has fitted poorly for a while. New hypotheses
      // join below it; the weights decide over the next frames.
      const TrackedHypothesis& best = hypotheses_.front();
      const double merge_angle = params_.merge_angle_deg * kPi / 180;
      const RobotPose mirror = mirrored(best.pose);
      double decided = 0;
      for (const TrackedHypothesis& h : hypotheses_) {
        for (const RobotPose& place : {best.pose, mirror}) {
          if (std::hypot(h.pose.x - place.x, h.pose.y - place.y) < params_.merge_distance &&
              std::abs(wrap_angle(h.pose.theta - place.theta)) < merge_angle) {
            decided += h.weight;
            break;
          }
        }
      }
      const bool lost = best.poor_frames >= params_.lost_frames && frames_since_search_ >= params_.lost_frames;
      const bool doubtful = decided < params_.decided_weight || best.smoothed_quality < params_.confident_quality;
      const bool undecided = doubtful && frames_since_search_ >= params_.research_frames;
      if (lost || undecided) {
        add_global_hypotheses(observations, best.log_weight - (lost ? 1.0 : params_.doubt_handicap), update.timing);
        update.global_search = true;
      }
    }
    normalise_and_prune();
    if (hypotheses_.empty()) {
      update.status = TrackerStatus::uninitialised;
    } else {
      const TrackedHypothesis& best = hypotheses_.front();
      reported_id_ = best.id;
      update.pose = best.pose;
      update.covariance = best.covariance;
      update.quality = best.quality;
      update.status = update.global_search ? TrackerStatus::searching
                                           : (enough ? TrackerStatus::tracking : TrackerStatus::predicting);
    }
  }
  update.hypotheses = static_cast<int>(hypotheses_.size());
  update.timing.total_us = microseconds(start, Clock::now());
  return update;
}

}  // namespace fieldline
