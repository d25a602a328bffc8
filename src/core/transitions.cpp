#include "fieldline/transitions.hpp"

#include <stdexcept>
#include <string>

namespace fieldline {

void validate(const TransitionParams& params) {
  if (params.trigger < 0 || params.trigger > 255) {
    throw std::invalid_argument("transitions.trigger must be in 0..255, got " + std::to_string(params.trigger));
  }
}

void find_transitions(const ImageView& grey, const DetectionLines& lines, const TransitionParams& params,
                      std::vector<ScanPoint>& points) {
  points.clear();
  if (grey.format != PixelFormat::grey8 || grey.width != lines.width || grey.height != lines.height) {
    throw std::invalid_argument("find_transitions needs a grey8 image of the detection lines' size");
  }
  const int trigger = params.trigger;
  for (int ray = 0; ray < lines.ray_count(); ++ray) {
    const std::uint32_t begin = lines.ray_begin[ray];
    const std::uint32_t end = lines.ray_begin[ray + 1];
    int previous = grey.row(lines.pixels[begin].y)[lines.pixels[begin].x];
    for (std::uint32_t p = begin + 1; p < end; ++p) {
      const PixelPoint pixel = lines.pixels[p];
      const int current = grey.row(pixel.y)[pixel.x];
      if (grey_step(previous, current) > trigger) points.push_back({pixel.x, pixel.y, ray});
      previous = current;
    }
  }
}

}  // namespace fieldline
