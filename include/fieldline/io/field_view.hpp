#pragma once
// The localization debug figure: the field seen from above with a pose estimate, its uncertainty,
// the ground truth, the observations and the tracker's hypotheses; and a whole sequence's paths.
// Everything is drawn into an rgb8 image in memory; encoding and writing it is the caller's job.
//
// View frame: x (along the field's length) to the right, y (left on the field) up, the field's
// centre at the image's centre pixel. The image covers the carpet plus `margin` on every side.

#include <optional>
#include <vector>

#include "fieldline/detection_lines.hpp"
#include "fieldline/geometry/camera.hpp"
#include "fieldline/geometry/field_model.hpp"
#include "fieldline/image.hpp"

namespace fieldline::io {

/// Largest width or height of a field view, so that an absurd scale cannot allocate gigabytes.
inline constexpr int kMaxFieldViewSide = 4096;

struct FieldViewOptions {
  double pixels_per_metre = 40;  ///< finite, > 0; the image must stay within kMaxFieldViewSide
  double margin = 0.5;           ///< metres shown beyond the carpet's edge on every side; finite, >= 0
};

struct FieldViewHypothesis {
  RobotPose pose;
  double weight = 0;  ///< relative: the largest finite weight in the frame is drawn brightest and largest
};

struct FieldViewFrame {
  const FieldModel* field = nullptr;  ///< required
  std::optional<RobotPose> estimate;  ///< a blue robot marker (circle + heading line)
  /// (x, y, theta) covariance of the estimate: the 2-sigma ellipse of (x, y) around it and the
  /// heading's 2-sigma wedge. Drawn only with an estimate; a non-finite matrix is skipped.
  std::optional<Matrix3> covariance;
  std::optional<RobotPose> truth;  ///< a green robot marker
  /// In the ROBOT frame: placed with the estimate (robot_to_field) and drawn as small red dots;
  /// without an estimate they have no place on the field and are not drawn.
  std::vector<FieldPoint> observations;
  std::vector<FieldViewHypothesis> hypotheses;  ///< small orange markers, brightness and size by weight
};

/// The field (green carpet, white line centres drawn with the field's line width at the scale,
/// arcs, spots) seen from above, x to the right, y up, with the frame's content. Non-finite poses
/// and points are skipped. Throws std::invalid_argument for a null field, invalid options, an
/// image over kMaxFieldViewSide, or a field with a non-finite or non-positive carpet size or a
/// negative line width.
Image draw_field_view(const FieldViewFrame& frame, const FieldViewOptions& options = {});

struct TrajectoryPlot {
  const FieldModel* field = nullptr;               ///< required
  std::vector<RobotPose> truth;                    ///< one per frame
  std::vector<std::optional<RobotPose>> estimate;  ///< one per frame; nullopt where the localizer had none
  std::vector<int> kidnap_frames;                  ///< indices into `truth`: the robot was carried to truth[frame]
};

/// The whole sequence: true path green (not joined across a kidnap, where the robot was carried),
/// estimated path blue (gaps where there is no estimate), a red cross at each kidnap frame's true
/// pose; same scale and orientation as draw_field_view. Throws as draw_field_view does, and for a
/// kidnap frame outside `truth`.
Image draw_trajectory_plot(const TrajectoryPlot& plot, const FieldViewOptions& options = {});

/// Field point to image pixel for these options (for tests and callers): the nearest pixel centre,
/// which may lie outside the image. Throws std::invalid_argument as draw_field_view does, and for a
/// non-finite point or one so far away that its pixel does not fit an int.
PixelPoint field_to_view_pixel(const FieldModel& field, const FieldViewOptions& options, const FieldPoint& p);

}  // namespace fieldline::io
