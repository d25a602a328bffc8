#pragma once
// Field features for localization, found by robust mode after line grouping (stage 8):
//
//  - ellipses: the centre circle (and corner arcs) as the image ellipse of its painted centre
//    line, fitted to the line candidates along a chain of short, turning segments (Halir and
//    Flusser's numerically stable direct least-squares ellipse fit), accepted only when the
//    candidates' geometric residual (Sampson distance) is small and they cover enough of the
//    ellipse's arc. The segments that were its chords are replaced by short pieces along the
//    fitted arc, over the runs of its candidates (FeatureParams::arc_pieces), marked
//    (RobustSegment::circle) so that nobody takes them for straight lines; they stay in the
//    segment list, so that point-based localization sees the circle where it was seen. Without
//    arc_pieces the chords themselves stay, marked.
//  - intersections: pairs of straight segments whose extensions meet within a small gap, at an
//    angle, classified L (both end there), T (one ends on the other's interior) or X (both cross).
//
// Every loop is capped by a FeatureParams field; the stage allocates nothing once warm.
// Paper mode computes no features (its JSON has an empty "features" object).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fieldline/subpixel_point.hpp"

namespace fieldline {

/// Largest FeatureParams::max_ellipses.
inline constexpr int kMaxEllipses = 8;

struct FeatureParams {
  bool enabled = true;     ///< false: no features, no segment marked
  int max_segments = 128;  ///< only the first this many segments (by support) are looked at
  // Circles and arcs.
  int max_ellipses = 3;              ///< cap per frame (the centre circle, a corner arc or two)
  int max_chains = 16;               ///< chains of turning segments tried as ellipses, per frame
  double chain_gap_px = 32;          ///< endpoints of consecutive chords at most this far apart
  double chain_turn_min_deg = 3;     ///< consecutive chords turn at least this much,
  double chain_turn_max_deg = 50;    ///< and at most this much (a field corner turns 90)
  double chain_spread_min_deg = 20;  ///< a chain turns by at least this much in all
  int chain_min_segments = 3;        ///< chords per chain
  /// A hypothesis then takes single segments near its fit, nearest first, each kept if the joint
  /// fit stays within max_rms_px (a far circle's chords, parted by occluders, worn paint or the
  /// halfway line, form no chain): a segment is near when its ends and middle lie within this
  /// fraction of the fit's semi-minor axis plus chord_px. 0: no segment is added.
  double grow_gate_fraction = 0.25;
  int max_grow_segments = 16;    ///< segments tried per hypothesis (cap)
  int min_points = 12;           ///< candidates on an ellipse
  int max_points = 1024;         ///< candidates gathered per ellipse (cap)
  double inlier_px = 2.5;        ///< candidates this close (Sampson distance) belong to the ellipse
  double max_rms_px = 1.2;       ///< accepted: residual RMS of its candidates at most this
  double min_coverage = 0.3;     ///< accepted: share of its arc (36 bins of the parametric angle) covered
  double max_axis_ratio = 25;    ///< accepted: semi-major / semi-minor at most this
  double max_axis_fraction = 2;  ///< accepted: semi-major at most this x the image diagonal
  double chord_px = 4;           ///< a segment is a chord when its ends and middle lie this close to it
  /// Replace an ellipse's chords in the segment list by short pieces along its fitted arc, over
  /// the runs of its candidates (a chord strays from the arc by its sagitta; a piece does not).
  bool arc_pieces = true;
  double arc_sagitta_px = 0.5;  ///< a piece's middle lies at most this far from the arc
  double arc_gap_px = 32;       ///< a larger gap between neighbouring candidates along the arc ends a run
  double arc_extend_px = 5;     ///< each run's ends go on this far along the arc (as grouping.extend_px)
  /// Pieces per frame (cap), all ellipses together, best ellipse first; one whose pieces do not fit
  /// keeps its chords. The segment list can so hold grouping.max_segments + this many.
  int max_arc_pieces = 64;
  // Intersections.
  int max_intersections = 64;              ///< cap per frame
  double intersection_gap_px = 28;         ///< a segment's extension reaches this far beyond its end
  double intersection_min_angle_deg = 25;  ///< nearer to parallel: no intersection
};

/// An ellipse in the image: points centre + R(angle) (semi_major cos t, semi_minor sin t).
struct FieldEllipse {
  SubpixelPoint centre;
  double semi_major = 0, semi_minor = 0;  ///< pixels, semi_major >= semi_minor > 0
  double angle = 0;                       ///< radians, of the major axis from +x towards +y (down), in (-pi/2, pi/2]
  double rms_px = 0;                      ///< RMS Sampson distance of its candidates, pixels
  int points = 0;                         ///< candidates on it
  int chords = 0;                         ///< segments marked as its (its arc pieces, or its chords if they stay)
  /// Which of kArcBins equal ranges of the parametric angle t (bin k: t in [k, k + 1) * 2 pi / kArcBins)
  /// hold candidates: bit k set. coverage = set bits / kArcBins.
  std::uint64_t arc_bins = 0;
  static constexpr int kArcBins = 36;
  double coverage() const;
  /// The point at parametric angle t (radians).
  SubpixelPoint point_at(double t) const;
};

enum class IntersectionType : std::uint8_t {
  l_corner,    ///< both segments end there
  t_junction,  ///< one ends on the other's interior
  x_crossing,  ///< both cross
};
/// "L", "T", "X".
const char* intersection_type_name(IntersectionType type);

struct FieldIntersection {
  SubpixelPoint at;  ///< where the two segments' lines meet, pixels
  IntersectionType type = IntersectionType::l_corner;
  /// Indices into RobustResult::segments. For a T, `first` is the stem (the segment that ends).
  int first = -1, second = -1;
  double angle_deg = 0;  ///< between the two segments, in [intersection_min_angle_deg, 90]
};

/// Halir and Flusser's direct least-squares ellipse fit ("Numerically stable direct least squares
/// fitting of ellipses", WSCG 1998) to `count` points (centred and scaled first). Sets the
/// ellipse's geometry only (centre, axes, angle; not rms_px, points, chords or arc_bins). False
/// for fewer than 6 points or when the best conic is not an ellipse. Exact points of an ellipse
/// give it back to rounding.
bool fit_ellipse(const SubpixelPoint* points, std::size_t count, FieldEllipse& out);

/// First-order geometric (Sampson) distance of (x, y) from the ellipse, pixels.
double ellipse_distance(const FieldEllipse& ellipse, double x, double y);

/// The parametric angle t in [0, 2 pi) of (x, y) about the ellipse's centre.
double ellipse_parameter(const FieldEllipse& ellipse, double x, double y);

struct FieldFeatures {
  std::vector<FieldEllipse> ellipses;            ///< best first (most candidates)
  std::vector<FieldIntersection> intersections;  ///< in the order of their segments' support
  void clear() {
    ellipses.clear();
    intersections.clear();
  }
};

}  // namespace fieldline
