#pragma once
// Scoring detected segments against ground truth, by length.
//
//  - precision: the share of detected segment length lying within (local projected half-width +
//    margin) of a true painted line's centre or of the field limits;
//  - recall: the share of visible true line length (where the projected width is at least
//    min_width_px) covered by some detected segment within that distance and within
//    angle_tolerance of the line's local direction;
//  - F1; endpoint error (mean distance of detected endpoints from the centre line of the true
//    line the segment belongs to); fragmentation (detected segments per true line that has any).
//
// Totals are kept beside the ratios, so that a suite is scored by summing lengths (micro average)
// rather than by averaging ratios of images with very different amounts of line.

#include <string>
#include <vector>

#include "fieldline/truth/renderer.hpp"

namespace fieldline {

struct DetectedSegment {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  ///< pixels
};

struct ScoreParams {
  double margin_px = 3.0;  ///< added to the local half-width
  double angle_tolerance_deg = 15.0;
  double min_width_px = 2.0;    ///< true line pieces thinner than this are not required
  double sample_step_px = 1.0;  ///< detected segments are checked every this many pixels
};

struct Score {
  double detected_length = 0;  ///< pixels
  double correct_length = 0;   ///< detected length near a true line or limit
  double truth_length = 0;     ///< required visible true line length
  double covered_length = 0;   ///< of which covered by a detection
  double endpoint_error_sum = 0;
  int endpoints = 0;
  int segments = 0;
  int matched_lines = 0;     ///< true lines with at least one detection assigned
  int matched_segments = 0;  ///< detections assigned to a true line (not to limits, not false)

  double precision() const;       ///< NaN without detections
  double recall() const;          ///< NaN without required truth
  double f1() const;              ///< 0 when precision or recall is 0 or undefined
  double endpoint_error() const;  ///< NaN without matched segments
  double fragmentation() const;   ///< NaN without matched lines
  /// Adds another image's totals (for suites).
  Score& operator+=(const Score& other);
};

/// Scores `segments` against a rendered scene's ground truth.
Score score_segments(const GroundTruth& truth, const std::vector<DetectedSegment>& segments,
                     const ScoreParams& params = {});

/// Ground truth from a per-pixel label mask (the TORSO-21 format): `line_value` marks line pixels,
/// 0 outside the field, anything else field. Line centres come from a thinning of the line pixels,
/// half-widths from their distance transform, and each centre's direction from the principal axis
/// of the line pixels within a disc of radius 2 x half-width + 3 px (at most 48 px), not from the
/// skeleton, which zigzags on ragged masks; the limits are the boundary of the non-zero region.
struct MaskTruth {
  int width = 0, height = 0;
  std::vector<float> line_distance;   ///< per pixel: Euclidean distance to the nearest line pixel
  std::vector<float> limit_distance;  ///< per pixel: distance to the nearest field-boundary pixel (inf if none)
  struct CentreSample {
    double u, v, half_width, direction_u,
        direction_v;  ///< a thinned line pixel, its half-width and the line pixels' direction there
  };
  std::vector<CentreSample> centre;
};

/// Throws std::invalid_argument if `mask` is not grey8 or has no line pixels of `line_value`.
MaskTruth mask_truth(const ImageView& mask, int line_value);

/// Precision: detected length within margin_px of a line pixel (or of the field boundary);
/// recall: thinned centre-line pixels (each one pixel of length) with width >= min_width_px covered
/// within (half-width + margin) and angle tolerance. Endpoint error and fragmentation are not
/// defined for masks (no line identities) and stay NaN.
Score score_against_mask(const MaskTruth& truth, const std::vector<DetectedSegment>& segments,
                         const ScoreParams& params = {});

}  // namespace fieldline
