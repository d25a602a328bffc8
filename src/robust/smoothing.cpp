// Robust mode: smoothing the scan signal along a scan line before the edges are found.
//
// Grass blades and sensor noise make many small gradient peaks inside a painted line. A [1 2 1]
// pass removes the pixel-sized ones. Near the camera a line is tens of pixels wide and its paint
// is worn, with grass showing through, so a box filter whose radius follows the expected line
// width at that row goes first; far, thin lines get none and keep their edges.

#include <algorithm>
#include <cstring>

#include "robust_stages.hpp"

namespace fieldline::robust {

namespace {

// Box mean of radius R over in[a, b), written to out; samples within R of either end of the scan
// line average over the part of the window inside it. Interior samples use a fixed-point
// reciprocal (exact to rounding for sums up to 255 * (2R + 1), checked by a test), a loop the
// compiler vectorises in 16-bit lanes. Inlined into box_mean, so that it is compiled for each of
// box_mean's target clones.
template <int R>
[[gnu::always_inline]] inline void box_run(const std::uint8_t* __restrict in, std::uint8_t* __restrict out, int a,
                                           int b, int count) {
  constexpr int kWidth = 2 * R + 1;
  constexpr std::uint32_t kReciprocal = (65536u + kWidth / 2) / kWidth;
  const auto edge = [&](int i) {
    const int lo = std::max(0, i - R), hi = std::min(count - 1, i + R);
    int sum = 0;
    for (int k = lo; k <= hi; ++k) sum += in[k];
    const int n = hi - lo + 1;
    out[i] = static_cast<std::uint8_t>((sum + n / 2) / n);
  };
  const int interior_a = std::max(a, R), interior_b = std::min(b, count - R);
  for (int i = a; i < std::min(b, interior_a); ++i) edge(i);
  for (int i = interior_a; i < interior_b; ++i) {
    std::uint16_t sum = 0;
    for (int k = -R; k <= R; ++k) sum = static_cast<std::uint16_t>(sum + in[i + k]);
    out[i] = static_cast<std::uint8_t>((sum * kReciprocal + 32768u) >> 16);
  }
  for (int i = std::max(a, interior_b); i < b; ++i) edge(i);
}

}  // namespace

FIELDLINE_VECTOR_CLONES void box_mean(const std::uint8_t* __restrict in, std::uint8_t* __restrict out, int a, int b,
                                      int count, int radius) {
  static_assert(kMaxBoxRadius == 8, "one case per radius");
  switch (radius) {
    case 1: box_run<1>(in, out, a, b, count); break;
    case 2: box_run<2>(in, out, a, b, count); break;
    case 3: box_run<3>(in, out, a, b, count); break;
    case 4: box_run<4>(in, out, a, b, count); break;
    case 5: box_run<5>(in, out, a, b, count); break;
    case 6: box_run<6>(in, out, a, b, count); break;
    case 7: box_run<7>(in, out, a, b, count); break;
    case 8: box_run<8>(in, out, a, b, count); break;
    default: std::copy(in + a, in + b, out + a); break;  // radius 0: unchanged
  }
}

FIELDLINE_VECTOR_CLONES void smooth_121(std::uint8_t* __restrict y, int count, std::uint8_t* __restrict scratch) {
  if (count < 3) return;
  // A copy first, so that the loop has no carried dependency and is vectorised.
  std::memcpy(scratch, y, static_cast<std::size_t>(count));
  for (int i = 1; i + 1 < count; ++i) {
    y[i] = static_cast<std::uint8_t>((scratch[i - 1] + 2 * scratch[i] + scratch[i + 1] + 2) >> 2);
  }
}

void smooth_box(std::uint8_t* __restrict y, int count, const std::uint8_t* radius, std::uint8_t* __restrict scratch) {
  if (count < 2) return;
  std::memcpy(scratch, y, static_cast<std::size_t>(count));
  // Runs of one radius: a row has one, a column a few (the radius shrinks towards the horizon).
  for (int a = 0; a < count;) {
    const int r = std::min<int>(radius[a], kMaxBoxRadius);
    int b = a + 1;
    while (b < count && radius[b] == radius[a]) ++b;
    if (r > 0) box_mean(scratch, y, a, b, count, r);
    a = b;
  }
}

}  // namespace fieldline::robust
