#pragma once
// Stages 5 to 7: the collinearity search over triples of kept points, the segments with
// their counters, and their ranking (the paper's section 4, Fig. 7 and 8).

#include <cstdint>
#include <vector>

#include "fieldline/image.hpp"
#include "fieldline/transitions.hpp"

namespace fieldline {

struct CollinearityParams {
  /// Largest |d| that still counts as collinear, exclusive: collinear when |d| < tolerance.
  /// d is the 3x3 determinant in pixel^2 (twice the triangle's area). 0..1e9; the paper used 5.
  double tolerance = 5.0;
  /// Cap on the sorted points that enter the cubic triple search, 1..256 (there is no "no cap":
  /// the search is cubic, and 256 points, every triple collinear, is the stated worst case of the
  /// README's table). When more points are kept, only the first `max_search_points` in sorted
  /// order (smallest y) are searched. The default 256 is above the 160 cells of the paper's
  /// 320x200 image with 20 px cells, so at the paper's setting the cap never binds and the result
  /// is exactly the paper's.
  int max_search_points = 256;
};

inline constexpr double kMaxTolerance = 1e9;
inline constexpr int kMaxSearchPoints = 256;

/// Throws std::invalid_argument naming the field ("collinearity.tolerance ...") when a value is
/// out of range or NaN.
void validate(const CollinearityParams& params);

/// A segment: the two extreme points of its collinear triples and how many triples it absorbed.
struct Segment {
  PixelPoint start;
  PixelPoint end;
  int count = 0;
  friend bool operator==(const Segment& a, const Segment& b) {
    return a.start == b.start && a.end == b.end && a.count == b.count;
  }
};

/// The paper's determinant by the rule of Sarrus:
/// d = x1*y2 + x2*y3 + x3*y1 - x2*y1 - x3*y2 - x1*y3. Exact in 64-bit for any valid image.
inline std::int64_t sarrus_determinant(PixelPoint p1, PixelPoint p2, PixelPoint p3) {
  const std::int64_t x1 = p1.x, y1 = p1.y, x2 = p2.x, y2 = p2.y, x3 = p3.x, y3 = p3.y;
  return x1 * y2 + x2 * y3 + x3 * y1 - x2 * y1 - x3 * y2 - x1 * y3;
}

/// |d| < tolerance, decided exactly: for integer d this is |d| <= ceil(tolerance) - 1.
class CollinearityTest {
 public:
  explicit CollinearityTest(double tolerance);
  bool operator()(PixelPoint p1, PixelPoint p2, PixelPoint p3) const {
    const std::int64_t d = sarrus_determinant(p1, p2, p3);
    return (d < 0 ? -d : d) <= max_abs_determinant_;
  }
  std::int64_t max_abs_determinant() const { return max_abs_determinant_; }

 private:
  std::int64_t max_abs_determinant_;
};

/// Which rule of the segment update a collinear triple (p_i, p_j, p_k) took.
enum class MergeCase : std::uint8_t {
  first_segment,  ///< (a) no segment yet: insert (p_i, p_k) with counter 1
  extended,       ///< (b) a segment starts at p_i: its end becomes p_k, counter + 1
  absorbed,       ///< (c) p_i and p_k are collinear with an existing segment's start and end:
                  ///<     that (first such) segment's counter + 1, nothing inserted
  inserted,       ///< (d) otherwise: insert (p_i, p_k) with counter 1
};

/// Applies rules (a)-(d) for the collinear triple with extremes p_i, p_k to `segments`. Rule (b)
/// looks for a segment starting at p_i from index `first_possible_start` on (0 = all; a caller
/// that knows no earlier segment can start at p_i passes a later index).
MergeCase merge_triple(std::vector<Segment>& segments, PixelPoint p_i, PixelPoint p_k,
                       const CollinearityTest& collinear, std::size_t first_possible_start = 0);

/// The segment list of one image, updated triple by triple in the search's loop order.
///
/// Our reading of the paper (section 4 and Fig. 7): "it has to be checked whether it is not a
/// part of another segment already stored. This is carried out with the first point of the new
/// segment. If it is already in the vector [...] it is only replaced the second point and
/// incremented the counter. [...] If the first point does not belong to the final vector, the
/// first and the third points are inserted in the vector and the counter is reset to 1 (one) if
/// they are not collinear with the other points already there." We take "the first point is in
/// the vector" as "a stored segment starts at p_i" (the first such segment), and "collinear with
/// the other points already there" as "p_i and p_k both collinear with the start and the end of a
/// stored segment", in which case that first such segment's counter grows and nothing is inserted.
class SegmentAccumulator {
 public:
  explicit SegmentAccumulator(double tolerance) : collinear_(tolerance) {}
  /// Empties the list, keeping its memory.
  void clear();
  /// Applies rules (a)-(d) to the collinear triple whose extremes are p_i and p_k.
  MergeCase add(PixelPoint p_i, PixelPoint p_k);
  const std::vector<Segment>& segments() const { return segments_; }
  std::vector<Segment>& segments() { return segments_; }

