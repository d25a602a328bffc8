#pragma once
// numpy arrays as the detectors' input: a view on the array's own memory, never a copy.

#include <string>

#include <pybind11/numpy.h>

#include "fieldline/image.hpp"

namespace fieldline::python {

/// "grey", "rgb", "bgr", "yuyv", or "" to infer from the shape: H x W (or H x W x 1) grey,
/// H x W x 3 rgb, H x W x 2 yuyv. Throws std::invalid_argument for another name.
PixelFormat format_from_name(const std::string& name, int channels);
const char* format_name(PixelFormat format);

/// A view on `array`'s pixels: uint8, 2-D or 3-D, channels matching `format`, the channels and
/// pixels of a row packed (strides bpp and 1 byte), rows any positive stride of at least a row.
/// Throws std::invalid_argument (ValueError) naming what does not fit. The caller keeps `array`
/// alive while the view is used.
ImageView view_of(const pybind11::array& array, const std::string& format);

/// An owning image as a new H x W (grey) or H x W x 3 (rgb) uint8 array (a copy).
pybind11::array_t<std::uint8_t> to_array(const Image& image);

}  // namespace fieldline::python
