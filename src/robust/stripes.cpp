// Robust mode: two-sided line candidates along one scan line.

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__ARM_NEON) && !defined(FIELDLINE_NO_NEON)
#include <arm_neon.h>
#define FIELDLINE_EDGE_SKIP_NEON
#endif

#include "robust_stages.hpp"

namespace fieldline::robust {

int next_rising_peak(const std::uint8_t* y, int from, int end, int span, int trigger) {
  const auto gradient = [&](int i) { return int{y[i + span]} - int{y[i - span]}; };
  int i = from;
  // On a noisy carpet a few percent of the positions are above the trigger, most of them not at a
  // peak: sixteen positions are tested at once against the trigger, and only where one is above
  // it, the peak test in 16-bit lanes, so that the caller sees peaks only. The trigger test:
  // max(0, y[i + span] - y[i - span]) - trigger in saturated bytes is non-zero exactly where the
  // gradient is above it, for a trigger of 0..255. Loads stay inside y[from - span - 1, end + span].
#if defined(__SSE2__)
  if (trigger >= 0 && trigger <= 255) {
    const __m128i threshold = _mm_set1_epi8(static_cast<char>(trigger));
    const __m128i trigger16 = _mm_set1_epi16(static_cast<short>(trigger));
    const __m128i zero = _mm_setzero_si128();
    // Gradients at the sixteen positions from `at`, as two halves of 16-bit lanes.
    const auto gradients = [&](int at, __m128i& low, __m128i& high) {
      const __m128i ahead = _mm_loadu_si128(reinterpret_cast<const __m128i*>(y + at + span));
      const __m128i behind = _mm_loadu_si128(reinterpret_cast<const __m128i*>(y + at - span));
      low = _mm_sub_epi16(_mm_unpacklo_epi8(ahead, zero), _mm_unpacklo_epi8(behind, zero));
      high = _mm_sub_epi16(_mm_unpackhi_epi8(ahead, zero), _mm_unpackhi_epi8(behind, zero));
    };
    for (; i + 16 <= end; i += 16) {
      const __m128i ahead = _mm_loadu_si128(reinterpret_cast<const __m128i*>(y + i + span));
      const __m128i behind = _mm_loadu_si128(reinterpret_cast<const __m128i*>(y + i - span));
      const __m128i over = _mm_subs_epu8(_mm_subs_epu8(ahead, behind), threshold);
      if (_mm_movemask_epi8(_mm_cmpeq_epi8(over, zero)) == 0xFFFF) continue;
      __m128i g_low, g_high, before_low, before_high, after_low, after_high;
      gradients(i, g_low, g_high);
      gradients(i - 1, before_low, before_high);
      gradients(i + 1, after_low, after_high);
      const auto peaks = [&](__m128i g, __m128i before, __m128i after) {
        // g > trigger, g >= before (not before > g), g > after
        return _mm_andnot_si128(_mm_cmpgt_epi16(before, g),
                                _mm_and_si128(_mm_cmpgt_epi16(g, trigger16), _mm_cmpgt_epi16(g, after)));
      };
      const int mask = _mm_movemask_epi8(
          _mm_packs_epi16(peaks(g_low, before_low, after_low), peaks(g_high, before_high, after_high)));
      if (mask != 0) return i + __builtin_ctz(static_cast<unsigned>(mask));
    }
  }
#elif defined(FIELDLINE_EDGE_SKIP_NEON)
  if (trigger >= 0 && trigger <= 255) {
    const uint8x16_t threshold = vdupq_n_u8(static_cast<std::uint8_t>(trigger));
    const int16x8_t trigger16 = vdupq_n_s16(static_cast<std::int16_t>(trigger));
    const auto gradients = [&](int at, int16x8_t& low, int16x8_t& high) {
      const uint8x16_t ahead = vld1q_u8(y + at + span);
      const uint8x16_t behind = vld1q_u8(y + at - span);
      // Widening differences wrap in 16 bits; read as signed they are exact (|difference| < 256).
      low = vreinterpretq_s16_u16(vsubl_u8(vget_low_u8(ahead), vget_low_u8(behind)));
      high = vreinterpretq_s16_u16(vsubl_u8(vget_high_u8(ahead), vget_high_u8(behind)));
    };
    // As SSE2 above. NEON has no movemask: narrowing each 16-bit pair of lane flags by a shift of
    // 4 leaves one nibble per lane in 64 bits, whose lowest set bit / 4 is the first peak.
    for (; i + 16 <= end; i += 16) {
      const uint8x16_t over = vqsubq_u8(vqsubq_u8(vld1q_u8(y + i + span), vld1q_u8(y + i - span)), threshold);
      if (vmaxvq_u8(over) == 0) continue;
      int16x8_t g_low, g_high, before_low, before_high, after_low, after_high;
      gradients(i, g_low, g_high);
      gradients(i - 1, before_low, before_high);
      gradients(i + 1, after_low, after_high);
      const auto peaks = [&](int16x8_t g, int16x8_t before, int16x8_t after) {
        return vmovn_u16(vandq_u16(vandq_u16(vcgtq_s16(g, trigger16), vcgeq_s16(g, before)), vcgtq_s16(g, after)));
      };
      const uint8x16_t any = vcombine_u8(peaks(g_low, before_low, after_low), peaks(g_high, before_high, after_high));
      if (vmaxvq_u8(any) == 0) continue;
      const uint8x8_t nibbles = vshrn_n_u16(vreinterpretq_u16_u8(any), 4);
      return i + __builtin_ctzll(vget_lane_u64(vreinterpret_u64_u8(nibbles), 0)) / 4;
    }
  }
#endif
  for (; i < end; ++i) {
    const int g = gradient(i);
    if (g > trigger && g >= gradient(i - 1) && g > gradient(i + 1)) return i;
  }
  return end;
}

int next_fall_or_stronger_rise(const std::uint8_t* y, int from, int end, int span, int fall_trigger, int rise) {
  int j = from;
  // Both thresholds in 0..255, where the saturated differences below compare exactly.
  fall_trigger = std::clamp(fall_trigger, 0, 255);
  rise = std::clamp(rise, 0, 255);
  // A falling edge stays below -fall_trigger for a few positions before its valley, and the
  // search resumes at the next one: that position is tested alone, before sixteen are loaded.
  if (j < end) {
    const int g = int{y[j + span]} - int{y[j - span]};
    if (g < -fall_trigger || g > rise) return j;
  }
#if defined(__SSE2__)
  // Sixteen positions at a time, as next_rising_peak: max(0, behind - ahead) - fall_trigger is
  // non-zero where the gradient falls below -fall_trigger, max(0, ahead - behind) - rise where it
  // rises above `rise`.
  const __m128i fall_threshold = _mm_set1_epi8(static_cast<char>(fall_trigger));
  const __m128i rise_threshold = _mm_set1_epi8(static_cast<char>(rise));
  const __m128i zero = _mm_setzero_si128();
  for (; j + 16 <= end; j += 16) {
    const __m128i ahead = _mm_loadu_si128(reinterpret_cast<const __m128i*>(y + j + span));
    const __m128i behind = _mm_loadu_si128(reinterpret_cast<const __m128i*>(y + j - span));
    const __m128i falls = _mm_subs_epu8(_mm_subs_epu8(behind, ahead), fall_threshold);
    const __m128i rises = _mm_subs_epu8(_mm_subs_epu8(ahead, behind), rise_threshold);
    const int quiet = _mm_movemask_epi8(_mm_cmpeq_epi8(_mm_or_si128(falls, rises), zero));
    if (quiet != 0xFFFF) return j + __builtin_ctz(static_cast<unsigned>(~quiet & 0xFFFF));
  }
#elif defined(FIELDLINE_EDGE_SKIP_NEON)
  const uint8x16_t fall_threshold = vdupq_n_u8(static_cast<std::uint8_t>(fall_trigger));
  const uint8x16_t rise_threshold = vdupq_n_u8(static_cast<std::uint8_t>(rise));
  for (; j + 16 <= end; j += 16) {
    const uint8x16_t ahead = vld1q_u8(y + j + span);
    const uint8x16_t behind = vld1q_u8(y + j - span);
    const uint8x16_t any = vorrq_u8(vqsubq_u8(vqsubq_u8(behind, ahead), fall_threshold),
                                    vqsubq_u8(vqsubq_u8(ahead, behind), rise_threshold));
    if (vmaxvq_u8(any) == 0) continue;
    const uint8x8_t nibbles = vshrn_n_u16(vreinterpretq_u16_u8(vtstq_u8(any, any)), 4);
    return j + __builtin_ctzll(vget_lane_u64(vreinterpret_u64_u8(nibbles), 0)) / 4;
  }
#endif
  for (; j < end; ++j) {
    const int g = int{y[j + span]} - int{y[j - span]};
    if (g < -fall_trigger || g > rise) return j;
  }
  return end;
}

namespace {

// The colour tests' floors: a side is green if its greenness reaches green_side_fraction of the
// carpet's median and at least kMinSideGreenness (a dull carpet's median is small); a centre is
// white if its chroma is at most white_chroma_ratio times its sides' plus kWhiteChromaSlack (the
// chroma of a grey-white line on a greyish carpet is a few levels of sensor noise).
constexpr int kMinSideGreenness = 3;
constexpr int kWhiteChromaSlack = 8;
// The greenness test's slack, for sensor noise and JPEG's blocks on a line's centre.
constexpr int kWhiteGreennessSlack = 4;

// A scan line's unit direction (ScanLines::unit, made with the layout).
void scan_direction(const ScanLines& lines, int scan, double& ux, double& uy) {
  const SubpixelPoint u = lines.unit[static_cast<std::size_t>(scan)];
  ux = u.x;
  uy = u.y;
}

// A stripe's width across its line: its width along its scan line times the sine of the angle
// between the scan line and the stripe's direction (a line crossing a scan line obliquely is long
// along it), the sine taken as at least `min_sine`.
double width_across(const ScanLines& lines, const LineCandidate& c, double min_sine = 0.0) {
  double ux, uy;
  scan_direction(lines, c.scan, ux, uy);
  return c.width * std::max(min_sine, std::abs(ux * c.dy - uy * c.dx));
}

// Sub-pixel offset of a peak from the parabola through three samples.
double parabola_offset(int left, int centre, int right) {
  const double denominator = left - 2.0 * centre + right;
  if (denominator == 0) return 0;
  return std::clamp(0.5 * (left - right) / denominator, -0.5, 0.5);
}

// Position along the scan line (fractional index) to image coordinates.
SubpixelPoint position_of(const ScanLines& lines, int scan, int count, double index) {
  const int i = std::clamp(floor_to_int(index), 0, count - 1);
  const int j = std::min(i + 1, count - 1);
  const double f = std::clamp(index - i, 0.0, 1.0);
  const PixelPoint a = lines.pixel_of(scan, i);
  const PixelPoint b = lines.pixel_of(scan, j);
  return {a.x + f * (b.x - a.x), a.y + f * (b.y - a.y)};
}

// Image gradient at scale r: luma differences r pixels to either side, summed over 2r + 1 rows
// (or columns) with triangular weights (r = 1 is the 3x3 Sobel), so that a wide, textured line's
// edge gets its direction from the line rather than from the grass blades at one pixel.
template <typename Luma>
void weighted_gradient(int r, Luma L, double& gx, double& gy) {
  int sx = 0, sy = 0;
  for (int k = -r; k <= r; ++k) {
    const int weight = r + 1 - std::abs(k);
    sx += weight * (L(r, k) - L(-r, k));
    sy += weight * (L(k, r) - L(k, -r));
  }
  gx = sx;
  gy = sy;
}

void gradient_at(const ImageView& image, int x, int y, int r, double& gx, double& gy) {
  const bool inside = x - r >= 0 && y - r >= 0 && x + r < image.width && y + r < image.height;
  const bool yuv = image.format == PixelFormat::yuyv8 || image.format == PixelFormat::uyvy8;
  if (inside && !yuv) {
    // The common case, without clamping or a format switch per pixel.
    const int bpp = bytes_per_pixel(image.format);
    const int red = image.format == PixelFormat::bgr8 || image.format == PixelFormat::bgra8 ? 2 : 0;
    const std::uint8_t* centre = image.row(y) + static_cast<std::ptrdiff_t>(x) * bpp;
    const std::ptrdiff_t stride = image.stride;
    weighted_gradient(
        r,
        [&](int dx, int dy) {
          const std::uint8_t* p = centre + dy * stride + dx * bpp;
          return bpp == 1 ? int{p[0]} : int{luma(p[red], p[1], p[2 - red])};
        },
        gx, gy);
    return;
  }
  weighted_gradient(
      r, [&](int dx, int dy) { return luma_at(image, x + dx, y + dy); }, gx, gy);
}

}  // namespace

FIELDLINE_VECTOR_CLONES void rgb_row_luma(const std::uint8_t* __restrict row, std::uint8_t* __restrict out, int count) {
  for (int i = 0; i < count; ++i) out[i] = luma(row[3 * i], row[3 * i + 1], row[3 * i + 2]);
}

FIELDLINE_VECTOR_CLONES void bgr_row_luma(const std::uint8_t* __restrict row, std::uint8_t* __restrict out, int count) {
  for (int i = 0; i < count; ++i) out[i] = luma(row[3 * i + 2], row[3 * i + 1], row[3 * i]);
}

FIELDLINE_VECTOR_CLONES void row_min_channel(const std::uint8_t* __restrict row, std::uint8_t* __restrict out,
                                             int count) {
  for (int i = 0; i < count; ++i) out[i] = min_channel(row[3 * i], row[3 * i + 1], row[3 * i + 2]);
}

FIELDLINE_VECTOR_CLONES void yuyv_row_min_channel(const std::uint8_t* __restrict row, std::uint8_t* __restrict out,
                                                  int count) {
  for (int pair = 0; pair < count / 2; ++pair) {
    const std::uint8_t* p = row + 4 * pair;  // Y0 U Y1 V
    const int m = yuv_min_offset(p[1], p[3]);
    out[2 * pair] = clamp_byte(p[0] + m);
    out[2 * pair + 1] = clamp_byte(p[2] + m);
  }
}

FIELDLINE_VECTOR_CLONES void rgba_row_luma(const std::uint8_t* __restrict row, std::uint8_t* __restrict out,
                                           int count) {
  for (int i = 0; i < count; ++i) out[i] = luma(row[4 * i], row[4 * i + 1], row[4 * i + 2]);
}

FIELDLINE_VECTOR_CLONES void bgra_row_luma(const std::uint8_t* __restrict row, std::uint8_t* __restrict out,
                                           int count) {
  for (int i = 0; i < count; ++i) out[i] = luma(row[4 * i + 2], row[4 * i + 1], row[4 * i]);
}

FIELDLINE_VECTOR_CLONES void row4_min_channel(const std::uint8_t* __restrict row, std::uint8_t* __restrict out,
                                              int count) {
  for (int i = 0; i < count; ++i) out[i] = min_channel(row[4 * i], row[4 * i + 1], row[4 * i + 2]);
}

FIELDLINE_VECTOR_CLONES void uyvy_row_min_channel(const std::uint8_t* __restrict row, std::uint8_t* __restrict out,
                                                  int count) {
  for (int pair = 0; pair < count / 2; ++pair) {
    const std::uint8_t* p = row + 4 * pair;  // U Y0 V Y1
    const int m = yuv_min_offset(p[0], p[2]);
    out[2 * pair] = clamp_byte(p[1] + m);
    out[2 * pair + 1] = clamp_byte(p[3] + m);
  }
}

FIELDLINE_VECTOR_CLONES void yuv_min_offsets(const std::uint8_t* __restrict u, const std::uint8_t* __restrict v,
                                             std::int16_t* __restrict m, int count) {
  for (int k = 0; k < count; ++k) m[k] = static_cast<std::int16_t>(yuv_min_offset(u[k], v[k]));
}

void read_signal(const ImageView& image, const ScanLines& lines, int scan, ScanSignal signal, std::uint8_t* out) {
  const std::uint32_t first = lines.begin[static_cast<std::size_t>(scan)];
  const std::uint32_t count = lines.begin[static_cast<std::size_t>(scan) + 1] - first;
  const std::uint8_t* data = image.data;
  const PixelFormat format = image.format;
  // A whole row, left to right: contiguous bytes, loops the compiler vectorises.
  const PixelPoint step = lines.step[static_cast<std::size_t>(scan)];
  const bool whole_row = count == static_cast<std::uint32_t>(image.width) && step.x == 1 && step.y == 0 &&
                         lines.start[static_cast<std::size_t>(scan)].x == 0;
  const bool three_bytes = format == PixelFormat::rgb8 || format == PixelFormat::bgr8;
  const bool four_bytes = format == PixelFormat::rgba8 || format == PixelFormat::bgra8;
  if (whole_row) {
    const std::uint8_t* row = data + lines.offset_of(scan, 0);
    const int n = static_cast<int>(count);
    if (format == PixelFormat::grey8) {
      std::copy(row, row + n, out);
      return;
    }
    if (three_bytes && signal == ScanSignal::min_channel) {
      row_min_channel(row, out, n);
      return;
    }
    if (format == PixelFormat::rgb8 && signal == ScanSignal::luma) {
      rgb_row_luma(row, out, n);
      return;
    }
    if (format == PixelFormat::bgr8 && signal == ScanSignal::luma) {
      bgr_row_luma(row, out, n);
      return;
    }
    if (format == PixelFormat::yuyv8 && signal == ScanSignal::luma) {
      for (int i = 0; i < n; ++i) out[i] = row[2 * i];
      return;
    }
    if (format == PixelFormat::yuyv8 && n % 2 == 0) {  // yuyv8 rows have an even width
      yuyv_row_min_channel(row, out, n);
      return;
    }
    if (four_bytes && signal == ScanSignal::min_channel) {
      row4_min_channel(row, out, n);
      return;
    }
    if (format == PixelFormat::rgba8 && signal == ScanSignal::luma) {
      rgba_row_luma(row, out, n);
      return;
    }
    if (format == PixelFormat::bgra8 && signal == ScanSignal::luma) {
      bgra_row_luma(row, out, n);
      return;
    }
    if (format == PixelFormat::uyvy8 && signal == ScanSignal::luma) {
      for (int i = 0; i < n; ++i) out[i] = row[2 * i + 1];
      return;
    }
    if (format == PixelFormat::uyvy8 && n % 2 == 0) {  // and so do uyvy8 rows
      uyvy_row_min_channel(row, out, n);
      return;
    }
  }
  const std::ptrdiff_t* offsets = lines.offsets.data() + first;
  for (std::uint32_t i = 0; i < count; ++i)
    out[i] = signal_at(data, offsets[i], lines.pixels[first + i].x, format, signal);
}

void find_stripes(const StripeContext& context, int scan, const std::uint8_t* y, int count,
                  std::vector<LineCandidate>& candidates, std::vector<RejectedCandidate>& rejected) {
  const StripeParams& params = *context.params;
  const ScanLines& lines = *context.lines;
  const CarpetStats& carpet = *context.carpet;
  const int trigger = carpet.trigger;
  // Pixels per sample along this scan line (columns may skip rows).
  const int step = lines.vertical[static_cast<std::size_t>(scan)] ? lines.column_step : 1;
  const double samples_per_pixel = 1.0 / step;
  const int flank = std::max(step > 1 ? 1 : 0, params.flank_px / step);
  const int height = lines.height;
  const bool colour = carpet.colour && params.use_colour;
  const int green_side = std::max(kMinSideGreenness, static_cast<int>(params.green_side_fraction * carpet.greenness));
  const std::size_t cap = static_cast<std::size_t>(params.max_candidates);
  std::vector<LineCandidate>* wide = context.wide;
  const double search_factor = params.wide_search_factor;
  // Gradient over 2 * span samples: a wider span keeps the soft edges of blurred lines above the
  // trigger.
  const int span = params.edge_span;
  const auto gradient = [&](int i) { return int{y[i + span]} - int{y[i - span]}; };
  // Colour only where a stripe is tested: read from the image itself.
  const auto colour_at = [&](int i) {
    return read_colour(context.image->data, lines.offset_of(scan, i), lines.pixel_of(scan, i).x, context.image->format);
  };
  const auto reject = [&](double index, RejectReason reason) {
    if (params.record_rejected && rejected.size() < cap)
      rejected.push_back({position_of(lines, scan, count, index), reason});
  };

  const std::vector<float>& boundary = *context.boundary_by_x;
  const auto above_boundary = [&](double x, double y_at) {
    if (boundary.empty()) return false;
    const int column = std::clamp(round_to_int(x), 0, lines.width - 1);
    return y_at < boundary[static_cast<std::size_t>(column)] - context.boundary_margin;
  };
  const int margin = span + 1;  // gradient(i +- 1) reads y[i +- (span + 1)]
  // A column runs bottom to top: past the boundary (plus the margin and the widest stripe) nothing
  // can be accepted, so the search stops there.
  int end = count;
  if (!boundary.empty() && lines.vertical[static_cast<std::size_t>(scan)]) {
    const PixelPoint bottom = lines.pixel_of(scan, 0);
    const double top_y = boundary[static_cast<std::size_t>(std::clamp(bottom.x, 0, lines.width - 1))] -
                         context.boundary_margin - params.max_width_top;
    end = std::clamp(ceil_to_int((bottom.y - top_y) / step) + margin + 1, 0, count);
  }
  for (int i = margin; i + margin < end; ++i) {
    // The hot path: skip to the next rising edge's peak above the trigger (almost every pixel is
    // skipped).
    i = next_rising_peak(y, i, end - margin, span, trigger);
    if (i + margin >= end) break;
    const int g = gradient(i);
    if (candidates.size() >= cap) break;
    const double rise = i + parabola_offset(gradient(i - 1), g, gradient(i + 1));
    const PixelPoint at = lines.pixel_of(scan, i);
    // Above the field's limits (people, furniture): rejected before the falling edge is searched,
    // which is most of the work per edge.
    if (above_boundary(at.x, at.y)) {
      reject(rise, RejectReason::above_field_boundary);
      continue;
    }
    const double max_width = max_stripe_width(params, at.y, height);
    // The falling edge: the first gradient valley below -max(trigger, fall_fraction * rise) within
    // the width allowed here (a worn line's texture makes weaker valleys inside it).
    int j = i + 1;
    // Without a camera model the falling edge is searched wide_search_factor times farther; a
    // stripe found beyond the rule's limit is kept aside (`wide`) for the frame's own width rule.
    const double max_samples = max_width * samples_per_pixel;
    const int rule_limit = std::min(count - 1 - margin, i + ceil_to_int(max_samples) + 1);
    const int limit =
        wide ? std::min(count - 1 - margin, i + ceil_to_int(max_samples * search_factor) + 1) : rule_limit;
    const int fall_trigger = std::max(trigger, static_cast<int>(params.fall_fraction * g));
    bool found = false;
    for (; j <= limit; ++j) {
      // Only a fall below -fall_trigger or a rise above this one's decides (most of a wide
      // search's positions are neither): skipped sixteen at a time.
      j = next_fall_or_stronger_rise(y, j, limit + 1, span, fall_trigger, g);
      if (j > limit) break;
      const int f = gradient(j);
      if (f > g) break;  // a stronger rise first: this one was a step, not a stripe
      if (f <= gradient(j - 1) && f < gradient(j + 1)) {
        found = true;
        break;
      }
    }
    if (!found) {
      if (j > limit) reject(rise, RejectReason::too_wide);
      continue;
    }
    const double fall = j + parabola_offset(gradient(j - 1), gradient(j), gradient(j + 1));
    const double centre = (rise + fall) / 2;
    const int middle = std::clamp(round_to_int(centre), 0, count - 1);
    const int before = std::max(0, i - span - flank), after = std::min(count - 1, j + span + flank);
    // The stripe's brightness: the mean between its edges (a worn line shows grass through it).
    int inside = 0;
    for (int k = i + 1; k < j; ++k) inside += y[k];
    const int brightness = j - i >= 2 ? inside / (j - i - 1) : int{y[middle]};
    const int contrast = brightness - std::max(int{y[before]}, int{y[after]});
    const SubpixelPoint where = position_of(lines, scan, count, centre);
    i = j;  // continue after this stripe
    if (above_boundary(where.x, where.y)) {
      reject(centre, RejectReason::above_field_boundary);
      continue;
    }
    if (contrast < params.contrast_fraction * trigger) {
      reject(centre, RejectReason::low_contrast);
      continue;
    }
    if (colour) {
      const PixelColour side_a = colour_at(before), side_b = colour_at(after);
      if (side_a.greenness < green_side || side_b.greenness < green_side) {
        reject(centre, RejectReason::sides_not_green);
        continue;
      }
      // Whitish: brighter than its sides without being more colourful (a white line's chroma is
      // at most the carpet's, mixed with grass at its edges; a sun patch is brighter and greener).
      // The sides' chroma is taken per luma, at the centre's luma (white_chroma_by_luma): under a
      // tinted light the paint's tint grows with its brightness.
      const PixelColour middle_colour = colour_at(middle);
      const auto chroma_per_luma = [](const PixelColour& c) {
        return c.chroma / std::max(1.0, static_cast<double>(c.luma));
      };
      const double side_chroma = params.white_chroma_by_luma
                                     ? 0.5 * middle_colour.luma * (chroma_per_luma(side_a) + chroma_per_luma(side_b))
                                     : 0.5 * (side_a.chroma + side_b.chroma);
      if (middle_colour.chroma > params.white_chroma_ratio * side_chroma + kWhiteChromaSlack) {
        reject(centre, RejectReason::not_white);
        continue;
      }
      // Not greener than the carpet beside it: a sunlit or mowed band is (its greenness grows
      // with its brightness), white paint is not, and neither is a thin line whose chroma the
      // camera subsampled (an added luma leaves G - max(R, B) unchanged).
      if (middle_colour.greenness >
          params.white_greenness_ratio * std::max(side_a.greenness, side_b.greenness) + kWhiteGreennessSlack) {
        reject(centre, RejectReason::not_white);
        continue;
      }
    }
    // Direction: perpendicular to the gradient, from both edges (their gradients are opposite).
    const PixelPoint fall_pixel = lines.pixel_of(scan, j);
    double gx1, gy1, gx2, gy2;
    const PixelPoint rise_pixel = lines.pixel_of(scan, round_to_int(rise));
    // The direction's scale follows the stripe's width: a quarter of it, 1..direction_scale_max.
    const int scale = std::clamp(static_cast<int>((fall - rise) * step / 4), 1, params.direction_scale_max);
    gradient_at(*context.image, rise_pixel.x, rise_pixel.y, scale, gx1, gy1);
    gradient_at(*context.image, fall_pixel.x, fall_pixel.y, scale, gx2, gy2);
    double gx = gx1 - gx2, gy = gy1 - gy2;
    double norm = std::sqrt(gx * gx + gy * gy);  // sums of bytes: no overflow for hypot to guard
    if (norm < 1e-9) {                           // no gradient: take the scan line's normal
      const PixelPoint b = lines.pixel_of(scan, std::min(count - 1, middle + 1));
      gx = b.x - rise_pixel.x;
      gy = b.y - rise_pixel.y;
      norm = std::sqrt(gx * gx + gy * gy);
    }
    LineCandidate candidate;
    candidate.at = where;
    candidate.width = (fall - rise) * step;
    candidate.dx = -gy / norm;
    candidate.dy = gx / norm;
    candidate.contrast = contrast;
    candidate.scan = scan;
    if (j > rule_limit) {
      if (wide->size() < cap) wide->push_back(candidate);
    } else {
      candidates.push_back(candidate);
    }
  }
}

}  // namespace fieldline::robust

