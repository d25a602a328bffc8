#pragma once
// Synthetic test images, deterministic for a seed on every machine (std::mt19937 is specified
// by the standard; distributions are not, so only raw engine output is used).

#include <cstdint>
#include <random>
#include <vector>

#include "fieldline/image.hpp"
#include "fieldline/transitions.hpp"

namespace fieldline::test {

/// A grey image of `background` with a filled rectangle [x0, x1] x [y0, y1] of `foreground`.
Image rectangle_image(int width, int height, int x0, int y0, int x1, int y1, std::uint8_t background,
                      std::uint8_t foreground);

/// Uniform grey noise in 0..255.
Image noise_image(int width, int height, std::uint32_t seed);

/// The same pixels as `rgb` (rgb8) in `format`: grey8 by to_grey, yuyv8 by to_yuyv, uyvy8 as that
/// yuyv8 image with each pair's bytes reordered, bgr8/rgba8/bgra8 by reordering (alpha is set to
/// a pattern that varies per pixel, so that a reader that does not ignore it changes the result).
Image in_format(const Image& rgb, PixelFormat format);

/// Uniform integer in [low, high] from the raw engine output (portable, unlike the distributions).
int uniform(std::mt19937& engine, int low, int high);

/// `count` random points with coordinates in [0, width) x [0, height) and rays in [0, rays),
/// sorted by y then x. With `distinct`, no two points share coordinates.
std::vector<ScanPoint> random_points(std::mt19937& engine, int count, int width, int height, int rays, bool distinct);

}  // namespace fieldline::test
