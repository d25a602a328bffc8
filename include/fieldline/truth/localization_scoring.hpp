#pragma once
// Scoring a localizer's poses against a sequence's true poses, frame by frame.
//
//  - position error: the distance between estimated and true position (metres);
//  - heading error: |estimated - true heading| wrapped to [0, 180] degrees;
//  - median and 95th percentile of both over the frames that have an estimate, by linear
//    interpolation between order statistics (rank p * (n - 1), as numpy's default);
//  - the worst frame: the largest position error (the first of equals);
//  - off frames: frames more than off_threshold away, plus every frame without an estimate (a
//    failed frame or a missing line is never "right");
//  - tracking accuracy: median and 95th percentile once more, without the frames from each kidnap
//    to its recovery (a kidnap's own frames measure recovery, not tracking);
//  - recovery after a kidnap at frame K: the smallest n >= 0 such that frames K + n up to
//    K + n + recovery_hold - 1 all have an estimate within off_threshold. If the sequence ends
//    before such a run, the kidnap is "not recovered".
//
// Degenerate input: no frames gives an all-empty score; no estimates gives NaN statistics and no
// worst frame.

#include <optional>
#include <vector>

#include "fieldline/geometry/camera.hpp"

namespace fieldline {

struct LocalizationScoreParams {
  double off_threshold = 0.3;  ///< metres: further than this a frame is "off"; > 0
  int recovery_hold = 10;      ///< frames an estimate must stay within off_threshold to count as recovered; >= 1
};

struct FrameLocalizationError {
  int frame = 0;
  bool estimated = false;
  double position_error = 0;  ///< metres (0 without an estimate)
  double heading_error = 0;   ///< degrees in [0, 180] (0 without an estimate)
};

struct KidnapRecovery {
  int frame = 0;                         ///< the kidnap frame K
  std::optional<int> frames_to_recover;  ///< empty: not recovered
};

struct LocalizationScore {
  int frames = 0;
  int estimated = 0;
  int without_estimate = 0;
  double median_position_error = 0;  ///< metres; NaN without estimates
  double p95_position_error = 0;
  double median_heading_error = 0;  ///< degrees; NaN without estimates
  double p95_heading_error = 0;
  std::optional<FrameLocalizationError> worst;
  int off_frames = 0;    ///< including the frames without an estimate
  double off_share = 0;  ///< off_frames / frames (0 without frames)
  std::vector<KidnapRecovery> kidnaps;
  /// Tracking accuracy: the statistics above over the estimated frames outside every recovery
  /// (a kidnap frame up to its recovery, or to the end when it never recovers).
  int tracked_frames = 0;
  double tracked_median_position_error = 0;  ///< metres; NaN without such frames
  double tracked_p95_position_error = 0;
  double tracked_median_heading_error = 0;  ///< degrees
  double tracked_p95_heading_error = 0;
  std::vector<FrameLocalizationError> per_frame;  ///< one per frame, in frame order
};

/// The percentile p in [0, 1] of `values` by linear interpolation (rank p * (n - 1)); NaN when
/// empty. Takes a copy: sorts it.
double percentile(std::vector<double> values, double p);

/// Scores `estimates[i]` (empty: no estimate) against `truth[i]`, frame i. The vectors must be of
/// equal length and kidnap frames in [0, frames); throws std::invalid_argument otherwise, and for
/// invalid params.
LocalizationScore score_localization(const std::vector<RobotPose>& truth,
                                     const std::vector<std::optional<RobotPose>>& estimates,
                                     const std::vector<int>& kidnap_frames, const LocalizationScoreParams& params = {});

}  // namespace fieldline