namespace fieldline::robust {

namespace {
// A band of rows takes part in the width fit with at least this many stripes, by their upper
// quartile width: near the camera a band holds a line seen across (wide) and one seen along it
// (narrower), and the rule must admit the wider.
constexpr std::size_t kWidthFitMinSamples = 3;
constexpr double kWidthFitQuantile = 0.75;
// The fit takes widths across the line: along the scan line times the sine of the angle between
// the scan line and the line's direction, so that a line crossing a scan line obliquely is not
// called too wide for its row. The sine is taken as at least this, because a stripe seen nearly
// along its line has a noisy direction (in a scratch build, floors from 0.1 to 0.4 gave the same
// F1 on the tuning split).
constexpr double kWidthFitMinCrossingSine = 0.2;
// A stripe takes part in the fit only when a neighbouring scan line confirms it: a line's stripes
// repeat from one scan line to the next, while noise (salt and pepper, the carpet's grain, JPEG
// blocks) gives isolated narrow stripes. In a frame with one wide near line those outnumber the
// line's stripes in every band of rows and pull the band's upper quartile below the line's width.
// The confirming stripe lies on the scan line before or after, within kNeighbourReach times the
// gap between the two scan lines at the stripe (at least 1 px), and off the line through the stripe along its
// direction by at most kNeighbourOffsetPx plus kNeighbourOffsetPerWidth of its width across plus
// kNeighbourOffsetPerDistance of the distance (a direction error of about 0.15 rad); the two
// widths along the scan lines differ by at most kNeighbourWidthRatio. On the tuning split and a
// second split of seeds (3000-3199, rendered for this check), reaches of 2 to 5, base offsets of 1
// to 6 px, per-width shares of 0.25 to 0.5, per-distance shares of 0.05 to 0.3 and ratios of 1.5
// to 3 gave F1 within 0.001 of one another, except one case at 0.004 (measured in a scratch build).
constexpr double kNeighbourReach = 3;
constexpr double kNeighbourOffsetPx = 2;
constexpr double kNeighbourOffsetPerWidth = 0.25;
constexpr double kNeighbourOffsetPerDistance = 0.15;
constexpr double kNeighbourWidthRatio = 2;
// A neighbour's run of stripes longer than this is entered by a binary search; a shorter one (most
// are a few stripes) is walked from its start, which costs fewer instructions.
constexpr std::ptrdiff_t kNeighbourLinearRun = 16;
// The quantile of the stripes' contrasts that the light-band test takes for the frame's paint.
constexpr double kLightBandPaintQuantile = 0.75;

template <std::size_t N>
double median_of(std::array<double, N>& values, std::size_t count) {
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(count / 2),
                   values.begin() + static_cast<std::ptrdiff_t>(count));
  return values[count / 2];
}

// Where `at` lies from scan line `scan` taken as straight (a grid line is; a ray is within half a
// pixel): its signed distance across the line (its cross product with the line's unit direction)
// and its position along it from the line's first pixel.
struct ScanLinePosition {
  double side, along;
};
ScanLinePosition position_on_scan_line(const ScanLines& lines, int scan, SubpixelPoint at) {
  const PixelPoint first = lines.pixels[lines.begin[static_cast<std::size_t>(scan)]];
  const SubpixelPoint u = lines.unit[static_cast<std::size_t>(scan)];
  const double dx = at.x - first.x, dy = at.y - first.y;
  return {dx * u.y - dy * u.x, dx * u.x + dy * u.y};
}

// Whether stripe `c` has a confirming stripe on a neighbouring scan line (kNeighbour*). `stripe(k)`
// gives stripe k of scratch.by_scan, whose scan lines' ranges are sorted by scratch.along. Only the
// stripes that can pass are looked at: those within the reach along the neighbour, and within the
// offset allowed of where the line through `c` along its direction crosses the neighbour. A line
// crossing at right angles leaves a window of about twice the offset allowed; one crossing at a
// shallow angle, one up to twice the reach.
template <typename StripeAt>
bool confirmed_by_a_neighbour(const ScanLines& lines, const LineCandidate& c, const WidthFitScratch& scratch,
                              const StripeAt& stripe) {
  const auto scan = static_cast<std::size_t>(c.scan);
  const double offset_allowed =
      kNeighbourOffsetPx + kNeighbourOffsetPerWidth * width_across(lines, c, kWidthFitMinCrossingSine);
  for (const int neighbour : {c.scan - 1, c.scan + 1}) {
    const auto n = static_cast<std::size_t>(neighbour);
    if (neighbour < 0 || neighbour >= lines.count() || lines.vertical[n] != lines.vertical[scan]) continue;
    const ScanLinePosition here = position_on_scan_line(lines, neighbour, c.at);
    const double reach = kNeighbourReach * std::max(1.0, std::abs(here.side));
    double low = here.along - reach, high = here.along + reach;
    // c's line (direction d) crosses the neighbour (unit direction u) where its side is 0: at
    // here.along - here.side x (d . u) / (d x u). A stripe at `along` on the neighbour is off c's
    // line by |along - crossing| x |d x u|, within half a pixel (a ray's pixels), and may be off it
    // by at most offset_allowed plus the per-distance share of the reach.
    const double ux = lines.unit[n].x, uy = lines.unit[n].y;
    const double cross = c.dx * uy - c.dy * ux;
    const double offset_reachable = offset_allowed + kNeighbourOffsetPerDistance * reach + 0.5;
    if (offset_reachable < reach * std::abs(cross)) {  // the window is narrower than the reach's
      const double crossing = here.along - here.side * (c.dx * ux + c.dy * uy) / cross;
      const double window = offset_reachable / std::abs(cross);
      low = std::max(low, crossing - window);
      high = std::min(high, crossing + window);
    }
    // The neighbour's two runs, candidates then wide stripes, each sorted along it.
    const std::uint32_t* runs[3] = {scratch.by_scan.data() + scratch.scan_begin[n],
                                    scratch.by_scan.data() + scratch.run_split[n],
                                    scratch.by_scan.data() + scratch.scan_begin[n + 1]};
    for (int run = 0; run < 2; ++run) {
      const std::uint32_t* k = runs[run];
      if (runs[run + 1] - k > kNeighbourLinearRun)
        k = std::lower_bound(k, runs[run + 1], low,
                             [&](std::uint32_t index, double along) { return scratch.along[index] < along; });
      for (; k < runs[run + 1]; ++k) {
        const double along = scratch.along[*k];
        if (along < low) continue;
        if (along > high) break;
        const LineCandidate& other = stripe(*k);
        const double vx = other.at.x - c.at.x, vy = other.at.y - c.at.y;
        const double distance = std::sqrt(vx * vx + vy * vy);  // pixel distances: hypot's guard not needed
        if (distance > reach) continue;
        if (std::abs(vx * c.dy - vy * c.dx) > offset_allowed + kNeighbourOffsetPerDistance * distance) continue;
        if (std::max(other.width, c.width) > kNeighbourWidthRatio * std::min(other.width, c.width)) continue;
        return true;
      }
    }
  }
  return false;
}

// The fit's bands from scratch.samples (sorted here): each band's upper-quartile width at its
// middle row. Returns the number of bands.
std::size_t width_bands(std::vector<WidthSample>& samples, int height, std::array<double, kWidthFitBins>& rows,
                        std::array<double, kWidthFitBins>& widths) {
  std::sort(samples.begin(), samples.end(), [](const WidthSample& a, const WidthSample& b) {
    return a.bin != b.bin ? a.bin < b.bin : a.width < b.width;
  });
  std::size_t bands = 0;
  for (std::size_t a = 0; a < samples.size();) {
    std::size_t e = a;
    while (e < samples.size() && samples[e].bin == samples[a].bin) ++e;
    if (e - a >= kWidthFitMinSamples) {
      rows[bands] = (samples[a].bin + 0.5) * height / kWidthFitBins;
      widths[bands] = samples[a + static_cast<std::size_t>(kWidthFitQuantile * static_cast<double>(e - a - 1))].width;
      ++bands;
    }
    a = e;
  }
  return bands;
}
}  // namespace

