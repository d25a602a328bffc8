#pragma once
// The paper's field-line detector (Ribeiro & Lopes), stage by stage:
//   1. detection lines   (detection_lines.hpp)  radial rays from the bottom centre
//   2. transitions       (transitions.hpp)      |A - B| > trigger along each ray
//   3. selection grid    (selection_grid.hpp)   one point per 20 px cell
//   4. sort              (selection_grid.hpp)   by y, then x
//   5. collinearity      (collinearity.hpp)     triples from different rays with |d| < tolerance
//   6. segments          (collinearity.hpp)     start, end, counter, merged by rules (a)-(d)
//   7. ranking           (collinearity.hpp)     highest counter first: the field lines and limits
//
// Degenerate input: an image smaller than 2x2 (including 0x0) gives an empty result (no rays,
// no points, no segments) and is not an error; an image without transitions gives no segments.
// A view that cannot be read (null data, short stride, size over the caps in image.hpp) throws
// std::invalid_argument, as does a pixel origin outside the image.

#include <memory>
#include <vector>

#include "fieldline/collinearity.hpp"
#include "fieldline/detection_lines.hpp"
#include "fieldline/image.hpp"
#include "fieldline/selection_grid.hpp"
#include "fieldline/transitions.hpp"

namespace fieldline {

/// All parameters of the paper mode; the defaults are the paper's values.
struct PaperParams {
  DetectionLineParams detection_lines;
  TransitionParams transitions;
  SelectionGridParams selection_grid;
  CollinearityParams collinearity;
};

/// Throws std::invalid_argument naming the first offending field.
void validate(const PaperParams& params);

/// Wall time of each stage of the last frame, in microseconds. Always measured.
struct StageTimings {
  double scan_us = 0;       ///< detection lines (cached per image layout) and transitions; colour is
                            ///< converted to grey only on the rays' pixels, inside the scan
  double select_us = 0;     ///< selection grid and sort
  double collinear_us = 0;  ///< triple search, segments and ranking
  double total_us = 0;      ///< the whole frame, from input to ranked segments
};

/// Everything the paper mode produces for one image; every intermediate result can be drawn.
struct PaperResult {
  int width = 0;
  int height = 0;
  PixelPoint origin;                      ///< where the rays start
  std::vector<PixelPoint> ray_endpoints;  ///< one per detection line, in ray order
  std::vector<ScanPoint> transitions;     ///< every transition, rays in order, each outwards
  std::vector<ScanPoint> points;          ///< the kept points, sorted by y then x
  int grid_columns = 0;                   ///< selection grid size, in cells
  int grid_rows = 0;
  int search_points = 0;          ///< kept points that entered the triple search (cap)
  std::vector<Segment> segments;  ///< ranked: highest counter first
  StageTimings timing;
};

/// The paper mode as one object. Parameters are validated once, in the constructor. Working
/// buffers live in a private state: after the first frame of a given layout no memory is
/// allocated. Not thread-safe; use one detector per thread.
class PaperDetector {
 public:
  /// Throws std::invalid_argument for out-of-range parameters.
  explicit PaperDetector(const PaperParams& params = {});
  ~PaperDetector();
  PaperDetector(const PaperDetector& other);
  PaperDetector& operator=(const PaperDetector& other);
  PaperDetector(PaperDetector&& other) noexcept;
  PaperDetector& operator=(PaperDetector&& other) noexcept;

  /// Detects segments in `image` (any PixelFormat; colour is read through `luma`, yuyv8 and
  /// uyvy8 through their Y). `result` is overwritten; pass the same object every frame to reuse
  /// its memory.
  void detect(const ImageView& image, PaperResult& result);

  const PaperParams& params() const { return params_; }
  /// The detection lines of the last image size seen.
  const DetectionLines& detection_lines() const;

 private:
  struct State;  // detection lines, ray offsets, grid, collinearity search, scratch (src/core)
  PaperParams params_;
  std::unique_ptr<State> state_;
};

}  // namespace fieldline
