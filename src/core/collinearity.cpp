#include "fieldline/collinearity.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__ARM_NEON) && !defined(FIELDLINE_NO_NEON)
#include <arm_neon.h>
#define FIELDLINE_DETERMINANTS_NEON
#endif

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "param_ranges.hpp"

namespace fieldline {

void validate(const CollinearityParams& params) { detail::check_param_ranges(params); }

CollinearityTest::CollinearityTest(double tolerance)
    : max_abs_determinant_(static_cast<std::int64_t>(std::ceil(tolerance)) - 1) {}

void SegmentAccumulator::clear() { segments_.clear(); }

MergeCase merge_triple(std::vector<Segment>& segments, PixelPoint p_i, PixelPoint p_k,
                       const CollinearityTest& collinear, std::size_t first_possible_start) {
  if (segments.empty()) {
    segments.push_back({p_i, p_k, 1});
    return MergeCase::first_segment;
  }
  for (std::size_t s = first_possible_start; s < segments.size(); ++s) {
    if (segments[s].start == p_i) {
      segments[s].end = p_k;
      ++segments[s].count;
      return MergeCase::extended;
    }
  }
  for (Segment& segment : segments) {
    if (collinear(segment.start, segment.end, p_i) && collinear(segment.start, segment.end, p_k)) {
      ++segment.count;
      return MergeCase::absorbed;
    }
  }
  segments.push_back({p_i, p_k, 1});
  return MergeCase::inserted;
}

MergeCase SegmentAccumulator::add(PixelPoint p_i, PixelPoint p_k) {
  return merge_triple(segments_, p_i, p_k, collinear_, 0);
}

namespace {
std::size_t search_size(const std::vector<ScanPoint>& points, const CollinearityParams& params) {
  const std::size_t n = points.size();
  return std::min(n, static_cast<std::size_t>(params.max_search_points));
}

// The segment update of CollinearitySearch for distinct sorted points, one i at a time.
//
// With distinct points, every segment inserted while i is current starts at p_i and none inserted
// earlier does (starts never change). So the first insertion for i (rule (a) or (d)) is also the
// last: every later triple of this i finds that segment by rule (b), O(1), at `first_of_i`. Until
// that insertion the segments [0, first_of_i) are frozen but for their counters (rule (c) moves no
// end), so rule (c)'s answer for (p_i, p_k) depends on k alone: the first segment collinear with
// p_i that is also collinear with p_k. It is remembered per k, and the segments collinear with p_i
// are listed once, as far as the queries need. The same segment as merge_triple's scan finds, in
// O(1) per triple after the first of each k (on uniform noise at the caps, about two million
// triples against 28 segments).
struct DistinctMerge {
  const std::int32_t* xs;
  const std::int32_t* ys;
  std::int32_t* answer;                   // per k: rule (c)'s segment for (p_i, p_k), or -1
  std::uint32_t* answer_stamp;            // per k: i + 1 while answer[k] holds for the current i
  std::vector<std::int32_t>* candidates;  // in order, the segments of [0, scanned) collinear with p_i
  const CollinearityTest* collinear;
  PixelPoint p_i{};
  std::uint32_t stamp = 0;
  std::size_t first_of_i = 0;
  std::size_t scanned = 0;

  void start(std::size_t i, const std::vector<Segment>& segments) {
    p_i = {xs[i], ys[i]};
    stamp = static_cast<std::uint32_t>(i) + 1;
    first_of_i = segments.size();
    scanned = 0;
    candidates->clear();
  }

  // The common case inline: rule (c) for a k already answered while no segment of i exists.
  void add(std::vector<Segment>& segments, std::size_t k) {
    if (answer_stamp[k] == stamp) {
      const std::int32_t s = answer[k];
      if (s >= 0 && segments.size() == first_of_i) {
        ++segments[static_cast<std::size_t>(s)].count;
        return;
      }
    }
    add_slow(segments, k);
  }

