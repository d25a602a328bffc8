#pragma once
// Global localization from nothing: every pose on a coarse grid over the field is scored on a
// coarse copy of the distance map with a subsample of the frame's observations, the best distinct
// poses are refined on the fine map, and the answer is a short list of hypotheses with weights.
//
// The field is point-symmetric: a pose and its mirror image (-x, -y, theta + pi) see the same
// lines, so only half the field is searched and every answer comes with its mirror at the same
// score. A side prior (the robot is in its own half, x < 0) decides between them; without one,
// both are reported.

#include <vector>

#include "fieldline/localization/distance_map.hpp"
#include "fieldline/localization/pose_refinement.hpp"

namespace fieldline {

enum class FieldSide {
  any,       ///< no prior: report both mirror images
  own_half,  ///< x <= 0 (the robot's own goal is at -x)
  opponent_half,
};

struct GlobalSearchParams {
  double position_step = 0.4;        ///< metres between grid poses (0.05..2)
  double heading_step_deg = 10;      ///< degrees between grid headings (1..90)
  double outside_margin = 0.5;       ///< poses up to this far outside the field lines (0..5 m)
  double coarse_resolution = 0.1;    ///< metres per cell of the coarse score map (0.02..0.5)
  double score_scale = 0.3;          ///< the coarse score's robust scale, metres (0.05..5)
  int max_search_observations = 40;  ///< subsample for the coarse score (8..400)
  int refined_candidates = 8;        ///< distinct coarse maxima refined on the fine map (1..64)
  int max_hypotheses = 8;            ///< answers kept, mirrors included (1..64)
  double distinct_distance = 1.0;    ///< coarse maxima closer than this (metres) ...
  double distinct_angle_deg = 30;    ///< ... and this are the same candidate
  FieldSide side = FieldSide::any;
};

/// Throws std::invalid_argument naming the field.
void validate(const GlobalSearchParams& params);

struct PoseHypothesis {
  PoseEstimate estimate;
  double weight = 0;  ///< normalised over the list
};

struct GlobalSearchTimings {
  double coarse_us = 0, refine_us = 0, total_us = 0;
};

class GlobalLocalizer {
 public:
  /// Keeps a reference to the refiner (and through it the fine map). Builds the coarse map and
  /// the search grid once. Throws for bad params.
  GlobalLocalizer(const PoseRefiner& refiner, const GlobalSearchParams& params = {});

  /// Hypotheses best first (empty with fewer observations than the refiner's minimum). The result
  /// vector's capacity is reused; the search itself allocates nothing after construction.
  void search(const std::vector<GroundObservation>& observations, std::vector<PoseHypothesis>& hypotheses,
              GlobalSearchTimings* timings = nullptr);

  const GlobalSearchParams& params() const { return params_; }
  /// Poses on the coarse grid (positions times headings), half the field.
  long grid_poses() const { return long(positions_.size()) * long(headings_.size()); }

 private:
  struct Candidate {
    double score;
    RobotPose pose;
  };
  const PoseRefiner& refiner_;
  GlobalSearchParams params_;
  std::vector<float> coarse_;  ///< robust score per cell, row-major
  int coarse_columns_ = 0, coarse_rows_ = 0;
  double coarse_min_x_ = 0, coarse_min_y_ = 0;
  std::vector<FieldPoint> positions_;
  std::vector<double> headings_;
  // Scratch, sized once.
  std::vector<FieldPoint> rotated_;  ///< subsampled observations rotated by each heading
  std::vector<GroundObservation> subsample_;
  std::vector<Candidate> best_;
  std::vector<PoseHypothesis> refined_;
};

}  // namespace fieldline
