#include "fieldline/collinearity.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fieldline {

void validate(const CollinearityParams& params) {
  if (!(params.tolerance >= 0.0 && params.tolerance <= kMaxTolerance)) {  // also rejects NaN
    throw std::invalid_argument("collinearity.tolerance must be a number in 0..1e9, got " +
                                std::to_string(params.tolerance));
  }
  if (params.max_search_points < 0 || params.max_search_points > kMaxSearchPoints) {
    throw std::invalid_argument("collinearity.max_search_points must be in 0.." +
                                std::to_string(kMaxSearchPoints) + " (0 = no cap), got " +
                                std::to_string(params.max_search_points));
  }
}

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
  return params.max_search_points > 0 ? std::min(n, static_cast<std::size_t>(params.max_search_points)) : n;
}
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
  determinants_.resize(n);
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
  const std::int32_t bound = max_abs_determinant_;
  const std::int32_t* xs = xs_.data();
  const std::int32_t* ys = ys_.data();
  const std::int32_t* rays = rays_.data();
  std::int32_t* dets = determinants_.data();

  for (std::size_t i = 0; i + 2 < n; ++i) {
    const std::int32_t xi = xs[i], yi = ys[i], ri = rays[i];
    // With distinct points, every segment inserted from here on starts at p_i and none inserted
    // earlier does (starts never change): rule (b) needs to look only from `first_of_i`, O(1).
    const std::size_t first_of_i = segments.size();
    for (std::size_t j = i + 1; j + 1 < n; ++j) {
      const std::int32_t rj = rays[j];
      if (rj == ri) continue;
      const std::int32_t vx = xs[j] - xi, vy = ys[j] - yi;
      // d(i, j, k) = vx * (yk - yi) - vy * (xk - xi), the Sarrus determinant rearranged. A branch-free
      // loop the compiler vectorises; the tests below then touch only the few small |d|.
      for (std::size_t k = j + 1; k < n; ++k) dets[k] = vx * (ys[k] - yi) - vy * (xs[k] - xi);
      for (std::size_t k = j + 1; k < n; ++k) {
        const std::int32_t d = dets[k];
        if (d > bound || d < -bound) continue;
        const std::int32_t rk = rays[k];
        if (rk == ri || rk == rj) continue;
        ++stats_.collinear_triples;
        merge_triple(segments, {xi, yi}, {xs[k], ys[k]}, collinear, distinct_sorted ? first_of_i : 0);
      }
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
      std::merge(source->begin() + low, source->begin() + middle, source->begin() + middle,
                 source->begin() + high, target->begin() + low, higher);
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
