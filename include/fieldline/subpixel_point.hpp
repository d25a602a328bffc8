#pragma once
// A point in pixel coordinates with sub-pixel precision: u right, v down, (0, 0) the centre of the
// top-left pixel. Shared by robust mode's segments and the field features found from them.

namespace fieldline {

struct SubpixelPoint {
  double x = 0, y = 0;
};

}  // namespace fieldline
