#pragma once
// Images: a non-owning view for the detector's input and an owning image for results
// and decoded files. Pixels are 8 bit per channel, rows top to bottom.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace fieldline {

enum class PixelFormat : std::uint8_t {
  grey8,  ///< one byte per pixel, 0 = black
  rgb8,   ///< three bytes per pixel: red, green, blue
  bgr8,   ///< three bytes per pixel: blue, green, red (OpenCV's order)
  yuyv8,  ///< YUV 4:2:2 packed as Y0 U Y1 V for each pair of pixels (NAO robots' cameras), full
          ///< range (JPEG/JFIF convention); the width must be even
  rgba8,  ///< four bytes per pixel: red, green, blue, alpha (alpha is ignored)
  bgra8,  ///< four bytes per pixel: blue, green, red, alpha (alpha is ignored; OpenCV's CV_8UC4)
  uyvy8,  ///< YUV 4:2:2 packed as U Y0 V Y1 for each pair of pixels, full range like yuyv8; the
          ///< width must be even
};

namespace detail {
/// bytes_per_pixel without the throw: 0 for a value outside the enum.
constexpr int bytes_per_pixel_or_zero(PixelFormat format) {
  switch (format) {
    case PixelFormat::grey8: return 1;
    case PixelFormat::yuyv8:
    case PixelFormat::uyvy8: return 2;
    case PixelFormat::rgb8:
    case PixelFormat::bgr8: return 3;
    case PixelFormat::rgba8:
    case PixelFormat::bgra8: return 4;
  }
  return 0;
}
}  // namespace detail

/// Bytes one pixel occupies in `format` (1, 2, 3 or 4). Throws std::invalid_argument for a value
/// outside the enum.
int bytes_per_pixel(PixelFormat format);

/// Largest width or height any fieldline stage accepts. Larger images are rejected by the
/// file readers and by `validate_image`; the cap keeps every per-frame loop bounded.
inline constexpr int kMaxImageSide = 16384;
/// Largest pixel count accepted (64 Mpx), so that a 16384 x 16384 header cannot ask for 768 MB.
inline constexpr std::int64_t kMaxImagePixels = std::int64_t{1} << 26;

/// A view on pixels owned elsewhere (a camera buffer, an OpenCV Mat (see opencv.hpp), an `Image`).
/// `stride` is the distance in bytes between the starts of two rows (>= width * bpp).
///
/// Build one with a named constructor; a stride of 0 (the default) means packed rows:
///
///     auto view = fieldline::ImageView::yuyv8(camera_buffer, 640, 480);        // stride 1280
///     auto roi = fieldline::ImageView::bgr8(mat_data, 320, 200, /*stride*/ 1920);
///     auto any = fieldline::ImageView::from(buffer, 640, 480, format);
///
/// Nothing is checked here; the detectors check every view (validate_image). The fields stay
/// public, so aggregate initialisation ({data, width, height, stride, format}) works too.
struct ImageView {
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;
  PixelFormat format = PixelFormat::grey8;

  /// A view of `format`; `stride` 0 = packed rows (width * bytes per pixel).
  static constexpr ImageView from(const std::uint8_t* data, int width, int height, PixelFormat format,
                                  std::ptrdiff_t stride = 0) {
    return ImageView{
        data, width, height,
        stride != 0 ? stride : static_cast<std::ptrdiff_t>(width) * detail::bytes_per_pixel_or_zero(format), format};
  }
  static constexpr ImageView grey8(const std::uint8_t* data, int width, int height, std::ptrdiff_t stride = 0) {
    return from(data, width, height, PixelFormat::grey8, stride);
  }
  static constexpr ImageView rgb8(const std::uint8_t* data, int width, int height, std::ptrdiff_t stride = 0) {
    return from(data, width, height, PixelFormat::rgb8, stride);
  }
  static constexpr ImageView bgr8(const std::uint8_t* data, int width, int height, std::ptrdiff_t stride = 0) {
    return from(data, width, height, PixelFormat::bgr8, stride);
  }
  static constexpr ImageView rgba8(const std::uint8_t* data, int width, int height, std::ptrdiff_t stride = 0) {
    return from(data, width, height, PixelFormat::rgba8, stride);
  }
  static constexpr ImageView bgra8(const std::uint8_t* data, int width, int height, std::ptrdiff_t stride = 0) {
    return from(data, width, height, PixelFormat::bgra8, stride);
  }
  static constexpr ImageView yuyv8(const std::uint8_t* data, int width, int height, std::ptrdiff_t stride = 0) {
    return from(data, width, height, PixelFormat::yuyv8, stride);
  }
  static constexpr ImageView uyvy8(const std::uint8_t* data, int width, int height, std::ptrdiff_t stride = 0) {
    return from(data, width, height, PixelFormat::uyvy8, stride);
  }

