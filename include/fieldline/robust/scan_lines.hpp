#pragma once
// Robust mode, stage 1: where to look. The paper's radial rays cover far parts of the field only
// sparsely, so the default is a grid: vertical scan lines (bottom to top, outwards from the
// robot, which also finds the field boundary) and horizontal ones, denser towards the top of the
// image, where lines appear thinner. (The scan lines themselves are private to the library.)

#include <cstdint>

#include "fieldline/detection_lines.hpp"

namespace fieldline {

enum class ScanPattern : std::uint8_t {
  grid,    ///< vertical and horizontal scan lines
  radial,  ///< the paper's detection lines (DetectionLineParams)
};

/// What the stripes are found in, along each scan line (StripeParams::signal).
enum class ScanSignal : std::uint8_t {
  luma,         ///< Y of BT.601
  min_channel,  ///< min(R, G, B): a white line is bright in all three channels, grass (sun-lit or
                ///< not) in green mostly, so a line keeps its contrast under green-tinted light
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

}  // namespace fieldline
