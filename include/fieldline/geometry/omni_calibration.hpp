#pragma once
// Building an omnidirectional camera's radius-to-distance table from an image of a calibration
// carpet: concentric white rings at known distances around the robot (as the cnc-msl team's
// CarpetCalibrator does). Steps: refine the image centre by fitting a circle to the first ring,
// take the median over angles of the radial grey profile, find its peaks, and pair them in order
// with the known distances.

#include <utility>
#include <vector>

#include "fieldline/geometry/camera.hpp"
#include "fieldline/image.hpp"

namespace fieldline {

struct RingSearchParams {
  double min_radius = 60;     ///< px: ignore the robot's body inside this radius
  double max_radius = 0;      ///< px: 0 = up to the nearest image border
  double radial_step = 0.25;  ///< px between profile samples
  int angle_steps = 720;      ///< directions sampled over the full circle
  double min_prominence = 3;  ///< grey levels a peak must rise above the lower of its two flanking valleys
};

/// A radial grey profile around a centre: median over the directions in `sectors` (pairs of
/// [from, to) angles in radians; empty = the full circle), which suppresses mirror struts.
struct RadialProfile {
  std::vector<double> radius;
  std::vector<double> value;
};

RadialProfile radial_profile(const ImageView& grey, double centre_u, double centre_v, const RingSearchParams& params,
                             const std::vector<std::pair<double, double>>& sectors = {});

/// Sub-pixel radii of the profile's peaks (parabola through the three samples at each local
/// maximum), in increasing order.
std::vector<double> find_ring_radii(const RadialProfile& profile, const RingSearchParams& params);

/// Refines the centre: fits a circle (algebraic least squares, outliers over 2 px dropped) to the
/// two edges of the first ring in every direction, three times. Returns (u, v).
std::pair<double, double> refine_ring_centre(const ImageView& grey, double centre_u, double centre_v,
                                             const RingSearchParams& params);

/// The table: (0 px, 0 m) at the centre, then each ring radius with its distance. Throws
/// std::invalid_argument if the counts differ.
OmniCalibration omni_calibration_from_rings(const std::vector<double>& ring_radii,
                                            const std::vector<double>& ring_distances, double centre_u, double centre_v,
                                            int width, int height);

}  // namespace fieldline