  const std::uint8_t* row(int y) const { return data + static_cast<std::ptrdiff_t>(y) * stride; }
  bool empty() const { return width <= 0 || height <= 0; }
};

/// Throws std::invalid_argument when the view cannot be read safely: negative size, size
/// over the caps above, an unknown format, null data with a non-zero size, a stride shorter
/// than a row, or an odd width for yuyv8 and uyvy8.
/// An empty view (width or height 0) with null data is valid.
void validate_image(const ImageView& view);

/// An image that owns its pixels; rows are packed (stride = width * bpp).
class Image {
 public:
  Image() = default;
  /// Allocates width x height pixels set to `fill`. Throws std::invalid_argument past the caps
  /// or for an unknown format. A 0xN image is valid and empty (data() may be null).
  Image(int width, int height, PixelFormat format, std::uint8_t fill = 0);

  /// Reallocates only when the byte size grows; contents are unspecified afterwards.
  void resize(int width, int height, PixelFormat format);

  int width() const { return width_; }
  int height() const { return height_; }
  PixelFormat format() const { return format_; }
  std::ptrdiff_t stride() const { return static_cast<std::ptrdiff_t>(width_) * bytes_per_pixel(format_); }
  bool empty() const { return width_ <= 0 || height_ <= 0; }

  std::uint8_t* data() { return pixels_.data(); }
  const std::uint8_t* data() const { return pixels_.data(); }
  std::uint8_t* row(int y) { return data() + static_cast<std::ptrdiff_t>(y) * stride(); }
  const std::uint8_t* row(int y) const { return data() + static_cast<std::ptrdiff_t>(y) * stride(); }
  ImageView view() const { return ImageView::from(data(), width_, height_, format_, stride()); }

 private:
  std::vector<std::uint8_t> pixels_;
  int width_ = 0;
  int height_ = 0;
  PixelFormat format_ = PixelFormat::grey8;
};

/// Integer luma of ITU-R BT.601: Y = (77 R + 150 G + 29 B + 128) >> 8. The weights are
/// 0.299, 0.587, 0.114 scaled by 256 and rounded so that they sum to exactly 256, which
/// keeps white at 255 and black at 0, with no floating point.
inline std::uint8_t luma(std::uint8_t red, std::uint8_t green, std::uint8_t blue) {
  return static_cast<std::uint8_t>((77u * red + 150u * green + 29u * blue + 128u) >> 8);
}

/// Full-range BT.601 YUV to RGB (the JFIF equations), in integers: R = Y + 1.402 (V - 128),
/// G = Y - 0.344 (U - 128) - 0.714 (V - 128), B = Y + 1.772 (U - 128), clamped to 0..255.
inline void yuv_to_rgb(int y, int u, int v, std::uint8_t& red, std::uint8_t& green, std::uint8_t& blue) {
  const auto clamp = [](int c) { return static_cast<std::uint8_t>(c < 0 ? 0 : c > 255 ? 255 : c); };
  const int du = u - 128, dv = v - 128;
  red = clamp(y + ((359 * dv + 128) >> 8));
  green = clamp(y - ((88 * du + 183 * dv + 128) >> 8));
  blue = clamp(y + ((454 * du + 128) >> 8));
}

/// Converts any view to grey8 into `grey` (reusing its buffer). A grey8 view is copied; colour
/// gives its luma (alpha ignored); yuyv8 and uyvy8 give their Y channel.
void to_grey(const ImageView& source, Image& grey);

/// Converts an rgb8 or bgr8 view of even width to yuyv8 (Y0 U Y1 V, full-range BT.601 as JFIF,
/// the inverse of yuv_to_rgb; each pair's chroma is its two pixels' mean), as NAO robots deliver
/// frames. Throws std::invalid_argument for other formats or an odd width.
void to_yuyv(const ImageView& source, Image& yuyv);

}  // namespace fieldline
