#pragma once
// Stage 1 of the paper's pipeline: the radial "detection lines" (Ribeiro & Lopes, Fig. 3).
// Only the pixels on these lines are ever read, which is what makes the method fast.

#include <cstdint>
#include <vector>

namespace fieldline {

/// Integer pixel coordinates; x to the right, y down, (0,0) the top-left pixel.
struct PixelPoint {
  int x = 0;
  int y = 0;
  friend bool operator==(PixelPoint a, PixelPoint b) { return a.x == b.x && a.y == b.y; }
  friend bool operator!=(PixelPoint a, PixelPoint b) { return !(a == b); }
};

/// Where the rays start.
enum class RayOrigin : std::uint8_t {
  bottom_centre,  ///< (W/2 rounded down, H-1), the paper's choice for a forward camera; rays fan
                  ///< over the upper half circle.
  centre,         ///< (W/2, H/2) rounded down, for omnidirectional cameras; rays over the full circle.
  pixel,          ///< `origin_x`, `origin_y`; rays fan over the upper half circle.
};

struct DetectionLineParams {
  /// Number of rays N, 2..1024. The paper's figure shows a dense fan; 64 is our default. The
  /// upper bound bounds the scan: at 640x480 about 400,000 ray pixels, each a possible transition.
  /// Upper half circle: theta_i = pi * i / (N - 1); full circle: theta_i = 2 pi i / N.
  int ray_count = 64;
  /// Where the rays start (see RayOrigin).
  RayOrigin origin = RayOrigin::bottom_centre;
  /// Origin pixel when `origin == RayOrigin::pixel`; must lie inside the image.
  int origin_x = 0;
  int origin_y = 0;
};

inline constexpr int kMaxRayCount = 1024;

/// Throws std::invalid_argument naming the field ("detection_lines.ray_count ...") when a value
/// is out of range. Image-dependent checks (a pixel origin inside the image) happen in
/// `make_detection_lines`.
void validate(const DetectionLineParams& params);

/// The rasterised rays for one image size. Ray i's pixels are
/// pixels[ray_begin[i] .. ray_begin[i+1]), from the origin outwards, origin included.
struct DetectionLines {
  int width = 0;
  int height = 0;
  PixelPoint origin;
  std::vector<PixelPoint> endpoints;     ///< one per ray
  std::vector<std::uint32_t> ray_begin;  ///< ray_count + 1 offsets into `pixels`
  std::vector<PixelPoint> pixels;        ///< all rays' pixels, concatenated

  int ray_count() const { return static_cast<int>(endpoints.size()); }
};

/// The origin pixel `params` selects in a width x height image. Throws std::invalid_argument
/// if a `pixel` origin lies outside the image.
PixelPoint ray_origin(int width, int height, const DetectionLineParams& params);

/// Where the ray from `origin` at angle `theta` (radians, from +x towards the top of the image,
/// i.e. direction (cos theta, -sin theta)) first leaves [0, W-1] x [0, H-1], rounded half away
/// from zero and clamped into the image.
PixelPoint ray_endpoint(int width, int height, PixelPoint origin, double theta);

/// Appends the pixels of the all-octant integer Bresenham line from `from` to `to`, both included.
void append_bresenham(PixelPoint from, PixelPoint to, std::vector<PixelPoint>& pixels);

/// Builds the rays for a width x height image (both >= 1) into `lines`, reusing its buffers.
/// Throws std::invalid_argument for invalid params or a pixel origin outside the image.
void make_detection_lines(int width, int height, const DetectionLineParams& params, DetectionLines& lines);

}  // namespace fieldline