void admit_wide_stripes(const ScanLines& lines, const std::vector<LineCandidate>& wide, int height,
                        const StripeParams& params, WidthFitScratch& scratch, std::vector<LineCandidate>& candidates,
                        std::vector<RejectedCandidate>& rejected) {
  if (wide.empty()) return;
  const std::size_t cap = static_cast<std::size_t>(params.max_candidates);
  const auto bin_of = [&](double y) {
    return std::clamp(static_cast<int>(y * kWidthFitBins / height), 0, kWidthFitBins - 1);
  };
  const auto fit_width = [&](const LineCandidate& c) { return width_across(lines, c, kWidthFitMinCrossingSine); };
  // Both lists' stripes by scan line, by a counting sort (no order is assumed): count each scan
  // line's stripes at scan_begin[s + 1], sum them up to each line's end, then place the stripes
  // from the last, counting each line's end down to its start. Then each line's range by the
  // stripes' positions along it.
  const auto candidate_count = static_cast<std::uint32_t>(candidates.size());
  const auto total = static_cast<std::uint32_t>(candidates.size() + wide.size());
  const auto stripe = [&](std::uint32_t k) -> const LineCandidate& {
    return k < candidate_count ? candidates[k] : wide[k - candidate_count];
  };
  scratch.scan_begin.assign(static_cast<std::size_t>(lines.count()) + 1, 0);
  scratch.along.resize(total);
  for (std::uint32_t k = 0; k < total; ++k) {
    const LineCandidate& c = stripe(k);
    assert(c.scan >= 0 && c.scan < lines.count());
    ++scratch.scan_begin[static_cast<std::size_t>(c.scan) + 1];
    scratch.along[k] = position_on_scan_line(lines, c.scan, c.at).along;
  }
  for (std::size_t s = 1; s < scratch.scan_begin.size(); ++s) scratch.scan_begin[s] += scratch.scan_begin[s - 1];
  scratch.by_scan.resize(total);
  for (std::uint32_t k = total; k-- > 0;)
    scratch.by_scan[--scratch.scan_begin[static_cast<std::size_t>(stripe(k).scan) + 1]] = k;
  // scan_begin[s + 1] now holds scan line s's start: shift them down by one.
  for (std::size_t s = 0; s + 1 < scratch.scan_begin.size(); ++s) scratch.scan_begin[s] = scratch.scan_begin[s + 1];
  scratch.scan_begin.back() = total;
  // Each line's range holds its candidates, then its wide stripes (the sort is stable), each run
  // along the line as find_stripes appends them; a run in another order (a caller's own lists) is
  // sorted here.
  scratch.run_split.resize(scratch.scan_begin.size() - 1);
  const auto by_along = [&](std::uint32_t a, std::uint32_t b) {
    return scratch.along[a] != scratch.along[b] ? scratch.along[a] < scratch.along[b] : a < b;
  };
  for (std::size_t s = 0; s + 1 < scratch.scan_begin.size(); ++s) {
    const auto first = scratch.by_scan.begin() + scratch.scan_begin[s],
               last = scratch.by_scan.begin() + scratch.scan_begin[s + 1];
    const auto split = std::partition_point(first, last, [&](std::uint32_t k) { return k < candidate_count; });
    scratch.run_split[s] = static_cast<std::uint32_t>(split - scratch.by_scan.begin());
    if (!std::is_sorted(first, split, by_along)) std::sort(first, split, by_along);
    if (!std::is_sorted(split, last, by_along)) std::sort(split, last, by_along);
  }

  std::array<double, kWidthFitBins> rows{}, widths{};
  scratch.samples.clear();
  for (std::uint32_t k = 0; k < total; ++k) {
    const LineCandidate& c = stripe(k);
    if (confirmed_by_a_neighbour(lines, c, scratch, stripe))
      scratch.samples.push_back({bin_of(c.at.y), static_cast<float>(fit_width(c))});
  }
  std::size_t bands = width_bands(scratch.samples, height, rows, widths);
  if (bands == 0) {  // too few confirmed stripes (a frame of short lines, or one scan line): all
    scratch.samples.clear();
    for (std::uint32_t k = 0; k < total; ++k)
      scratch.samples.push_back({bin_of(stripe(k).at.y), static_cast<float>(fit_width(stripe(k)))});
    bands = width_bands(scratch.samples, height, rows, widths);
  }
  // Theil-Sen: the median of the bands' pairwise slopes (not below 0: a line is never narrower
  // nearer the camera), then the median intercept.
  double slope = 0, intercept = 0;
  if (bands > 0) {
    std::array<double, kWidthFitBins*(kWidthFitBins - 1) / 2> slopes{};
    std::size_t pairs = 0;
    for (std::size_t i = 0; i < bands; ++i)
      for (std::size_t j = i + 1; j < bands; ++j) slopes[pairs++] = (widths[j] - widths[i]) / (rows[j] - rows[i]);
    if (pairs > 0) slope = std::max(0.0, median_of(slopes, pairs));
    std::array<double, kWidthFitBins> offsets{};
    for (std::size_t i = 0; i < bands; ++i) offsets[i] = widths[i] - slope * rows[i];
    intercept = median_of(offsets, bands);
  }
  for (const LineCandidate& c : wide) {
    const bool fits = bands > 0 && fit_width(c) <= params.width_fit_slack * (intercept + slope * c.at.y);
    if (fits && candidates.size() < cap) {
      candidates.push_back(c);
    } else if (params.record_rejected && rejected.size() < cap) {
      rejected.push_back({c.at, RejectReason::too_wide});
    }
  }
}

