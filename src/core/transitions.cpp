#include "fieldline/transitions.hpp"

#include <stdexcept>
#include <string>

#include "param_ranges.hpp"

namespace fieldline {

void validate(const TransitionParams& params) { detail::check_param_ranges(params); }

void make_ray_offsets(const DetectionLines& lines, const ImageView& image, RayOffsets& offsets) {
  if (image.width != lines.width || image.height != lines.height) {
    throw std::invalid_argument("ray offsets need an image of the detection lines' size");
  }
  offsets.width = image.width;
  offsets.height = image.height;
  offsets.stride = image.stride;
  offsets.format = image.format;
  const std::ptrdiff_t bpp = bytes_per_pixel(image.format);
  offsets.offsets.resize(lines.pixels.size());
  for (std::size_t p = 0; p < lines.pixels.size(); ++p) {
    offsets.offsets[p] = lines.pixels[p].y * image.stride + lines.pixels[p].x * bpp;
  }
}

namespace {

// One scan, specialised per pixel format so that the inner loop has no format branch.
template <typename ReadGrey>
void scan(const std::uint8_t* data, const DetectionLines& lines, const std::ptrdiff_t* offsets, int trigger,
          ReadGrey read_grey, std::vector<ScanPoint>& points) {
  const PixelPoint* pixels = lines.pixels.data();
  for (int ray = 0; ray < lines.ray_count(); ++ray) {
    const std::uint32_t begin = lines.ray_begin[ray];
    const std::uint32_t end = lines.ray_begin[ray + 1];
    int previous = read_grey(data + offsets[begin]);
    for (std::uint32_t p = begin + 1; p < end; ++p) {
      const int current = read_grey(data + offsets[p]);
      if (grey_step(previous, current) > trigger) points.push_back({pixels[p].x, pixels[p].y, ray});
      previous = current;
    }
  }
}

}  // namespace

void find_transitions(const ImageView& image, const DetectionLines& lines, const RayOffsets& offsets,
                      const TransitionParams& params, std::vector<ScanPoint>& points) {
  points.clear();
  if (!offsets.matches(lines, image)) {
    throw std::invalid_argument("find_transitions: the ray offsets do not match the image's size, stride or format");
  }
  const std::ptrdiff_t* o = offsets.offsets.data();
  switch (image.format) {
    case PixelFormat::grey8:
      scan(
          image.data, lines, o, params.trigger, [](const std::uint8_t* p) { return int{p[0]}; }, points);
      break;
    case PixelFormat::rgb8:
      scan(
          image.data, lines, o, params.trigger, [](const std::uint8_t* p) { return int{luma(p[0], p[1], p[2])}; },
          points);
      break;
    case PixelFormat::bgr8:
      scan(
          image.data, lines, o, params.trigger, [](const std::uint8_t* p) { return int{luma(p[2], p[1], p[0])}; },
          points);
      break;
    case PixelFormat::rgba8:  // alpha ignored
      scan(
          image.data, lines, o, params.trigger, [](const std::uint8_t* p) { return int{luma(p[0], p[1], p[2])}; },
          points);
      break;
    case PixelFormat::bgra8:
      scan(
          image.data, lines, o, params.trigger, [](const std::uint8_t* p) { return int{luma(p[2], p[1], p[0])}; },
          points);
      break;
    case PixelFormat::yuyv8:  // every pixel's own Y is at its 2-byte offset
      scan(
          image.data, lines, o, params.trigger, [](const std::uint8_t* p) { return int{p[0]}; }, points);
      break;
    case PixelFormat::uyvy8:  // and one byte after it (U Y0 V Y1)
      scan(
          image.data, lines, o, params.trigger, [](const std::uint8_t* p) { return int{p[1]}; }, points);
      break;
  }
}

void find_transitions(const ImageView& image, const DetectionLines& lines, const TransitionParams& params,
                      std::vector<ScanPoint>& points) {
  RayOffsets offsets;
  make_ray_offsets(lines, image, offsets);
  find_transitions(image, lines, offsets, params, points);
}

}  // namespace fieldline