  // Out of line, so that the vector loop that calls it keeps its registers.
  [[gnu::noinline]] void add_slow(std::vector<Segment>& segments, std::size_t k) {
    const PixelPoint p_k{xs[k], ys[k]};
    if (segments.size() > first_of_i) {  // (b): the one segment inserted for this i
      Segment& segment = segments[first_of_i];
      segment.end = p_k;
      ++segment.count;
      return;
    }
    const std::int32_t s = absorbing_segment(segments, k, p_k);
    if (s >= 0) {
      ++segments[static_cast<std::size_t>(s)].count;  // (c)
    } else {
      segments.push_back({p_i, p_k, 1});  // (a) on an empty list, else (d)
    }
  }

  std::int32_t absorbing_segment(const std::vector<Segment>& segments, std::size_t k, PixelPoint p_k) {
    if (answer_stamp[k] == stamp) return answer[k];
    std::int32_t found = -1;
    for (const std::int32_t s : *candidates) {
      const Segment& segment = segments[static_cast<std::size_t>(s)];
      if ((*collinear)(segment.start, segment.end, p_k)) {
        found = s;
        break;
      }
    }
    while (found < 0 && scanned < first_of_i) {
      const Segment& segment = segments[scanned];
      if ((*collinear)(segment.start, segment.end, p_i)) {
        candidates->push_back(static_cast<std::int32_t>(scanned));
        if ((*collinear)(segment.start, segment.end, p_k)) found = static_cast<std::int32_t>(scanned);
      }
      ++scanned;
    }
    answer_stamp[k] = stamp;
    answer[k] = found;
    return found;
  }
};
}  // namespace

void find_segments_reference(const std::vector<ScanPoint>& sorted_points, const CollinearityParams& params,
                             std::vector<Segment>& segments, CollinearityStats* stats) {
  validate(params);
  SegmentAccumulator accumulator(params.tolerance);
  const CollinearityTest collinear(params.tolerance);
  CollinearityStats counted;
  const std::size_t n = search_size(sorted_points, params);
  counted.search_points = static_cast<int>(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      for (std::size_t k = j + 1; k < n; ++k) {
        const ScanPoint& a = sorted_points[i];
        const ScanPoint& b = sorted_points[j];
        const ScanPoint& c = sorted_points[k];
        if (a.ray == b.ray || b.ray == c.ray || a.ray == c.ray) continue;
        if (!collinear({a.x, a.y}, {b.x, b.y}, {c.x, c.y})) continue;
        ++counted.collinear_triples;
        accumulator.add({a.x, a.y}, {c.x, c.y});
      }
    }
  }
  segments = accumulator.segments();
  if (stats) *stats = counted;
}

CollinearitySearch::CollinearitySearch(const CollinearityParams& params) : params_(params), max_abs_determinant_(0) {
  validate(params_);
  // |d| of valid images is below 2 * 16384^2 < 2^31, so a larger bound means "every triple".
  const std::int64_t bound = CollinearityTest(params_.tolerance).max_abs_determinant();
  max_abs_determinant_ = static_cast<std::int32_t>(std::min<std::int64_t>(bound, INT32_MAX));
}

