#pragma once
// The paper's figures as pictures: drawing turns a result (data) into RGB images. Nothing is
// written to disk here; `fieldline detect --debug-dir` encodes and writes them.

#include "fieldline/image.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"

namespace fieldline {

struct Rgb {
  std::uint8_t red = 0, green = 0, blue = 0;
};

/// Primitives on an rgb8 image; pixels outside the image are skipped.
void draw_pixel(Image& canvas, int x, int y, Rgb colour);
void draw_line(Image& canvas, PixelPoint from, PixelPoint to, Rgb colour);
/// A filled square of side 2 * radius + 1 centred on `at`.
void draw_dot(Image& canvas, PixelPoint at, int radius, Rgb colour);

/// `image` as an rgb8 canvas (grey is replicated; bgr8 and bgra8 are reordered, alpha dropped;
/// yuyv8 and uyvy8 are converted).
Image to_rgb_canvas(const ImageView& image);

/// Fig. 3: the detection lines on the image.
Image draw_detection_lines_figure(const ImageView& image, const PaperResult& result);
/// Fig. 4: every transition point.
Image draw_transitions_figure(const ImageView& image, const PaperResult& result);
/// Fig. 5: the selection grid and the kept points.
Image draw_selection_grid_figure(const ImageView& image, const PaperResult& result, int cell_size);
/// Fig. 8: the segments, coloured from blue (counter 1) to red (the highest counter), the
/// highest drawn last so that they stay on top.
Image draw_segments_figure(const ImageView& image, const PaperResult& result);

/// Robust mode's candidates: accepted in yellow, rejected coloured by reason (reject_colour), and
/// the field boundary in blue.
Image draw_robust_candidates_figure(const ImageView& image, const RobustResult& result);
/// Robust mode's segments, coloured by confidence (heat_colour), over the field boundary.
Image draw_robust_segments_figure(const ImageView& image, const RobustResult& result);
/// Robust mode's field features: straight segments in grey, chords of an ellipse in magenta, each
/// ellipse in cyan (bright where its candidates cover the arc, dark elsewhere), intersections as
/// squares: L red, T yellow, X blue.
Image draw_robust_features_figure(const ImageView& image, const RobustResult& result);
/// The colour each rejection reason is drawn in (grey for "not on a line").
Rgb reject_colour(RejectReason reason);

/// Colour ramp for a value in [0, 1]: blue, cyan, green, yellow, red.
Rgb heat_colour(double value);

}  // namespace fieldline
