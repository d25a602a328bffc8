#include "support/synthetic.hpp"

#include <set>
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

std::vector<ScanPoint> random_points(std::mt19937& engine, int count, int width, int height, int rays,
                                     bool distinct) {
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
