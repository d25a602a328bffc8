#pragma once
// Randomised scenes: every scene draws its camera, line width, carpet, lighting, image faults
// and occluders from a distribution that a suite file writes down (bench/randomised_suite.yaml).
//
// The distribution is a list of families (camera, sun_bands, jpeg, robots, ...). Each family has
// a probability of being applied and a range [low, high] per parameter; the library's table
// (variation_families()) holds the defaults and the hard limits a suite file may not leave.
//
// Determinism: a scene's variation comes from SplitMix64(seed) alone, and every family draws its
// "applied?" number and all its parameters whether it is applied or not, so changing one
// family's probability or range never changes what another family draws.
//
// Ground truth (renderer.hpp, ground_truth): the painted lines' centre samples, visible unless
// something stands between them and the camera. How each family interacts with it:
//  - camera, distortion, line_width: change where and how wide the lines project; the truth is
//    projected through the same camera with the same line width, so it moves with them;
//  - robots, legs, ball, goal_nets: solid objects (a net is strings with gaps); a truth sample
//    is dropped when the ray from the camera to it hits one, exactly as the image is rendered;
//  - worn_paint: where the paint is worn away the carpet shows and the truth sample is dropped
//    (the test is at the line's centre, so a patch edge crossing a line obliquely leaves a few
//    pixels of partial paint next to the cut);
//  - carpet, stripes, dim, white_balance, vignetting, gradient, sun_bands, shadows,
//    gaussian_noise, salt_pepper, jpeg: change pixel values, never where a line is: the truth
//    is unchanged;
//  - defocus, motion_blur: spread a line symmetrically about its centre, which does not move;
//    their reach is capped at 3 px (the scorer's margin, ScoreParams::margin_px), so a detection
//    on a blurred edge still lies within half-width + margin of the truth.

#include <cstdint>
#include <string>
#include <vector>

#include "fieldline/geometry/camera.hpp"

namespace fieldline {

/// One parameter of a family: its default range, the limits a suite file's range must stay
/// within, and what it means (the suite file's comments and the loader's errors quote it).
struct VariationParameterInfo {
  const char* name;
  double low, high;  ///< default range
  double min, max;   ///< hard limits
  const char* meaning;
};

struct VariationFamilyInfo {
  const char* name;
  double probability;  ///< default
  std::vector<VariationParameterInfo> parameters;
  const char* meaning;
};

/// Every family, in drawing order.
const std::vector<VariationFamilyInfo>& variation_families();

/// A distribution: per family (in variation_families() order) a probability and one range per
/// parameter (in the family's parameter order).
struct VariationSpec {
  struct Family {
    double probability = 1;
    std::vector<std::pair<double, double>> ranges;
  };
  std::vector<Family> families;

  /// The table's defaults.
  static VariationSpec defaults();
  /// Index of a family or parameter by name; -1 if unknown.
  static int family_index(const std::string& family);
  static int parameter_index(int family, const std::string& parameter);
};

/// The families drawn for one scene: whether each was applied and its parameters' values.
struct SceneVariation {
  struct Family {
    bool applied = false;
    std::vector<double> values;                     ///< drawn even when not applied (see the determinism note)
    std::vector<std::pair<double, double>> ranges;  ///< the spec's, for objects that draw one value each
  };
  std::vector<Family> families;  ///< variation_families() order
  /// Directions that every scene draws uniformly (not in the suite file): radians.
  double stripe_angle = 0, band_angle = 0, gradient_angle = 0, motion_angle = 0, sun_azimuth = 0;

  bool applied(const std::string& family) const;
  /// A parameter's drawn value; throws std::invalid_argument for an unknown name.
  double value(const std::string& family, const std::string& parameter) const;
  /// A parameter's range in the spec the variation was drawn from.
  std::pair<double, double> range(const std::string& family, const std::string& parameter) const;
  /// The names of the applied families whose probability is below 1 (the report's rows), plus
  /// "white_robots" when a white robot stands in the scene.
  std::vector<std::string> applied_names(const VariationSpec& spec) const;
  bool white_robots = false;  ///< set by make_varied_scene
};

/// Draws a variation from SplitMix64(seed). Deterministic.
SceneVariation draw_variation(const VariationSpec& spec, std::uint64_t seed);

/// The drawn camera at a size: mount height, pitch and roll; focal length from the horizontal
/// field of view at that width (square pixels, centred principal point); k1 and k2 if the
/// distortion family is applied, halved until the distortion is monotonic out to the image's
/// corners and its inverse converges there (so a wide lens never folds the image).
PinholeCamera variation_camera(const SceneVariation& variation, int width, int height);

/// Validates a spec against the table's limits: throws std::invalid_argument naming the family
/// and parameter.
void validate_variation_spec(const VariationSpec& spec);

}  // namespace fieldline