 private:
  CollinearityTest collinear_;
  std::vector<Segment> segments_;
};

/// Counters of the last search, for inspection and benchmarks.
struct CollinearityStats {
  std::int64_t collinear_triples = 0;  ///< triples with three different rays and |d| < tolerance
  int search_points = 0;               ///< points that entered the search (after the cap)
};

/// The reference search, exactly as the paper states it: for every i < j < k of the sorted
/// points with pairwise different rays, if |d| < tolerance, update the segments with (p_i, p_k).
/// Results in `segments` (cleared first), in insertion order. Kept as the oracle for the fast search.
void find_segments_reference(const std::vector<ScanPoint>& sorted_points, const CollinearityParams& params,
                             std::vector<Segment>& segments, CollinearityStats* stats = nullptr);

/// The same search with the same result, faster: points in structure-of-arrays form; per i the
/// offsets of later points from p_i as 16-bit pairs, so that the inner loop computes four
/// determinants with one SSE2 multiply-add (exact: coordinates are capped at 16384, so |d| < 2^30)
/// and tests them with one mask; NEON does eight, a portable scalar loop elsewhere. With distinct
/// points (the selection grid's output) the segment update is O(1) per triple: rule (b)'s segment
/// is the one inserted for the current i (at most one is: after it, every triple of that i takes
/// rule (b)); until it exists the earlier segments are frozen but for their counters, so rule (c)'s
/// segment for (p_i, p_k) is found once per k, among the segments collinear with p_i, and
/// remembered. Other input takes merge_triple's scans. Buffers live in the object and are reused
/// across frames.
class CollinearitySearch {
 public:
  explicit CollinearitySearch(const CollinearityParams& params = {});
  /// Searches `sorted_points` and writes the segments in insertion order (not ranked). Throws
  /// std::invalid_argument for coordinates outside 0..kMaxImageSide.
  void run(const std::vector<ScanPoint>& sorted_points, std::vector<Segment>& segments);
  const CollinearityStats& stats() const { return stats_; }

 private:
  CollinearityParams params_;
  std::int32_t max_abs_determinant_;
  std::vector<std::int32_t> xs_, ys_, rays_;
  std::vector<std::int16_t> relative_;
  std::vector<std::int32_t> candidates_;     // per i: segments whose start, end and p_i are collinear
  std::vector<std::int32_t> answer_;         // per k: rule (c)'s segment for (p_i, p_k), or -1
  std::vector<std::uint32_t> answer_stamp_;  // per k: i + 1 while answer_[k] holds for this i
  CollinearityStats stats_;
};

/// Stage 7: orders segments by counter, highest first; equal counters keep insertion order.
/// A stable bottom-up merge sort through `scratch`, so that a reused scratch buffer means no
/// allocation (std::stable_sort may allocate on every call).
void rank_segments(std::vector<Segment>& segments, std::vector<Segment>& scratch);
/// Convenience overload with a temporary scratch buffer.
void rank_segments(std::vector<Segment>& segments);

}  // namespace fieldline