void CollinearitySearch::run(const std::vector<ScanPoint>& sorted_points, std::vector<Segment>& segments) {
  segments.clear();
  stats_ = {};
  const std::size_t n = search_size(sorted_points, params_);
  stats_.search_points = static_cast<int>(n);
  if (n < 3) return;
  xs_.resize(n);
  ys_.resize(n);
  rays_.resize(n);
  for (std::size_t p = 0; p < n; ++p) {
    // The 32-bit determinant below is exact only for coordinates within the image caps.
    if (sorted_points[p].x < 0 || sorted_points[p].y < 0 || sorted_points[p].x > kMaxImageSide ||
        sorted_points[p].y > kMaxImageSide) {
      throw std::invalid_argument("collinearity search: point coordinates must lie in 0.." +
                                  std::to_string(kMaxImageSide));
    }
    xs_[p] = sorted_points[p].x;
    ys_[p] = sorted_points[p].y;
    rays_[p] = sorted_points[p].ray;
  }
  // The O(1) rule (b) below needs distinct coordinates (the selection grid guarantees them, one
  // point per cell). Sorted input with distinct points has no equal neighbours; anything else
  // takes the general lookup, so that the result equals the reference for any input.
  bool distinct_sorted = true;
  for (std::size_t p = 1; p < n && distinct_sorted; ++p) {
    const ScanPoint& a = sorted_points[p - 1];
    const ScanPoint& b = sorted_points[p];
    distinct_sorted = a.y < b.y || (a.y == b.y && a.x < b.x);
  }
  const CollinearityTest collinear(params_.tolerance);
  // |d| <= bound; kept below INT32_MAX so that -bound is representable (|d| < 2^30 anyway).
  const std::int32_t bound = std::min(max_abs_determinant_, INT32_MAX - 1);
  const std::int32_t* xs = xs_.data();
  const std::int32_t* ys = ys_.data();
  const std::int32_t* rays = rays_.data();
  // Per i, the offsets of every later point from p_i as 16-bit pairs (dy, dx): exact, since
  // coordinates are at most 16384. Padded so that the vector loops may read 8 pairs past the end
  // (SSE2 reads 4, NEON 8).
  relative_.assign(2 * (n + 8), 0);
  std::int16_t* relative = relative_.data();
  // Rule (c)'s answers per k, valid while answer_stamp_[k] is the current i + 1. At most one
  // segment per i, so the candidates never outgrow n.
  answer_.resize(n);
  answer_stamp_.assign(n, 0);
  candidates_.reserve(n);
  DistinctMerge distinct_merge{xs, ys, answer_.data(), answer_stamp_.data(), &candidates_, &collinear};

  for (std::size_t i = 0; i + 2 < n; ++i) {
    const std::int32_t xi = xs[i], yi = ys[i], ri = rays[i];
    for (std::size_t k = i + 1; k < n; ++k) {
      relative[2 * k] = static_cast<std::int16_t>(ys[k] - yi);
      relative[2 * k + 1] = static_cast<std::int16_t>(xs[k] - xi);
    }
    distinct_merge.start(i, segments);
    const auto merge = [&](std::size_t k) {
      ++stats_.collinear_triples;
      if (distinct_sorted) {
        distinct_merge.add(segments, k);
      } else {
        merge_triple(segments, {xi, yi}, {xs[k], ys[k]}, collinear, 0);
      }
    };
    for (std::size_t j = i + 1; j + 1 < n; ++j) {
      const std::int32_t rj = rays[j];
      if (rj == ri) continue;
      // d(i, j, k) = vx * (yk - yi) - vy * (xk - xi): the Sarrus determinant rearranged.
      const std::int32_t vx = xs[j] - xi, vy = ys[j] - yi;
      std::size_t k = j + 1;
#if defined(__SSE2__)
      // Four determinants per multiply-add (pmaddwd: dy * vx + dx * (-vy) in 32 bits), then one
      // mask of the lanes outside the tolerance; only the rare small |d| go on to the scalar tests.
      const __m128i coefficients =
          _mm_set1_epi32(static_cast<int>(static_cast<std::uint32_t>(static_cast<std::uint16_t>(vx)) |
                                          (static_cast<std::uint32_t>(static_cast<std::uint16_t>(-vy)) << 16)));
      const __m128i upper = _mm_set1_epi32(bound), lower = _mm_set1_epi32(-bound);
      for (; k < n; k += 4) {
        const __m128i pairs = _mm_loadu_si128(reinterpret_cast<const __m128i*>(relative + 2 * k));
        const __m128i d = _mm_madd_epi16(pairs, coefficients);
        const __m128i outside = _mm_or_si128(_mm_cmpgt_epi32(d, upper), _mm_cmplt_epi32(d, lower));
        int inside = ~_mm_movemask_ps(_mm_castsi128_ps(outside)) & 0xF;
        while (inside) {
          const std::size_t lane = k + static_cast<std::size_t>(__builtin_ctz(static_cast<unsigned>(inside)));
          inside &= inside - 1;
          if (lane >= n) break;
          if (rays[lane] == ri || rays[lane] == rj) continue;
          merge(lane);
        }
      }
#elif defined(FIELDLINE_DETERMINANTS_NEON)
      // Eight determinants per step: vld2 splits the pairs into dy and dx lanes, then a widening
      // multiply and multiply-subtract (vmull/vmlsl: dy * vx - dx * vy, exact in 32 bits) per half.
      // The lanes with |d| <= bound become one byte each of a 64-bit mask; only the rare small
      // |d| go on to the scalar tests, in lane order as in the scalar loop.
      const int16x4_t vx4 = vdup_n_s16(static_cast<std::int16_t>(vx)), vy4 = vdup_n_s16(static_cast<std::int16_t>(vy));
      const int32x4_t limit = vdupq_n_s32(bound);  // signed: a negative bound admits no lane, as in the scalar test
      for (; k < n; k += 8) {
        const int16x8x2_t pairs = vld2q_s16(relative + 2 * k);  // val[0]: dy, val[1]: dx
        const int32x4_t d_low = vmlsl_s16(vmull_s16(vget_low_s16(pairs.val[0]), vx4), vget_low_s16(pairs.val[1]), vy4);
        const int32x4_t d_high =
            vmlsl_s16(vmull_s16(vget_high_s16(pairs.val[0]), vx4), vget_high_s16(pairs.val[1]), vy4);
        // |d| < 2^30, so the absolute value cannot overflow.
        const uint32x4_t inside_low = vcleq_s32(vabsq_s32(d_low), limit);
        const uint32x4_t inside_high = vcleq_s32(vabsq_s32(d_high), limit);
        const uint8x8_t lanes = vmovn_u16(vcombine_u16(vmovn_u32(inside_low), vmovn_u32(inside_high)));
        std::uint64_t inside = vget_lane_u64(vreinterpret_u64_u8(lanes), 0);
        while (inside) {
          const std::size_t lane = k + static_cast<std::size_t>(__builtin_ctzll(inside) / 8);
          inside &= ~(std::uint64_t{0xFF} << (8 * (lane - k)));
          if (lane >= n) break;
          if (rays[lane] == ri || rays[lane] == rj) continue;
          merge(lane);
        }
      }
#else
      for (; k < n; ++k) {
        const std::int32_t d = vx * relative[2 * k] - vy * relative[2 * k + 1];
        if (d > bound || d < -bound) continue;
        if (rays[k] == ri || rays[k] == rj) continue;
        merge(k);
      }
#endif
    }
  }
}

void rank_segments(std::vector<Segment>& segments, std::vector<Segment>& scratch) {
  const std::size_t n = segments.size();
  const auto higher = [](const Segment& a, const Segment& b) { return a.count > b.count; };
  scratch.resize(n);
  std::vector<Segment>* source = &segments;
  std::vector<Segment>* target = &scratch;
  for (std::size_t width = 1; width < n; width *= 2) {
    for (std::size_t low = 0; low < n; low += 2 * width) {
      const std::size_t middle = std::min(low + width, n);
      const std::size_t high = std::min(low + 2 * width, n);
      // std::merge takes from the first range on ties: stable.
      std::merge(source->begin() + low, source->begin() + middle, source->begin() + middle, source->begin() + high,
                 target->begin() + low, higher);
    }
    std::swap(source, target);
  }
  if (source != &segments) segments.swap(scratch);
}

void rank_segments(std::vector<Segment>& segments) {
  std::vector<Segment> scratch;
  rank_segments(segments, scratch);
}

}  // namespace fieldline