void reject_light_bands(const ScanLines& lines, int height, const StripeParams& params, std::vector<int>& scratch,
                        std::vector<LineCandidate>& candidates, std::vector<RejectedCandidate>& rejected) {
  if (params.light_band_contrast_ratio <= 0 || candidates.size() < kLightBandMinCandidates) return;
  // The frame's paint: the contrast at kLightBandPaintQuantile (lines give many candidates each, a
  // band of light or the carpet's texture give faint ones).
  scratch.clear();
  for (const LineCandidate& c : candidates) scratch.push_back(c.contrast);
  const auto paint =
      scratch.begin() + static_cast<std::ptrdiff_t>(kLightBandPaintQuantile * static_cast<double>(scratch.size() - 1));
  std::nth_element(scratch.begin(), paint, scratch.end());
  const double faint = params.light_band_contrast_ratio * *paint;
  const std::size_t cap = static_cast<std::size_t>(params.max_candidates);
  std::size_t kept = 0;
  for (const LineCandidate& c : candidates) {
    const int row = std::clamp(static_cast<int>(c.at.y), 0, height - 1);
    const bool wide = width_across(lines, c) > params.light_band_width_fraction * max_stripe_width(params, row, height);
    if (wide && c.contrast < faint) {
      if (params.record_rejected && rejected.size() < cap) rejected.push_back({c.at, RejectReason::light_band});
    } else {
      candidates[kept++] = c;
    }
  }
  candidates.resize(kept);
}

}  // namespace fieldline::robust

