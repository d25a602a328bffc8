#pragma once
// Robust mode: the paper's skeleton (scan lines, candidates, selection, collinear grouping,
// segments with support counts), fixed where real venues break it.
//
//   1. scan lines      (robust/scan_lines.hpp)  a grid of columns and rows, or the paper's rays,
//                      read as a scan signal: min(R, G, B) by default (grey input: the grey level)
//   2. field boundary  the top of the green carpet along each column; the lower convex hull of
//                      those points (robots standing on the field do not dent it); candidates
//                      above it (people, furniture, goals' surroundings) are ignored
//   3. smoothing       along each scan line: a box mean whose radius follows the expected line
//                      width at that row, then [1 2 1]
//   4. trigger         adaptive: a multiple of the carpet's own gradient noise (a robust sigma
//                      from the median absolute gradient below the boundary), clamped
//   5. candidates      two-sided: a rising then a falling edge within the expected line width
//                      give one candidate at the stripe's centre (sub-pixel), with its width, its
//                      contrast against both sides and its direction from the image gradient;
//                      with colour, the centre must be whitish and both sides green
//   6. grouping        deterministic hypotheses from the strongest free candidate: inliers by
//                      point-to-line distance in pixels and direction agreement, found through a
//                      grid of cells along the line; least-squares fit; split at gaps; endpoints
//                      from the extreme inliers; bounded by caps
//   7. merging         collinear pieces across small gaps (a robot's foot on a line)
//   8. features        the centre circle and corner arcs as ellipses (their chords marked), and
//                      L, T, X intersections of the straight segments (fieldline/field_features.hpp)
//
// Degenerate input: images smaller than 8x8 give an empty result. Output coordinates are pixel
// centres of the painted line's centre line.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "fieldline/field_features.hpp"
#include "fieldline/image.hpp"
#include "fieldline/robust/scan_lines.hpp"

