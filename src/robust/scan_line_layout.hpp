#pragma once
// Robust mode's scan lines for one image layout (private to the library): built once per layout
// from ScanLineParams, read every frame.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "fieldline/detection_lines.hpp"
#include "fieldline/image.hpp"
#include "fieldline/robust/scan_lines.hpp"
#include "fieldline/subpixel_point.hpp"

namespace fieldline {

/// Scan lines as pixel runs, with their byte offsets for one image layout.
struct ScanLines {
  int width = 0, height = 0;
  std::ptrdiff_t stride = 0;
  PixelFormat format = PixelFormat::grey8;
  std::vector<PixelPoint> pixels;
  std::vector<std::ptrdiff_t> offsets;  ///< byte offset of each pixel in the layout
  std::vector<std::uint32_t> begin;     ///< count() + 1 offsets into `pixels`
  std::vector<std::uint8_t> vertical;   ///< per scan line: 1 for a bottom-to-top column
  /// Per scan line: its first pixel and, for a grid line, the step to the next pixel ({0, 0} for
  /// the radial pattern's rays). Per-frame code computes a grid line's pixels from these rather
  /// than reading `pixels` and `offsets`, which are large and, in a frame's cold cache, slow.
  std::vector<PixelPoint> start, step;
  /// Per scan line: its unit direction (a grid line's from its step, a ray's from its end pixels;
  /// (1, 0) for a line of one pixel).
  std::vector<SubpixelPoint> unit;
  int column_step = 1;  ///< pixels between two samples of a column
  int count() const { return static_cast<int>(vertical.size()); }
  /// Pixel i of scan line `scan`, and its byte offset in the layout.
  PixelPoint pixel_of(int scan, int i) const {
    const auto s = static_cast<std::size_t>(scan);
    if (step[s].x == 0 && step[s].y == 0) return pixels[begin[s] + static_cast<std::uint32_t>(i)];
    return {start[s].x + i * step[s].x, start[s].y + i * step[s].y};
  }
  std::ptrdiff_t offset_of(int scan, int i) const {
    const auto s = static_cast<std::size_t>(scan);
    if (step[s].x == 0 && step[s].y == 0) return offsets[begin[s] + static_cast<std::uint32_t>(i)];
    const PixelPoint p = pixel_of(scan, i);
    return p.y * stride + p.x * static_cast<std::ptrdiff_t>(bytes_per_pixel(format));
  }
  bool matches(const ImageView& image) const {
    return width == image.width && height == image.height && stride == image.stride && format == image.format;
  }
};

/// Builds the scan lines for `image`'s layout into `lines`, reusing memory.
void make_scan_lines(const ImageView& image, const ScanLineParams& params, ScanLines& lines);

}  // namespace fieldline
