#pragma once
// Stage 2: transitions along the detection lines (the paper's Fig. 4 and 6).

#include <vector>

#include "fieldline/detection_lines.hpp"
#include "fieldline/image.hpp"

namespace fieldline {

/// A point found on a detection line, tagged with the index of that line (the paper stores
/// "the angle from its detection line"; the index identifies it exactly).
struct ScanPoint {
  int x = 0;
  int y = 0;
  int ray = 0;
  friend bool operator==(const ScanPoint& a, const ScanPoint& b) { return a.x == b.x && a.y == b.y && a.ray == b.ray; }
};

struct TransitionParams {
  /// Grey-level step that counts as a transition, 0..255. A transition is |A - B| > trigger
  /// (strictly), A the previous pixel on the ray, B the current one. The paper used 50 and
  /// warns that it "must be user adjustable because it depends on the environment light".
  int trigger = 50;
};

/// Throws std::invalid_argument naming "transitions.trigger" when out of 0..255.
void validate(const TransitionParams& params);

/// The paper's pseudocode: T1 = A - B, T2 = B - A, negatives clamped to 0, A = T1 OR T2.
/// One of T1, T2 is always 0, so the OR is |A - B|.
inline int grey_step(int previous, int current) {
  const int t1 = previous - current > 0 ? previous - current : 0;
  const int t2 = current - previous > 0 ? current - previous : 0;
  return t1 | t2;
}

/// Byte offsets of every ray pixel in one image layout (size, stride, pixel format), so that the
/// scan reads pixels without multiplying, and colour is converted only where the rays pass.
struct RayOffsets {
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;
  PixelFormat format = PixelFormat::grey8;
  std::vector<std::ptrdiff_t> offsets;  ///< parallel to DetectionLines::pixels

  bool matches(const DetectionLines& lines, const ImageView& image) const {
    return width == lines.width && height == lines.height && width == image.width && height == image.height &&
           stride == image.stride && format == image.format && offsets.size() == lines.pixels.size();
  }
};

/// Fills `offsets` for `image`'s layout (reusing its memory). `image` must have the size `lines`
/// was built for (else std::invalid_argument).
void make_ray_offsets(const DetectionLines& lines, const ImageView& image, RayOffsets& offsets);

/// Appends to `points` (cleared first) every transition on every ray of `lines`, rays in index
/// order, each from the origin outwards. The point is the current pixel B. Colour pixels are read
/// as their `luma` (yuyv8 and uyvy8: their Y), exactly as `to_grey` would convert them. `offsets` must match the
/// image's layout (see RayOffsets::matches; else std::invalid_argument).
void find_transitions(const ImageView& image, const DetectionLines& lines, const RayOffsets& offsets,
                      const TransitionParams& params, std::vector<ScanPoint>& points);

/// Convenience overload that builds the offsets on the fly (allocates).
void find_transitions(const ImageView& image, const DetectionLines& lines, const TransitionParams& params,
                      std::vector<ScanPoint>& points);

}  // namespace fieldline
