#pragma once
// Tracking: a bank of extended Kalman filters on SE(2), one per pose hypothesis, predicted with
// odometry (noise growing with the motion) and corrected by the pose refinement, which uses the
// prediction as its prior (an iterated EKF update on the distance map). Hypotheses carry weights
// from how well each explains the observations; close ones merge, light ones are pruned.
//
// A kidnap (penalty, pick-up) shows as a best hypothesis that fits poorly frame after frame:
// then a global search adds new hypotheses beside the old track, which is kept until a new one
// outweighs it.
//
// Latency: odometry arrives with timestamps and is buffered. A frame's lines, stamped with the
// time the image was taken, are applied after exactly the odometry up to that time (an increment
// that spans it is split); the later odometry is then replayed on top. Frames older than the
// last applied frame are refused (counted), never applied out of order.

#include <vector>

#include "fieldline/geometry/odometry.hpp"
#include "fieldline/localization/global_search.hpp"
#include "fieldline/localization/pose_refinement.hpp"

namespace fieldline {

struct TrackerParams {
  RefinementParams refinement{0.15, 0.3};
  GlobalSearchParams global;
  OdometryNoise odometry{0.05, 0.002, 0.05, 0.002, 0.02};  ///< what the tracker assumes (a little above the renderer's)
  int max_hypotheses = 12;                                 ///< hypotheses tracked at once (1..32)
  double merge_distance = 0.25;                            ///< hypotheses closer than this (m) ...
  double merge_angle_deg = 10;                             ///< ... and this merge into the heavier one
  double min_weight = 1e-4;                                ///< lighter hypotheses are pruned (never the last one)
  /// Each frame, log weight = weight_memory * log weight + (predicted quality - best predicted
  /// quality) * observations * weight_gain: past frames count less and less, so a hypothesis can
  /// win back. The predicted quality is the quality at the pose odometry predicts, before the fit.
  double weight_memory = 0.9;
  double weight_gain = 0.15;
  /// Each hypothesis's quality is smoothed over frames (this weight for the newest), because a
  /// single frame's quality swings with what the detector saw.
  double quality_smoothing = 0.3;
  double lost_quality = 0.45;  ///< a best smoothed quality below this ...
  int lost_frames = 6;         ///< ... for this many frames starts a global search
  /// Below this smoothed quality the best hypothesis is not trusted either: a global search runs
  /// every research_frames frames and its finds join the bank (a wrong track that fits half the
  /// time is found out this way, not only a lost one).
  double confident_quality = 0.8;
  /// Log-weight handicap of what such a search (the track doubtful, not lost) adds, against the
  /// best hypothesis: a place that fits one sparse view better must keep fitting better for
  /// several frames before it takes over a track that odometry has carried. A lost track's
  /// searches add theirs with a handicap of 1.
  double doubt_handicap = 5;
  int min_observations = 8;  ///< fewer: prediction only
  /// Undecided: the heaviest hypothesis and its mirror image together hold less than this share
  /// of the weight (several places fit what was seen so far). Then a global search runs every
  /// research_frames frames and adds what it finds, until one place wins.
  double decided_weight = 0.8;
  int research_frames = 10;
  int odometry_buffer = 256;  ///< increments kept for replay (oldest applied when full)
};

/// Throws std::invalid_argument naming the field.
void validate(const TrackerParams& params);

struct TrackedHypothesis {
  RobotPose pose;
  PoseCovariance covariance{};
  double weight = 0;             ///< normalised over the bank
  double quality = 0;            ///< of its last update
  double predicted_quality = 0;  ///< of its prediction, before the last update moved it (drives the weight)
  double smoothed_quality = -1;  ///< over its updates (see quality_smoothing); -1 before the first
  int poor_frames = 0;           ///< updates since the smoothed quality fell below lost_quality
  int age = 0;                   ///< updates since it was created
  double log_weight = 0;         ///< internal, unnormalised
  int id = 0;                    ///< stable over the hypothesis's life
};

struct TrackerTimings {
  double predict_us = 0, update_us = 0, global_us = 0, total_us = 0;
};

enum class TrackerStatus {
  tracking,       ///< the best hypothesis fits
  predicting,     ///< too few observations: odometry only
  searching,      ///< a global search ran this frame (start, or a kidnap suspected)
  stale,          ///< the frame was older than the last applied one and was refused
  uninitialised,  ///< no pose yet and too few observations to search
};
const char* tracker_status_name(TrackerStatus status);

struct TrackerUpdate {
  double time = 0;
  TrackerStatus status = TrackerStatus::uninitialised;
  RobotPose pose;  ///< the best hypothesis at the frame's time
  PoseCovariance covariance{};
  double quality = 0;
  int observations = 0;
  int hypotheses = 0;
  bool global_search = false;
  TrackerTimings timing;
};

class PoseTracker {
 public:
  /// Keeps a reference to the refiner (and its map). Throws for bad params.
  PoseTracker(const PoseRefiner& refiner, const TrackerParams& params = {});

  /// Starts from a known pose (no mirror hypothesis: the prior decides), at `time`.
  void reset(const RobotPose& pose, const PoseCovariance& covariance, double time);
  /// Forgets every hypothesis: the next frame with enough observations runs a global search.
  void reset_global(double time);

  /// Odometry measured from the previous call's time (or the reset time) up to `time`.
  /// Increments with a time at or before the last applied frame are folded into nothing (refused).
  void add_odometry(double time, const Odometry& motion);

  /// A frame's observations, taken at `time`. Allocates nothing once the bank and buffers are
  /// at their capacity (reserved in the constructor).
  TrackerUpdate add_observations(double time, const std::vector<GroundObservation>& observations);

  /// The bank at the last frame's time, heaviest first (between equal weights, such as a mirror
  /// pair, the one reported before stays first, so the reported pose does not flip).
  const std::vector<TrackedHypothesis>& hypotheses() const { return hypotheses_; }
  /// The best pose at the newest odometry time (the last frame's estimate with later odometry
  /// replayed on top), and its covariance.
  TrackedHypothesis current() const;
  int refused_frames() const { return refused_frames_; }
  const TrackerParams& params() const { return params_; }

 private:
  struct TimedOdometry {
    double time;
    Odometry motion;
  };
  void predict(TrackedHypothesis& h, const Odometry& motion) const;
  void advance_to(double time);
  void normalise_and_prune();
  void add_global_hypotheses(const std::vector<GroundObservation>& observations, double log_weight,
                             TrackerTimings& timing);

  const PoseRefiner& refiner_;
  TrackerParams params_;
  GlobalLocalizer global_;
  std::vector<TrackedHypothesis> hypotheses_;
  std::vector<PoseHypothesis> global_results_;
  std::vector<TimedOdometry> pending_;  ///< odometry after filter_time_, oldest first
  double filter_time_ = 0;              ///< the time the bank's poses are at
  double odometry_time_ = 0;            ///< end of the newest odometry increment
  int frames_since_search_ = 0;
  int refused_frames_ = 0;
  int next_id_ = 1;
  int reported_id_ = 0;  ///< the hypothesis reported last: kept first while it ties for the lead
};

}  // namespace fieldline
