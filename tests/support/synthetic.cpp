#include "support/synthetic.hpp"

#include <set>
#include <stdexcept>
#include <utility>

#include "fieldline/selection_grid.hpp"

namespace fieldline::test {

Image rectangle_image(int width, int height, int x0, int y0, int x1, int y1, std::uint8_t background,
                      std::uint8_t foreground) {
  Image image(width, height, PixelFormat::grey8, background);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) image.row(y)[x] = foreground;
  return image;
}

Image in_format(const Image& rgb, PixelFormat format) {
  if (rgb.format() != PixelFormat::rgb8) throw std::invalid_argument("in_format needs an rgb8 image");
  Image out;
  switch (format) {
    case PixelFormat::grey8: to_grey(rgb.view(), out); return out;
    case PixelFormat::rgb8: return rgb;
    case PixelFormat::yuyv8: to_yuyv(rgb.view(), out); return out;
    case PixelFormat::uyvy8: {
      Image yuyv;
      to_yuyv(rgb.view(), yuyv);
      out.resize(yuyv.width(), yuyv.height(), PixelFormat::uyvy8);
      for (int y = 0; y < out.height(); ++y)
        for (int x = 0; x < out.width(); x += 2) {
          const std::uint8_t* in = yuyv.row(y) + 2 * x;  // Y0 U Y1 V
          std::uint8_t* pair = out.row(y) + 2 * x;       // U Y0 V Y1
          pair[0] = in[1], pair[1] = in[0], pair[2] = in[3], pair[3] = in[2];
        }
      return out;
    }
    case PixelFormat::bgr8:
    case PixelFormat::rgba8:
    case PixelFormat::bgra8: {
      out.resize(rgb.width(), rgb.height(), format);
      const int bpp = bytes_per_pixel(format);
      const int red = format == PixelFormat::rgba8 ? 0 : 2;
      for (int y = 0; y < rgb.height(); ++y)
        for (int x = 0; x < rgb.width(); ++x) {
          const std::uint8_t* in = rgb.row(y) + 3 * x;
          std::uint8_t* p = out.row(y) + bpp * x;
          p[red] = in[0];
          p[1] = in[1];
          p[2 - red] = in[2];
          if (bpp == 4) p[3] = static_cast<std::uint8_t>(x * 37 + y * 101);  // alpha: must be ignored
        }
      return out;
    }
  }
  throw std::invalid_argument("in_format: unknown pixel format");
}

int uniform(std::mt19937& engine, int low, int high) {
  const std::uint32_t span = static_cast<std::uint32_t>(high - low) + 1u;
  return low + static_cast<int>(engine() % span);
}

Image noise_image(int width, int height, std::uint32_t seed) {
  std::mt19937 engine(seed);
  Image image(width, height, PixelFormat::grey8);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) image.row(y)[x] = static_cast<std::uint8_t>(engine() & 0xFF);
  return image;
}

std::vector<ScanPoint> random_points(std::mt19937& engine, int count, int width, int height, int rays, bool distinct) {
  std::vector<ScanPoint> points;
  std::set<std::pair<int, int>> used;
  for (int attempts = 0; static_cast<int>(points.size()) < count && attempts < 100 * count; ++attempts) {
    const ScanPoint p{uniform(engine, 0, width - 1), uniform(engine, 0, height - 1), uniform(engine, 0, rays - 1)};
    if (distinct && !used.insert({p.x, p.y}).second) continue;
    points.push_back(p);
  }
  sort_points(points);
  return points;
}

}  // namespace fieldline::test
