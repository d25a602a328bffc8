#pragma once
// Robust mode's stage 8: field features (fieldline/field_features.hpp) from the grouped segments
// and the line candidates (private to the library; the tests use the free functions directly).

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fieldline/field_features.hpp"
#include "fieldline/robust_detector.hpp"

namespace fieldline::robust {

/// Sets rms_px, points and arc_bins from the points.
void measure_ellipse(const SubpixelPoint* points, std::size_t count, FieldEllipse& ellipse);

/// The intersections of the first params.max_segments segments that are not chords (circle < 0),
/// appended to `out` (cleared first), at most params.max_intersections.
void find_intersections(const std::vector<RobustSegment>& segments, const FeatureParams& params,
                        std::vector<FieldIntersection>& out);

/// The whole stage over one frame's result, with its buffers kept between frames.
class FieldFeatureStage {
 public:
  /// Reads result.candidates, marks chords in result.segments and overwrites result.features
  /// (the detector times it as RobustStage::features).
  void run(const FeatureParams& params, RobustResult& result);

 private:
  void find_ellipses(const FeatureParams& params, RobustResult& result);
  // Replaces each ellipse's chords by pieces along its arc (FeatureParams::arc_pieces).
  void replace_chords_by_arcs(const FeatureParams& params, RobustResult& result);
  bool arc_pieces_of(const FeatureParams& params, const RobustResult& result, std::size_t ellipse, std::size_t budget);
  // The RMS distance of points_ from `ellipse`.
  double points_rms(const FieldEllipse& ellipse) const;
  // Adds to points_ the free candidates within chord_px of segment `index`.
  void append_segment_candidates(const FeatureParams& params, const RobustResult& result, std::size_t index,
                                 std::vector<SubpixelPoint>& points, std::vector<std::uint32_t>& members) const;
  // Takes into points_ the single segments near `ellipse` whose candidates keep the joint fit
  // within max_rms_px, nearest first, refitting `ellipse` after each.
  // (at most max_axis_fraction x `diagonal`, the image's).
  void grow_by_segments(const FeatureParams& params, const RobustResult& result, std::size_t n, double diagonal,
                        FieldEllipse& ellipse);
  // Gathers the free candidates near `ellipse` into points_ (indices in members_).
  void gather_on_ellipse(const FeatureParams& params, const std::vector<LineCandidate>& candidates,
                         const FieldEllipse& ellipse);

  struct End {
    int segment = -1, end = 0;  // end 0: start, 1: end
  };
  std::vector<End> neighbour_;                  // per segment end (2 s + e): its mutual best chain neighbour
  std::vector<std::uint8_t> visited_;           // per segment: already in a chain
  std::vector<int> chain_;                      // one chain's segments in order
  std::vector<std::uint8_t> chain_end_;         // the end of each through which the chain leaves it
  std::vector<SubpixelPoint> chain_points_;     // every chain's candidates, chain after chain
  std::vector<std::uint32_t> chain_members_;    // and their indices
  std::vector<std::size_t> chain_begin_;        // chain c's are [chain_begin_[c], chain_begin_[c + 1])
  std::vector<std::uint8_t> chain_used_;        // per chain: in a hypothesis already
  std::vector<int> segment_chain_;              // per segment: its chain, or -1
  std::vector<std::uint8_t> in_hypothesis_;     // per segment: its candidates are in points_, or it was tried
  std::vector<SubpixelPoint> points_;           // the points of the ellipse being fitted
  std::vector<std::uint32_t> members_;          // their candidates
  std::vector<std::uint8_t> taken_;             // per candidate: on an accepted ellipse
  std::vector<std::uint32_t> ellipse_members_;  // every accepted ellipse's candidates, ellipse after ellipse,
  std::array<std::size_t, kMaxEllipses + 1> ellipse_begin_{};  // ellipse e's from ellipse_begin_[e] (found order)
  std::array<int, kMaxEllipses> found_order_{};  // result.features.ellipses[r] was the found_order_[r]-th found
  struct ArcSample {
    double t;              // parametric angle on the ellipse
    double width;          // the candidate's stripe width
    SubpixelPoint on_arc;  // the ellipse's point at t
  };
  std::vector<ArcSample> arc_;         // one ellipse's candidates, by t
  std::vector<double> widths_;         // one run's widths (for the median)
  std::vector<double> gaps_;           // the arc between neighbouring samples of one ellipse, px
  std::vector<RobustSegment> pieces_;  // every ellipse's arc pieces, before they enter the segment list
};

}  // namespace fieldline::robust