namespace fieldline {

struct StripeParams {
  /// The signal scanned for stripes (grey input: its grey level). min(R, G, B) keeps a white
  /// line's contrast where the grass is bright and green (sun patches) and in green-tinted shade.
  ScanSignal signal = ScanSignal::min_channel;
  /// Trigger = clamp(noise_factor * sigma, trigger_min, trigger_max), sigma the carpet's robust
  /// gradient noise (gradient = S[i + span] - S[i - span] of the scan signal S along a scan line).
  double noise_factor = 2.5;
  int trigger_min = 10;  ///< grey levels
  int trigger_max = 60;  ///< grey levels
  /// Expected line width along a scan line, in pixels, from the top row to the bottom row
  /// (linear in between); a stripe wider than this is not a line.
  double max_width_top = 8.0;
  double max_width_bottom_fraction = 0.12;  ///< of the image height, at the bottom row
  /// With a camera model: the largest stripe width per image row, in pixels (one entry per row;
  /// see expected_stripe_widths in geometry/camera.hpp). Replaces the linear rule above when its
  /// size equals the image height.
  std::vector<float> max_width_by_row;
  /// Without a camera model the widths the frame shows set the rule too: stripes up to this many
  /// times the linear rule's width are measured, and those within width_fit_slack times a robust
  /// fit of the frame's stripe widths against row are lines (a lower or closer camera than the
  /// rule's sees its nearest line wider). 1: the linear rule alone.
  double wide_search_factor = 3.0;
  double width_fit_slack = 1.5;
  /// The falling edge must be at least this fraction of the rising edge's strength (and beyond
  /// the trigger), so that a worn line's texture does not end the stripe early.
  double fall_fraction = 0.5;
  int flank_px = 2;  ///< how far beyond each edge the sides are sampled
  /// A candidate's direction comes from the image gradient at its edges, on a scale of a quarter
  /// of its width (1 = the 3x3 Sobel) up to this many pixels.
  int direction_scale_max = 4;
  /// Then, where the stripes on both neighbouring scan lines lie on one line with it (the chords
  /// to them agree within neighbour_angle_deg, their widths within neighbour_width_ratio), the
  /// direction of the chord between them replaces the gradient's.
  bool neighbour_directions = true;
  double neighbour_angle_deg = 5;
  double neighbour_width_ratio = 2;
  int edge_span = 2;      ///< edges from Y[i + span] - Y[i - span] along the scan line (1..4)
  bool smoothing = true;  ///< [1 2 1] smoothing of the signal along each scan line before the edges
  /// Before it, a box mean whose radius is this fraction of the widest stripe expected at that row
  /// (0: none), at most box_radius_max pixels: near the camera a line is wide and its worn paint
  /// shows grass, whose blades would otherwise split it into several narrow stripes.
  double box_radius_fraction = 0.1;
  int box_radius_max = 5;
  /// The stripe's centre must be this fraction of the trigger brighter than its brighter side.
  double contrast_fraction = 0.5;
  /// Colour tests (colour input only): both sides at least this fraction of the carpet's median
  /// greenness (G - max(R, B)), and the centre's chroma (max - min of R, G, B) at most this ratio
  /// of the sides' mean chroma, plus 8.
  double green_side_fraction = 0.3;
  double white_chroma_ratio = 1.2;
  /// The sides' chroma scaled to the centre's luma first (each side's chroma / luma x the centre's
  /// luma): coloured light (a warm sun band, a white balance off) tints white paint in proportion
  /// to its brightness, so paint twice as bright as the carpet shows about twice its tint. Off by
  /// default: on the randomised suite it gained 0.001-0.002 of F1 on the tuning split but lost
  /// 0.003-0.004 on the held-out one (more false stripes), see docs/BENCHMARKS.md.
  bool white_chroma_by_luma = false;
  /// And the centre at most this ratio of its greener side's greenness, plus 4: a band of the
  /// carpet that is lit by the sun or mowed the other way is brighter and so greener than the
  /// carpet beside it, while white paint mixed with grass is less green. (Saturation would not do:
  /// cameras and JPEG subsample chroma, so a thin line's centre has the carpet's chroma at a
  /// higher luma; an added luma leaves G - max(R, B) as it was.)
  double white_greenness_ratio = 1.05;
  /// And bands of light: a stripe wider than light_band_width_fraction of the width rule at its
  /// row, measured across the stripe (its width along the scan line times the sine of the angle
  /// at which it crosses it), whose contrast is below light_band_contrast_ratio of the frame's
  /// upper-quartile stripe contrast. Sunlight through a window is a band of the carpet, brighter
  /// and washed out to a light green as whitish as paint mixed with grass, but 0.3 m wide or more
  /// and far fainter than paint; a line as wide as that is near and bright. 0: off.
  double light_band_width_fraction = 0.6;
  double light_band_contrast_ratio = 0.5;
  /// The band test on grey input too (and on colour with use_colour off), where no colour test
  /// has removed a band or a mowing stripe before it.
  bool light_band_grey = true;
  bool use_colour = true;
  int max_candidates = 4096;  ///< cap per frame
  /// Keep the rejected candidates with their reasons in RobustResult::rejected (debug figures,
  /// counts); off, rejections cost nothing and `rejected` stays empty.
  bool record_rejected = false;
};

struct BoundaryParams {
  bool enabled = true;
  /// A run of samples that are neither carpet nor line, this fraction of the height long, ends
  /// the carpet (colour input). Long: a shadowed or vignetted strip of carpet, a dim corner or a
  /// near line in a colour the white test misses (white balance) are shorter runs, and the
  /// background above the field is longer; a green patch in the background still has to follow
  /// such a run to lift the boundary.
  double run_fraction = 0.25;
  /// Grey input has no green: its carpet starts at the median grey level of the columns' lower
  /// halves and each column follows it up (lighting changes it slowly); a sample is carpet within
  /// grey_band robust sigmas of the carpet's step noise from that level, a brighter one is a line
  /// (false: grey input has no boundary).
  bool grey = true;
  double grey_band = 3;
  /// run_fraction for grey input, shorter: with no colour, the background's grey levels pass for
  /// carpet far more often, and only a short run of them may end it.
  double grey_run_fraction = 0.08;
  /// Grey input's outlier test (outlier_columns for grey input, with outlier_fraction): a grey
  /// level is a weaker cue than green, and more columns climb into the stands.
  int grey_outlier_columns = 8;
  double margin_px = 4;  ///< candidates may lie this far above the boundary
  /// A column whose carpet top is more than outlier_fraction of the height above the median of
  /// its outlier_columns neighbours on each side takes that median: a few columns that look green
  /// to the top (a goal net, a green shirt, the image edge) must not lift the hull (0: off; not yet
  /// tuned on the suites, hence off by default).
  int outlier_columns = 0;
  double outlier_fraction = 0.1;
};

struct GroupingParams {
  double distance_px = 1.5;  ///< inlier distance from the line: this + width_factor * width
  double width_factor = 0.25;
  double angle_deg = 15;   ///< inlier direction agreement
  int min_support = 4;     ///< candidates per segment
  double max_gap_px = 40;  ///< a larger gap between neighbouring inliers splits a segment
  double min_length_px = 10;
  double extend_px = 5;          ///< each end is extended this far beyond the extreme inlier
  int max_segments = 128;        ///< cap per frame
  int max_hypotheses = 2048;     ///< cap per frame
  double merge_angle_deg = 3;    ///< merging collinear pieces: direction agreement,
  double merge_distance_px = 3;  ///< endpoint distance from the other piece's line,
  double merge_gap_px = 60;      ///< and gap along it (a robot standing on a line)
};

struct RobustParams {
  ScanLineParams scan;
  StripeParams stripes;
  BoundaryParams boundary;
  GroupingParams grouping;
  FeatureParams features;
};

/// Throws std::invalid_argument naming the first offending field.
void validate(const RobustParams& params);

struct LineCandidate {
  SubpixelPoint at;       ///< centre of the stripe
  double width = 0;       ///< along the scan line, pixels
  double dx = 1, dy = 0;  ///< unit direction of the line (perpendicular to the image gradient)
  int contrast = 0;       ///< the stripe's mean signal above its brighter side
  int scan = 0;           ///< scan line index
};

enum class RejectReason : std::uint8_t {
  above_field_boundary,
  too_wide,
  low_contrast,
  not_white,
  sides_not_green,
  not_on_a_line,  ///< a good stripe that no segment took
  light_band,     ///< wide and faint for this frame: a band of light (StripeParams::light_band_*)
};
const char* reject_reason_name(RejectReason reason);

struct RejectedCandidate {
  SubpixelPoint at;
  RejectReason reason = RejectReason::not_on_a_line;
};

/// A detected painted line, by its centre line (soccer_vision_2d_msgs/MarkingSegment style).
struct RobustSegment {
  SubpixelPoint start, end;
  double width = 0;       ///< median inlier stripe width, pixels
  int support = 0;        ///< candidates on it
  double confidence = 0;  ///< in [0, 1]: from support and fit residual
  int circle = -1;        ///< index into RobustResult::features.ellipses when this is a chord of one, else -1
};

/// Robust mode's stages, in the order RobustDetector::detect() runs them.
enum class RobustStage : std::uint8_t {
  read_columns,       ///< the vertical scan lines' signal and colours (grey: every scan line), smoothed
  field_boundary,     ///< the top of the carpet in each column, and their lower convex hull
  carpet_statistics,  ///< the carpet's gradient noise (the adaptive trigger) and greenness
  read_rows,          ///< the other scan lines, those above the boundary skipped
  candidates,         ///< two-sided stripes and their tests
  width_rule,         ///< without a camera model: stripes beyond the linear rule the frame's widths admit;
                      ///< then wide, faint stripes rejected as bands of light (colour input)
  directions,         ///< candidates' directions from their neighbours on the adjacent scan lines
  grouping,           ///< hypotheses, fits and splits at gaps: collinear pieces
  merging,            ///< pieces merged across gaps into the segments, by support
  clip_to_image,      ///< segments cut at the image's border
  features,           ///< the centre circle as an ellipse (its chords marked), L/T/X intersections
  count
};
inline constexpr std::size_t kRobustStageCount = static_cast<std::size_t>(RobustStage::count);
const char* robust_stage_name(RobustStage stage);

struct RobustTimings {
  double scan_us = 0;        ///< reading scan lines, boundary, trigger
  double candidates_us = 0;  ///< the other scan lines, stripes and their tests
  double grouping_us = 0;    ///< hypotheses, fits, merging
  double features_us = 0;    ///< ellipses and intersections
  double total_us = 0;
  std::array<double, kRobustStageCount> stage_us{};  ///< by RobustStage
};

struct RobustResult {
  int width = 0, height = 0;
  int trigger = 0;                            ///< the adaptive trigger of this frame
  std::vector<SubpixelPoint> field_boundary;  ///< polyline, left to right (empty without colour)
  std::vector<LineCandidate> candidates;      ///< accepted candidates
  std::vector<RejectedCandidate> rejected;    ///< with stripes.record_rejected: with reasons, capped like candidates
  std::vector<RobustSegment> segments;        ///< by support, highest first (arc pieces have little each)
  FieldFeatures features;                     ///< ellipses and intersections (chords marked in segments)
  RobustTimings timing;
};

/// Robust mode as one object: params validated in the constructor, buffers reused across frames
/// (kept in a private state, allocated once per image layout). Input in any PixelFormat: grey8,
/// rgb8, bgr8, rgba8, bgra8, yuyv8 or uyvy8. Not thread-safe; use one per thread.
class RobustDetector {
 public:
  explicit RobustDetector(const RobustParams& params = {});
  ~RobustDetector();
  RobustDetector(const RobustDetector& other);
  RobustDetector& operator=(const RobustDetector& other);
  RobustDetector(RobustDetector&& other) noexcept;
  RobustDetector& operator=(RobustDetector&& other) noexcept;

  void detect(const ImageView& image, RobustResult& result);
  const RobustParams& params() const { return params_; }

 private:
  struct State;  // the per-layout scan lines and every per-frame buffer (src/robust)
  RobustParams params_;
  std::unique_ptr<State> state_;
};

}  // namespace fieldline
