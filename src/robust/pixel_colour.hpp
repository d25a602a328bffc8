#pragma once
// What robust mode needs of a pixel: its luma, how green it is, and how colourful, for every
// input format (grey has no colour: greenness and chroma are 0 and colour tests are skipped).
// Private to the library (src/robust): the robust stages and their tests include it.

#include <algorithm>
#include <cstdint>

#include "fieldline/image.hpp"
#include "fieldline/robust/scan_lines.hpp"  // ScanSignal

namespace fieldline {

// Four bytes without padding, so that one is built in a register and stored in one move (a
// padded six-byte struct was assembled on the stack and reloaded: a store-forwarding stall in the
// column read, the scan's hottest loop).
struct PixelColour {
  std::uint8_t luma = 0;
  std::uint8_t chroma = 0;     ///< max(R, G, B) - min(R, G, B): ~0 on white lines and black robots
  std::int16_t greenness = 0;  ///< G - max(R, B): positive on the carpet, ~0 on white, negative on red
};

inline PixelColour colour_of_rgb(int r, int g, int b) {
  PixelColour c;
  c.luma = luma(static_cast<std::uint8_t>(r), static_cast<std::uint8_t>(g), static_cast<std::uint8_t>(b));
  c.greenness = static_cast<std::int16_t>(g - std::max(r, b));
  c.chroma = static_cast<std::uint8_t>(std::max({r, g, b}) - std::min({r, g, b}));
  return c;
}

/// Where a 4:2:2 format keeps its bytes: a pixel's Y at `y` from its 2-byte slot (byte offset
/// 2 x), the pair's U and V at `u` and `v` from the pair's start (the even pixel's slot).
struct Yuv422Layout {
  int y, u, v;
};
constexpr Yuv422Layout kYuyvLayout{0, 1, 3};  // Y0 U Y1 V
constexpr Yuv422Layout kUyvyLayout{1, 0, 2};  // U Y0 V Y1

/// The colour of the pixel whose 2-byte slot is at `p` and whose x is `x`.
inline PixelColour yuv422_colour(const std::uint8_t* p, int x, Yuv422Layout layout) {
  const std::uint8_t* pair = p - (x & 1) * 2;
  std::uint8_t r, g, b;
  yuv_to_rgb(p[layout.y], pair[layout.u], pair[layout.v], r, g, b);
  PixelColour c = colour_of_rgb(r, g, b);
  c.luma = p[layout.y];
  return c;
}

/// The pixel at byte offset `offset` of a pixel whose x is `x` (yuyv8 and uyvy8 share chroma per
/// pair; rgba8 and bgra8 ignore alpha).
inline PixelColour read_colour(const std::uint8_t* data, std::ptrdiff_t offset, int x, PixelFormat format) {
  const std::uint8_t* p = data + offset;
  switch (format) {
    case PixelFormat::grey8: {
      PixelColour c;
      c.luma = p[0];
      return c;
    }
    case PixelFormat::rgb8: return colour_of_rgb(p[0], p[1], p[2]);
    case PixelFormat::bgr8: return colour_of_rgb(p[2], p[1], p[0]);
    case PixelFormat::rgba8: return colour_of_rgb(p[0], p[1], p[2]);
    case PixelFormat::bgra8: return colour_of_rgb(p[2], p[1], p[0]);
    case PixelFormat::yuyv8: return yuv422_colour(p, x, kYuyvLayout);
    case PixelFormat::uyvy8: return yuv422_colour(p, x, kUyvyLayout);
  }
  return {};
}

inline std::uint8_t min_channel(std::uint8_t r, std::uint8_t g, std::uint8_t b) { return std::min({r, g, b}); }

/// min(R, G, B) of a YUV pixel equals clamp(Y + m) with m the smallest of yuv_to_rgb's three
/// chroma offsets (clamping is monotonic): one m per YUYV pair, exactly yuv_to_rgb's result.
inline int yuv_min_offset(int u, int v) {
  const int du = u - 128, dv = v - 128;
  return std::min({(359 * dv + 128) >> 8, -((88 * du + 183 * dv + 128) >> 8), (454 * du + 128) >> 8});
}
inline std::uint8_t clamp_byte(int value) { return static_cast<std::uint8_t>(std::clamp(value, 0, 255)); }

/// The scan signal of the pixel at byte offset `offset` whose x is `x` (grey input: its grey level).
inline std::uint8_t signal_at(const std::uint8_t* data, std::ptrdiff_t offset, int x, PixelFormat format,
                              ScanSignal signal) {
  const std::uint8_t* p = data + offset;
  if (format == PixelFormat::grey8) return p[0];
  if (signal == ScanSignal::luma) {
    if (format == PixelFormat::rgb8 || format == PixelFormat::rgba8) return luma(p[0], p[1], p[2]);
    if (format == PixelFormat::bgr8 || format == PixelFormat::bgra8) return luma(p[2], p[1], p[0]);
    if (format == PixelFormat::uyvy8) return p[1];  // Y
    return p[0];                                    // yuyv8: Y
  }
  if (format == PixelFormat::yuyv8 || format == PixelFormat::uyvy8) {
    const Yuv422Layout layout = format == PixelFormat::yuyv8 ? kYuyvLayout : kUyvyLayout;
    const std::uint8_t* pair = p - (x & 1) * 2;
    return clamp_byte(p[layout.y] + yuv_min_offset(pair[layout.u], pair[layout.v]));
  }
  return min_channel(p[0], p[1], p[2]);  // the order of R and B does not matter (alpha ignored)
}

/// Luma at (x, y), clamped into the image.
inline int luma_at(const ImageView& image, int x, int y) {
  x = std::clamp(x, 0, image.width - 1);
  y = std::clamp(y, 0, image.height - 1);
  const std::ptrdiff_t offset =
      static_cast<std::ptrdiff_t>(y) * image.stride + static_cast<std::ptrdiff_t>(x) * bytes_per_pixel(image.format);
  return read_colour(image.data, offset, x, image.format).luma;
}

}  // namespace fieldline
