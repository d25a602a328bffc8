#pragma once
// Ray-casts a Scene into an image and derives its ground truth: the visible, unoccluded pieces of
// every painted line in image coordinates, with their projected half-width, and the field limits
// (the carpet's edge).

#include <string>
#include <vector>

#include "fieldline/image.hpp"
#include "fieldline/truth/feature_truth.hpp"
#include "fieldline/truth/scene.hpp"

namespace fieldline {

struct RenderOptions {
  bool colour = true;     ///< rgb8, else grey8 (luma of the colour render)
  int supersampling = 2;  ///< rays per pixel along each axis (1..4), for anti-aliased edges
};

/// Throws std::invalid_argument for supersampling outside 1..4.
Image render_scene(const Scene& scene, const RenderOptions& options = {});

/// A centre-line sample of a painted line, in pixels.
struct TruthSample {
  double u = 0, v = 0;
  double half_width = 0;  ///< projected half line width at this sample, pixels (0 for limits)
};

/// A run of consecutive visible samples along one line (occlusion and the image border cut lines
/// into several pieces).
struct TruthPiece {
  std::string line;  ///< the field line's name, e.g. "halfway line"
  std::vector<TruthSample> samples;
};

struct GroundTruth {
  int width = 0, height = 0;
  RobotPose pose;
  std::vector<TruthPiece> lines;   ///< painted lines and arcs
  std::vector<TruthPiece> limits;  ///< the carpet's edge
  FeatureTruth features;           ///< visible intersections and the arcs' ellipses (feature_truth.hpp)
  /// Sum of the pieces' polyline lengths where the projected width is at least `min_width_px`.
  double visible_line_length(double min_width_px = 2.0) const;
};

/// Samples every line every `ground_step` metres (0.02), keeps samples that project into the image,
/// in front of the camera and not hidden by a robot, ball or goal post, and thins them to about
/// `image_step` pixels (2) apart.
GroundTruth ground_truth(const Scene& scene, double ground_step = 0.02, double image_step = 2.0);

}  // namespace fieldline
