#pragma once
// Every parameter of both detectors, written once: its YAML section and key, its range, its unit
// and what it means. The structs' initialisers are the defaults; everything else comes from here:
// validate(), the YAML reader and writer and the JSON "params" echo (fieldline::config),
// `fieldline config` (which prints the meanings as comments, in this order) and the README's
// parameter tables (`fieldline config --markdown`).
//
// for_each_param(params, visit) calls visit(const ParamInfo&, field) for each field in order, the
// field as a reference of its own type (int, double, bool or an enum), const when `params` is.
//
// Two values are not plain fields and are not in the lists: the paper's ray origin
// (detection_lines.origin: bottom, centre or [x, y]; validated by validate(DetectionLineParams))
// and robust mode's per-row widths from a camera model (stripes.max_width_by_row, set by code).

#include <type_traits>

#include "fieldline/collinearity.hpp"
#include "fieldline/detection_lines.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"
#include "fieldline/selection_grid.hpp"
#include "fieldline/transitions.hpp"

namespace fieldline {

struct ParamInfo {
  const char* section;  ///< YAML section, e.g. "stripes"
  const char* key;      ///< key within it, e.g. "noise_factor"
  double min;           ///< range, inclusive (see min_exclusive); enums and flags ignore it
  double max;
  const char* unit;                      ///< "px", "grey levels", "deg", "" for a plain number
  const char* meaning;                   ///< one line
  bool min_exclusive = false;            ///< the range is (min, max]
  const char* const* choices = nullptr;  ///< an enum's names, by value, null-terminated
};

/// Largest box-mean radius along a scan line (stripes.box_radius_max).
inline constexpr int kMaxStripeBoxRadius = 8;

inline constexpr const char* kScanPatternNames[] = {"grid", "radial", nullptr};
inline constexpr const char* kScanSignalNames[] = {"luma", "min_channel", nullptr};

namespace detail {
template <typename Params, typename Struct>
using EnableFor = std::enable_if_t<std::is_same_v<std::remove_const_t<Params>, Struct>, int>;
}  // namespace detail

// ---- Paper mode ---------------------------------------------------------------------------

template <typename P, typename Visit, detail::EnableFor<P, DetectionLineParams> = 0>
void for_each_param(P& p, Visit&& visit) {
  visit(ParamInfo{"detection_lines", "ray_count", 2, kMaxRayCount, "rays",
                  "detection lines scanned from the origin (the upper half circle from the bottom centre)"},
        p.ray_count);
}

template <typename P, typename Visit, detail::EnableFor<P, TransitionParams> = 0>
void for_each_param(P& p, Visit&& visit) {
  visit(ParamInfo{"transitions", "trigger", 0, 255, "grey levels",
                  "a transition is a step above this between neighbouring pixels of a ray (the paper: 50)"},
        p.trigger);
}

template <typename P, typename Visit, detail::EnableFor<P, SelectionGridParams> = 0>
void for_each_param(P& p, Visit&& visit) {
  visit(ParamInfo{"selection_grid", "cell_size", kMinCellSize, kMaxCellSize, "px",
                  "side of the grid's cells; one transition point is kept per cell (the paper: 20)"},
        p.cell_size);
}

template <typename P, typename Visit, detail::EnableFor<P, CollinearityParams> = 0>
void for_each_param(P& p, Visit&& visit) {
  visit(ParamInfo{"collinearity", "tolerance", 0, kMaxTolerance, "px^2",
                  "three points are collinear when abs(determinant) is below this (the paper: 5)"},
        p.tolerance);
  visit(ParamInfo{"collinearity", "max_search_points", 1, kMaxSearchPoints, "points",
                  "cap on the sorted points that enter the cubic triple search (the first, by y then x)"},
        p.max_search_points);
}

template <typename P, typename Visit, detail::EnableFor<P, PaperParams> = 0>
void for_each_param(P& p, Visit&& visit) {
  for_each_param(p.detection_lines, visit);
  for_each_param(p.transitions, visit);
  for_each_param(p.selection_grid, visit);
  for_each_param(p.collinearity, visit);
}

// ---- Robust mode --------------------------------------------------------------------------

template <typename P, typename Visit, detail::EnableFor<P, ScanLineParams> = 0>
void for_each_param(P& p, Visit&& visit) {
  visit(ParamInfo{"scan", "pattern", 0, 0, "",
                  "scan lines: columns and rows, or the paper's detection lines (the rays below)", false,
                  kScanPatternNames},
        p.pattern);
  visit(ParamInfo{"scan", "column_spacing", 0, 1024, "px", "between vertical scan lines; 0 = max(4, W / 64)"},
        p.column_spacing);
  visit(ParamInfo{"scan", "row_spacing", 0, 1024, "px",
                  "between horizontal scan lines at the bottom row; 0 = max(4, H / 30)"},
        p.row_spacing);
  visit(ParamInfo{"scan", "column_step", 1, 4, "rows",
                  "between two samples of a vertical scan line (2 is faster, loses thin blurred lines)"},
        p.column_step);
  visit(ParamInfo{"scan", "top_row_spacing_fraction", 0.1, 1, "",
                  "row spacing at the top row as a fraction of the bottom's (denser near the horizon)"},
        p.top_row_spacing_fraction);
  visit(ParamInfo{"scan", "rays", 2, kMaxRayCount, "rays", "rays of the radial pattern"}, p.radial.ray_count);
}

template <typename P, typename Visit, detail::EnableFor<P, StripeParams> = 0>
void for_each_param(P& p, Visit&& visit) {
  visit(
      ParamInfo{
          "stripes", "signal", 0, 0, "",
          "the signal scanned (grey input: its grey level): min(R, G, B) keeps a line's contrast on sun-lit grass",
          false, kScanSignalNames},
      p.signal);
  visit(ParamInfo{"stripes", "noise_factor", 0, 100, "",
                  "trigger = this x the carpet's robust gradient noise, clamped to trigger_min..trigger_max"},
        p.noise_factor);
  visit(ParamInfo{"stripes", "trigger_min", 1, 255, "grey levels", "lowest adaptive trigger"}, p.trigger_min);
  visit(ParamInfo{"stripes", "trigger_max", 1, 255, "grey levels", "highest adaptive trigger (at least trigger_min)"},
        p.trigger_max);
  visit(ParamInfo{"stripes", "max_width_top", 1, 4096, "px", "widest stripe that is a line, at the top row"},
        p.max_width_top);
  visit(ParamInfo{"stripes", "max_width_bottom_fraction", 0, 1, "of the height",
                  "widest stripe at the bottom row (linear in between; a camera model replaces the rule)", true},
        p.max_width_bottom_fraction);
  visit(
      ParamInfo{
          "stripes", "wide_search_factor", 1, 10, "",
          "no camera model: stripes up to this x the rule's width are measured for the frame's own rule (1: off)"},
      p.wide_search_factor);
  visit(ParamInfo{"stripes", "width_fit_slack", 1, 10, "",
                  "such a stripe is a line if at most this x the frame's fitted width at its row"},
        p.width_fit_slack);
  visit(ParamInfo{"stripes", "fall_fraction", 0, 1, "",
                  "the falling edge must reach this fraction of the rising edge's strength"},
        p.fall_fraction);
  visit(ParamInfo{"stripes", "flank_px", 0, 64, "px", "how far beyond each edge the sides are sampled"}, p.flank_px);
  visit(ParamInfo{"stripes", "direction_scale_max", 1, 8, "px",
                  "largest scale of the gradient that gives a candidate's direction (1 = 3x3 Sobel)"},
        p.direction_scale_max);
  visit(ParamInfo{"stripes", "neighbour_directions", 0, 0, "",
                  "a candidate's direction from the stripes on both neighbouring scan lines where they lie on one line "
                  "with it"},
        p.neighbour_directions);
  visit(ParamInfo{"stripes", "neighbour_angle_deg", 0, 90, "deg", "the two chords to those stripes agree this well"},
        p.neighbour_angle_deg);
  visit(ParamInfo{"stripes", "neighbour_width_ratio", 1, 100, "", "and their widths are within this ratio of its own"},
        p.neighbour_width_ratio);
  visit(ParamInfo{"stripes", "edge_span", 1, 4, "px", "edges from S[i + span] - S[i - span] along the scan line"},
        p.edge_span);
  visit(ParamInfo{"stripes", "smoothing", 0, 0, "", "[1 2 1] smoothing along each scan line before the edges"},
        p.smoothing);
  visit(ParamInfo{"stripes", "box_radius_fraction", 0, 1, "",
                  "box mean before it, of this fraction of the widest stripe expected at the row (0: none)"},
        p.box_radius_fraction);
  visit(ParamInfo{"stripes", "box_radius_max", 0, kMaxStripeBoxRadius, "px", "cap on that box mean's radius"},
        p.box_radius_max);
  visit(ParamInfo{"stripes", "contrast_fraction", 0, 10, "of the trigger",
                  "the stripe's centre must be this much brighter than its brighter side"},
        p.contrast_fraction);
  visit(ParamInfo{"stripes", "green_side_fraction", 0, 4, "",
                  "colour: both sides at least this fraction of the carpet's median greenness"},
        p.green_side_fraction);
  visit(ParamInfo{"stripes", "white_chroma_ratio", 0, 10, "",
                  "colour: the centre's chroma at most this ratio of the sides' mean chroma, plus 8"},
        p.white_chroma_ratio);
  visit(ParamInfo{"stripes", "white_chroma_by_luma", 0, 0, "",
                  "colour: that chroma test on the sides' chroma per luma, times the centre's luma"},
        p.white_chroma_by_luma);
  visit(ParamInfo{"stripes", "white_greenness_ratio", 0, 10, "",
                  "colour: the centre's greenness at most this ratio of its greener side's, plus 4"},
        p.white_greenness_ratio);
  visit(ParamInfo{"stripes", "light_band_width_fraction", 0, 1, "of the width rule",
                  "a stripe wider than this across at its row that is also faint is a band of light"},
        p.light_band_width_fraction);
  visit(ParamInfo{"stripes", "light_band_contrast_ratio", 0, 1, "",
                  "faint: contrast below this ratio of the frame's upper-quartile stripe contrast (0: off)"},
        p.light_band_contrast_ratio);
  visit(ParamInfo{"stripes", "light_band_grey", 0, 0, "", "the band test on grey input too (and with use_colour off)"},
        p.light_band_grey);
  visit(ParamInfo{"stripes", "use_colour", 0, 0, "", "apply the colour tests to colour input"}, p.use_colour);
  visit(ParamInfo{"stripes", "max_candidates", 1, 1 << 20, "candidates", "cap per frame"}, p.max_candidates);
  visit(ParamInfo{"stripes", "record_rejected", 0, 0, "",
                  "keep the rejected candidates with their reasons (debug figures; the CLI turns it on)"},
        p.record_rejected);
}

template <typename P, typename Visit, detail::EnableFor<P, BoundaryParams> = 0>
void for_each_param(P& p, Visit&& visit) {
  visit(ParamInfo{"boundary", "enabled", 0, 0, "", "find the field boundary and ignore candidates above it"},
        p.enabled);
  visit(
      ParamInfo{"boundary", "run_fraction", 0, 1, "of the height", "a non-carpet run this long ends the carpet", true},
      p.run_fraction);
  visit(ParamInfo{"boundary", "grey", 0, 0, "",
                  "grey input too: its carpet is the lower image's median grey level, followed up each column"},
        p.grey);
  visit(ParamInfo{"boundary", "grey_band", 0.5, 20, "sigmas",
                  "grey input: carpet within this many sigmas of its step noise from the level its column reached"},
        p.grey_band);
  visit(ParamInfo{"boundary", "grey_run_fraction", 0, 1, "of the height", "grey input: run_fraction for it", true},
        p.grey_run_fraction);
  visit(ParamInfo{"boundary", "grey_outlier_columns", 0, 8, "columns",
                  "grey input: outlier_columns for it (a grey level is a weaker cue than green; 0: off)"},
        p.grey_outlier_columns);
  visit(ParamInfo{"boundary", "margin_px", 0, 4096, "px", "candidates may lie this far above the boundary"},
        p.margin_px);
  visit(ParamInfo{"boundary", "outlier_columns", 0, 8, "columns",
                  "a column's top is compared with the median of this many neighbours each side (0: off)"},
        p.outlier_columns);
  visit(ParamInfo{"boundary", "outlier_fraction", 0, 1, "of the height",
                  "a top this far above that median is an outlier and takes the median"},
        p.outlier_fraction);
}

template <typename P, typename Visit, detail::EnableFor<P, GroupingParams> = 0>
void for_each_param(P& p, Visit&& visit) {
  visit(ParamInfo{"grouping", "distance_px", 0, 100, "px", "inlier distance from the line: this + width_factor x width",
                  true},
        p.distance_px);
  visit(ParamInfo{"grouping", "width_factor", 0, 10, "", "the stripe-width share of the inlier distance"},
        p.width_factor);
  visit(ParamInfo{"grouping", "angle_deg", 0, 90, "deg", "inliers' direction agreement", true}, p.angle_deg);
  visit(ParamInfo{"grouping", "min_support", 2, 10000, "candidates", "fewest candidates on a segment"}, p.min_support);
  visit(ParamInfo{"grouping", "max_gap_px", 0, 1e5, "px", "a larger gap between neighbouring inliers splits a segment",
                  true},
        p.max_gap_px);
  visit(ParamInfo{"grouping", "min_length_px", 0, 1e5, "px", "shortest segment"}, p.min_length_px);
  visit(ParamInfo{"grouping", "extend_px", 0, 1000, "px", "each end is extended this far beyond its last inlier"},
        p.extend_px);
  visit(ParamInfo{"grouping", "max_segments", 1, 4096, "segments", "cap per frame"}, p.max_segments);
  visit(ParamInfo{"grouping", "max_hypotheses", 1, 1 << 20, "hypotheses", "cap per frame"}, p.max_hypotheses);
  visit(ParamInfo{"grouping", "merge_angle_deg", 0, 90, "deg", "merging collinear pieces: direction agreement"},
        p.merge_angle_deg);
  visit(ParamInfo{"grouping", "merge_distance_px", 0, 1e5, "px",
                  "merging: endpoint distance from the other piece's line"},
        p.merge_distance_px);
  visit(ParamInfo{"grouping", "merge_gap_px", 0, 1e5, "px", "merging: gap along the line (a robot standing on it)"},
        p.merge_gap_px);
}

template <typename P, typename Visit, detail::EnableFor<P, FeatureParams> = 0>
void for_each_param(P& p, Visit&& visit) {
  visit(
      ParamInfo{"features", "enabled", 0, 0, "", "find ellipses (centre circle, corner arcs) and L/T/X intersections"},
      p.enabled);
  visit(ParamInfo{"features", "max_segments", 0, 4096, "segments", "only the first this many segments (by support)"},
        p.max_segments);
  visit(ParamInfo{"features", "max_ellipses", 0, kMaxEllipses, "ellipses", "cap per frame"}, p.max_ellipses);
  visit(ParamInfo{"features", "max_chains", 0, 1024, "chains", "chains of turning segments tried as ellipses (cap)"},
        p.max_chains);
  visit(ParamInfo{"features", "chain_gap_px", 0, 1000, "px", "consecutive chords' ends at most this far apart"},
        p.chain_gap_px);
  visit(ParamInfo{"features", "chain_turn_min_deg", 0, 90, "deg", "consecutive chords turn at least this much"},
        p.chain_turn_min_deg);
  visit(ParamInfo{"features", "chain_turn_max_deg", 0, 90, "deg",
                  "and at most this much (a field corner turns 90; below chain_turn_min_deg: no chains)"},
        p.chain_turn_max_deg);
  visit(ParamInfo{"features", "chain_spread_min_deg", 0, 360, "deg", "a chain's turns add up to at least this"},
        p.chain_spread_min_deg);
  visit(ParamInfo{"features", "chain_min_segments", 2, 1000, "segments", "fewest chords in a chain"},
        p.chain_min_segments);
  visit(
      ParamInfo{
          "features", "grow_gate_fraction", 0, 10, "of the semi-minor axis",
          "a hypothesis takes single segments this close to its fit (plus chord_px) if the joint fit holds; 0: none"},
      p.grow_gate_fraction);
  visit(ParamInfo{"features", "max_grow_segments", 0, 4096, "segments", "single segments tried per hypothesis (cap)"},
        p.max_grow_segments);
  visit(ParamInfo{"features", "min_points", 6, 1 << 20, "candidates", "fewest candidates on an ellipse"}, p.min_points);
  visit(ParamInfo{"features", "max_points", 6, 1 << 20, "candidates", "candidates gathered per ellipse (cap)"},
        p.max_points);
  visit(ParamInfo{"features", "inlier_px", 0, 100, "px", "candidates this close (Sampson distance) are on the ellipse",
                  true},
        p.inlier_px);
  visit(ParamInfo{"features", "max_rms_px", 0, 100, "px", "an ellipse's residual RMS at most this", true},
        p.max_rms_px);
  visit(ParamInfo{"features", "min_coverage", 0, 1, "", "share of the ellipse's arc its candidates cover, at least"},
        p.min_coverage);
  visit(ParamInfo{"features", "max_axis_ratio", 1, 1000, "", "semi-major / semi-minor at most this"}, p.max_axis_ratio);
  visit(ParamInfo{"features", "max_axis_fraction", 0, 100, "of the diagonal", "semi-major at most this", true},
        p.max_axis_fraction);
  visit(ParamInfo{"features", "chord_px", 0, 100, "px",
                  "a segment whose ends and middle are this close to an ellipse is its chord, not a line"},
        p.chord_px);
  visit(ParamInfo{"features", "arc_pieces", 0, 0, "",
                  "replace an ellipse's chords by short pieces along its fitted arc, where its candidates are"},
        p.arc_pieces);
  visit(ParamInfo{"features", "arc_sagitta_px", 0, 100, "px", "an arc piece's middle at most this far from the arc",
                  true},
        p.arc_sagitta_px);
  visit(ParamInfo{"features", "arc_gap_px", 0, 1000, "px", "a larger gap between candidates along the arc ends a run",
                  true},
        p.arc_gap_px);
  visit(ParamInfo{"features", "arc_extend_px", 0, 1000, "px", "each run's ends go on this far along the arc"},
        p.arc_extend_px);
  visit(ParamInfo{"features", "max_arc_pieces", 0, 4096, "segments", "arc pieces per frame (cap)"}, p.max_arc_pieces);
  visit(ParamInfo{"features", "max_intersections", 0, 4096, "intersections", "cap per frame"}, p.max_intersections);
  visit(ParamInfo{"features", "intersection_gap_px", 0, 1000, "px",
                  "segments' extensions meet at most this far beyond their ends; ends are this close"},
        p.intersection_gap_px);
  visit(ParamInfo{"features", "intersection_min_angle_deg", 0, 90, "deg", "nearer to parallel: no intersection"},
        p.intersection_min_angle_deg);
}

template <typename P, typename Visit, detail::EnableFor<P, RobustParams> = 0>
void for_each_param(P& p, Visit&& visit) {
  for_each_param(p.scan, visit);
  for_each_param(p.stripes, visit);
  for_each_param(p.boundary, visit);
  for_each_param(p.grouping, visit);
  for_each_param(p.features, visit);
}

}  // namespace fieldline