namespace fieldline::robust {

namespace {
constexpr double kDegree = 3.14159265358979323846 / 180;

}  // namespace

void directions_from_neighbours(const ScanLines& lines, const StripeParams& params, NeighbourScratch& scratch,
                                std::vector<LineCandidate>& candidates) {
  if (!params.neighbour_directions || candidates.size() < 3) return;
  const int scans = lines.count();
  // Candidates by scan line, and along each scan line by position.
  std::vector<std::uint32_t>& order = scratch.order;
  std::vector<double>& along = scratch.along;
  std::vector<std::uint32_t>& first = scratch.first;
  along.resize(candidates.size());
  order.resize(candidates.size());
  first.assign(static_cast<std::size_t>(scans) + 1, 0);
  for (std::uint32_t i = 0; i < candidates.size(); ++i) {
    const LineCandidate& c = candidates[i];
    double ux, uy;
    scan_direction(lines, c.scan, ux, uy);
    along[i] = c.at.x * ux + c.at.y * uy;
    order[i] = i;
    ++first[static_cast<std::size_t>(c.scan) + 1];
  }
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t e) {
    const LineCandidate &ca = candidates[a], &ce = candidates[e];
    if (ca.scan != ce.scan) return ca.scan < ce.scan;
    return along[a] != along[e] ? along[a] < along[e] : a < e;
  });
  for (int s = 0; s < scans; ++s) first[static_cast<std::size_t>(s) + 1] += first[static_cast<std::size_t>(s)];
  const double cos_agree = std::cos(params.neighbour_angle_deg * kDegree);
  // A chord nearly along the scan line joins two stripes of one scan line's neighbourhood that a
  // line crossing it at a shallow angle would not give: such a line is measured as a wide stripe.
  const double max_cos_to_scan = std::cos(kNeighbourMinAngleToScanDeg * kDegree);
  // The new directions are applied after every candidate has been looked at: a chord is between
  // the measured positions, never between directions already replaced.
  std::vector<SubpixelPoint>& refined = scratch.refined;
  refined.resize(candidates.size());
  for (std::uint32_t i = 0; i < candidates.size(); ++i) {
    const LineCandidate& c = candidates[i];
    refined[i] = {c.dx, c.dy};
    double ux, uy;
    scan_direction(lines, c.scan, ux, uy);
    // The stripe on each neighbouring scan line (same orientation) nearest to this one, as a unit
    // chord from this one.
    SubpixelPoint chord[2];
    bool found[2] = {false, false};
    for (int side = 0; side < 2; ++side) {
      const int n = c.scan + (side == 0 ? -1 : 1);
      if (n < 0 || n >= scans ||
          lines.vertical[static_cast<std::size_t>(n)] != lines.vertical[static_cast<std::size_t>(c.scan)])
        continue;
      const std::uint32_t* a = order.data() + first[static_cast<std::size_t>(n)];
      const std::uint32_t* e = order.data() + first[static_cast<std::size_t>(n) + 1];
      const std::uint32_t* at =
          std::lower_bound(a, e, along[i], [&](std::uint32_t k, double v) { return along[k] < v; });
      double best = 1e300;
      for (const std::uint32_t* k : {at - 1, at}) {
        if (k < a || k >= e) continue;
        const LineCandidate& o = candidates[*k];
        const double dx = o.at.x - c.at.x, dy = o.at.y - c.at.y, length = std::sqrt(dx * dx + dy * dy);
        if (length <= 0 || length >= best) continue;
        if (std::abs(dx * ux + dy * uy) > max_cos_to_scan * length) continue;
        if (o.width > params.neighbour_width_ratio * c.width || c.width > params.neighbour_width_ratio * o.width)
          continue;
        best = length;
        found[side] = true;
        chord[side] = {dx / length, dy / length};
      }
    }
    if (!found[0] || !found[1]) continue;
    // Both chords along one line (they point away from the candidate: opposite when straight).
    if (-(chord[0].x * chord[1].x + chord[0].y * chord[1].y) < cos_agree) continue;
    const double dx = chord[1].x - chord[0].x, dy = chord[1].y - chord[0].y;
    const double norm = std::sqrt(dx * dx + dy * dy);
    refined[i] = {dx / norm, dy / norm};
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) candidates[i].dx = refined[i].x, candidates[i].dy = refined[i].y;
}

}  // namespace fieldline::robust
