#pragma once
// OpenCV adapter, header-only: a cv::Mat's pixels as a fieldline::ImageView, without a copy.
// Only code that already uses OpenCV includes this header (the library itself never does, and
// does not link OpenCV); it needs OpenCV's core module.
//
//     cv::Mat frame = ...;                                   // CV_8UC3, OpenCV's BGR order
//     detector.detect(fieldline::view_of(frame), result);   // bgr8
//     detector.detect(fieldline::view_of(frame(cv::Rect(0, 100, 640, 380))), result);  // an ROI
//     detector.detect(fieldline::view_of(yuyv_mat, fieldline::PixelFormat::yuyv8), result);
//
// The view borrows the Mat's pixels: keep the Mat (or the Mat it is an ROI of) alive and
// unchanged in size while the view is used.

#include <opencv2/core.hpp>

#include <cstddef>
#include <stdexcept>
#include <string>

#include "fieldline/image.hpp"

namespace fieldline {

namespace opencv_detail {

inline const char* format_name(PixelFormat format) {
  switch (format) {
    case PixelFormat::grey8: return "grey8";
    case PixelFormat::rgb8: return "rgb8";
    case PixelFormat::bgr8: return "bgr8";
    case PixelFormat::yuyv8: return "yuyv8";
    case PixelFormat::rgba8: return "rgba8";
    case PixelFormat::bgra8: return "bgra8";
    case PixelFormat::uyvy8: return "uyvy8";
  }
  return "an unknown pixel format";
}

// "CV_8UC3", "CV_32FC1", ...
inline std::string type_name(const cv::Mat& mat) {
  static const char* const depths[] = {"8U", "8S", "16U", "16S", "32S", "32F", "64F", "16F"};
  const int depth = mat.depth();
  const std::string d = depth >= 0 && depth < 8 ? depths[depth] : std::to_string(depth);
  return "CV_" + d + "C" + std::to_string(mat.channels());
}

[[noreturn]] inline void refuse(const std::string& why) { throw std::invalid_argument("fieldline::view_of: " + why); }

}  // namespace opencv_detail

/// A view of `mat`'s pixels in `format`. The Mat must be non-empty, 2-D, of depth CV_8U, with the
/// format's channel count (grey8: 1; yuyv8, uyvy8: 2; rgb8, bgr8: 3; rgba8, bgra8: 4). Rows may be
/// padded or an ROI of a larger Mat (the view's stride is mat.step[0]); the pixels of a row must
/// be contiguous, as in every 2-D Mat. Throws std::invalid_argument with a one-line message
/// otherwise, or when the view is not readable (validate_image: e.g. an odd width for yuyv8).
inline ImageView view_of(const cv::Mat& mat, PixelFormat format) {
  using opencv_detail::refuse;
  if (mat.empty()) refuse("the Mat is empty");
  if (mat.dims != 2) refuse("the Mat has " + std::to_string(mat.dims) + " dimensions, not 2");
  if (mat.depth() != CV_8U) refuse("a " + opencv_detail::type_name(mat) + " Mat is not 8 bits per channel (CV_8U)");
  const int bpp = detail::bytes_per_pixel_or_zero(format);
  if (bpp == 0) refuse("unknown pixel format " + std::to_string(static_cast<int>(format)));
  const int channels = format == PixelFormat::yuyv8 || format == PixelFormat::uyvy8 ? 2 : bpp;
  if (mat.channels() != channels) {
    refuse("a " + opencv_detail::type_name(mat) + " Mat cannot be viewed as " + opencv_detail::format_name(format) +
           " (it needs " + std::to_string(channels) + " channel" + (channels == 1 ? "" : "s") + ")");
  }
  if (mat.step[1] != static_cast<std::size_t>(bpp) || mat.step[0] < static_cast<std::size_t>(mat.cols) * bpp) {
    refuse("the Mat's pixels within a row are not contiguous");
  }
  const ImageView view =
      ImageView::from(mat.ptr<std::uint8_t>(0), mat.cols, mat.rows, format, static_cast<std::ptrdiff_t>(mat.step[0]));
  try {
    validate_image(view);
  } catch (const std::invalid_argument& error) {
    refuse(error.what());
  }
  return view;
}

/// A view of `mat` in the format its type implies: CV_8UC1 grey8, CV_8UC3 bgr8 (OpenCV's order;
/// pass PixelFormat::rgb8 to the overload above for RGB data), CV_8UC4 bgra8. A CV_8UC2 Mat is
/// YUV 4:2:2 whose byte order the Mat does not say: it is refused here, view it with yuyv8 or
/// uyvy8 above. Other types are refused as above.
inline ImageView view_of(const cv::Mat& mat) {
  if (mat.depth() == CV_8U && mat.channels() == 2 && !mat.empty()) {
    opencv_detail::refuse("a CV_8UC2 Mat needs its YUV order: view_of(mat, PixelFormat::yuyv8) or uyvy8");
  }
  switch (mat.channels()) {
    case 1: return view_of(mat, PixelFormat::grey8);
    case 3: return view_of(mat, PixelFormat::bgr8);
    case 4: return view_of(mat, PixelFormat::bgra8);
    default: break;
  }
  if (mat.empty()) opencv_detail::refuse("the Mat is empty");
  opencv_detail::refuse("a " + opencv_detail::type_name(mat) +
                        " Mat has no pixel format (1, 3 or 4 channels of CV_8U)");
}

}  // namespace fieldline
