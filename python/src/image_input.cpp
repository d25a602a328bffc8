#include "image_input.hpp"

#include <cstring>
#include <stdexcept>

namespace py = pybind11;

namespace fieldline::python {

PixelFormat format_from_name(const std::string& name, int channels) {
  if (name.empty()) {
    if (channels == 1) return PixelFormat::grey8;
    if (channels == 3) return PixelFormat::rgb8;
    if (channels == 2) return PixelFormat::yuyv8;
    if (channels == 4) return PixelFormat::rgba8;
    throw std::invalid_argument(
        "image must be H x W (grey), H x W x 3 (rgb or bgr), H x W x 4 (rgba or bgra) or "
        "H x W x 2 (yuyv or uyvy), got " +
        std::to_string(channels) + " channels");
  }
  if (name == "grey" || name == "gray") return PixelFormat::grey8;
  if (name == "rgb") return PixelFormat::rgb8;
  if (name == "bgr") return PixelFormat::bgr8;
  if (name == "yuyv") return PixelFormat::yuyv8;
  if (name == "rgba") return PixelFormat::rgba8;
  if (name == "bgra") return PixelFormat::bgra8;
  if (name == "uyvy") return PixelFormat::uyvy8;
  throw std::invalid_argument("format must be 'grey', 'rgb', 'bgr', 'rgba', 'bgra', 'yuyv' or 'uyvy', got '" + name +
                              "'");
}

const char* format_name(PixelFormat format) {
  switch (format) {
    case PixelFormat::grey8: return "grey";
    case PixelFormat::rgb8: return "rgb";
    case PixelFormat::bgr8: return "bgr";
    case PixelFormat::yuyv8: return "yuyv";
    case PixelFormat::rgba8: return "rgba";
    case PixelFormat::bgra8: return "bgra";
    case PixelFormat::uyvy8: return "uyvy";
  }
  return "unknown";
}

ImageView view_of(const py::array& array, const std::string& format_text) {
  if (array.dtype().kind() != 'u' || array.itemsize() != 1) {
    throw std::invalid_argument("image must be a uint8 array, got dtype " + std::string(py::str(array.dtype())));
  }
  const py::ssize_t ndim = array.ndim();
  if (ndim != 2 && ndim != 3) {
    throw std::invalid_argument("image must be H x W, H x W x 2, 3 or 4, got " + std::to_string(ndim) + " dimensions");
  }
  const int channels = ndim == 2 ? 1 : static_cast<int>(array.shape(2));
  const PixelFormat format = format_from_name(format_text, channels);
  const int bpp = bytes_per_pixel(format);
  if (channels != bpp) {
    throw std::invalid_argument(std::string("format '") + format_name(format) + "' needs " +
                                (bpp == 1 ? "an H x W (or H x W x 1)" : "an H x W x " + std::to_string(bpp)) +
                                " array, got " + std::to_string(channels) + " channels");
  }
  if (array.shape(0) > kMaxImageSide || array.shape(1) > kMaxImageSide) {
    throw std::invalid_argument("image sides must be at most " + std::to_string(kMaxImageSide) + " pixels");
  }
  ImageView view;
  view.width = static_cast<int>(array.shape(1));
  view.height = static_cast<int>(array.shape(0));
  view.format = format;
  view.data = static_cast<const std::uint8_t*>(array.data());
  if (view.empty()) {
    view.stride = static_cast<std::ptrdiff_t>(view.width) * bpp;
    return view;
  }
  // Pixels and channels must be packed; rows may be padded (a crop of a wider image).
  if (ndim == 3 && array.shape(2) > 1 && array.strides(2) != 1) {
    throw std::invalid_argument("image channels must be packed (channel stride 1 byte, got " +
                                std::to_string(array.strides(2)) + "); pass numpy.ascontiguousarray(image)");
  }
  if (view.width > 1 && array.strides(1) != bpp) {
    throw std::invalid_argument("image pixels must be packed (pixel stride " + std::to_string(bpp) + " bytes, got " +
                                std::to_string(array.strides(1)) + "); pass numpy.ascontiguousarray(image)");
  }
  const std::ptrdiff_t row = static_cast<std::ptrdiff_t>(view.width) * bpp;
  view.stride = view.height > 1 ? static_cast<std::ptrdiff_t>(array.strides(0)) : row;
  if (view.stride < row) {
    throw std::invalid_argument("image row stride must be at least a row (" + std::to_string(row) + " bytes), got " +
                                std::to_string(array.strides(0)) + "; pass numpy.ascontiguousarray(image)");
  }
  validate_image(view);
  return view;
}

py::array_t<std::uint8_t> to_array(const Image& image) {
  const int bpp = image.empty() ? 1 : bytes_per_pixel(image.format());
  std::vector<py::ssize_t> shape{image.height(), image.width()};
  if (bpp > 1) shape.push_back(bpp);
  py::array_t<std::uint8_t> out(shape);
  if (!image.empty())
    std::memcpy(out.mutable_data(), image.data(), static_cast<std::size_t>(image.stride()) * image.height());
  return out;
}

}  // namespace fieldline::python
