#pragma once
// Robust mode, stage 1: where to look. The paper's radial rays cover far parts of the field only
// sparsely, so the default is a grid: vertical scan lines (bottom to top, outwards from the
// robot, which also finds the field boundary) and horizontal ones, denser towards the top of the
// image, where lines appear thinner.

#include <cstdint>
#include <vector>

#include "fieldline/detection_lines.hpp"
#include "fieldline/image.hpp"

namespace fieldline {

enum class ScanPattern : std::uint8_t {
  grid,    ///< vertical and horizontal scan lines
  radial,  ///< the paper's detection lines (DetectionLineParams)
};

struct ScanLineParams {
  ScanPattern pattern = ScanPattern::grid;
  /// Pixels between vertical scan lines; 0 = automatic, max(4, W / 64) (10 px at 640 wide).
  int column_spacing = 0;
  /// Rows between two samples of a vertical scan line (1..4). 2 halves the memory a frame's
  /// columns touch, the scan's largest cost: about 30 % less time per 640x480 frame, but recall on
  /// the standard suite falls by up to 0.13 and TORSO-21 image 1's F1 from 0.74 to 0.69 (thin,
  /// blurred lines lose their edges), so the default keeps every row.
  int column_step = 1;
  /// Pixels between horizontal scan lines at the bottom row; 0 = automatic, max(4, H / 30).
  int row_spacing = 0;
  /// Spacing at the top row as a fraction of the bottom spacing (0.1..1): denser near the horizon.
  double top_row_spacing_fraction = 0.5;
  /// The rays of the radial pattern.
  DetectionLineParams radial;
};

/// Throws std::invalid_argument naming the field when a value is out of range.
void validate(const ScanLineParams& params);

/// Scan lines as pixel runs, with their byte offsets for one image layout.
struct ScanLines {
  int width = 0, height = 0;
  std::ptrdiff_t stride = 0;
  PixelFormat format = PixelFormat::grey8;
  std::vector<PixelPoint> pixels;
  std::vector<std::ptrdiff_t> offsets;   ///< byte offset of each pixel in the layout
  std::vector<std::uint32_t> begin;      ///< count() + 1 offsets into `pixels`
  std::vector<std::uint8_t> vertical;    ///< per scan line: 1 for a bottom-to-top column
  /// Per scan line: its first pixel and, for a grid line, the step to the next pixel ({0, 0} for
  /// the radial pattern's rays). Per-frame code computes a grid line's pixels from these rather
  /// than reading `pixels` and `offsets`, which are large and, in a frame's cold cache, slow.
  std::vector<PixelPoint> start, step;
  int column_step = 1;                   ///< pixels between two samples of a column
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
