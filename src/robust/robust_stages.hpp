#pragma once
// Robust mode's stages as free functions over one frame's buffers (private to the library).

#include <algorithm>
#include <cstdint>
#include <vector>

#include "fieldline/params_table.hpp"
#include "fieldline/robust_detector.hpp"
#include "pixel_colour.hpp"
#include "scan_line_layout.hpp"

// Loops that the compiler vectorises get an AVX2 clone beside the baseline (SSE2) one, picked
// once at load time by the CPU (GCC/Clang function multi-versioning on x86-64 ELF); elsewhere,
// or with FIELDLINE_NO_TARGET_CLONES, they are plain functions.
#if defined(__x86_64__) && defined(__ELF__) && (defined(__GNUC__) || defined(__clang__)) && \
    !defined(FIELDLINE_NO_TARGET_CLONES)
#define FIELDLINE_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define FIELDLINE_VECTOR_CLONES
#endif

// A hint to fetch memory that is read soon (a no-op where the compiler has no such builtin).
#if defined(__GNUC__) || defined(__clang__)
#define FIELDLINE_PREFETCH(address) __builtin_prefetch(address)
#else
#define FIELDLINE_PREFETCH(address) ((void)(address))
#endif

namespace fieldline::robust {

/// Luma, or min(R, G, B), of `count` packed RGB (or BGR) pixels.
void rgb_row_luma(const std::uint8_t* __restrict row, std::uint8_t* __restrict out, int count);
void bgr_row_luma(const std::uint8_t* __restrict row, std::uint8_t* __restrict out, int count);
void row_min_channel(const std::uint8_t* __restrict row, std::uint8_t* __restrict out, int count);
/// The same for `count` packed RGBA (or BGRA) pixels; alpha is ignored.
void rgba_row_luma(const std::uint8_t* __restrict row, std::uint8_t* __restrict out, int count);
void bgra_row_luma(const std::uint8_t* __restrict row, std::uint8_t* __restrict out, int count);
void row4_min_channel(const std::uint8_t* __restrict row, std::uint8_t* __restrict out, int count);
/// min(R, G, B) of `count` (even) YUYV pixels, exactly as yuv_to_rgb's channels give it.
void yuyv_row_min_channel(const std::uint8_t* __restrict row, std::uint8_t* __restrict out, int count);
/// The same for UYVY pixels.
void uyvy_row_min_channel(const std::uint8_t* __restrict row, std::uint8_t* __restrict out, int count);
/// m[k] = yuv_min_offset(u[k], v[k]) for k < count.
void yuv_min_offsets(const std::uint8_t* __restrict u, const std::uint8_t* __restrict v, std::int16_t* __restrict m,
                     int count);

/// In-place [1 2 1] / 4 smoothing of `count` values (ends unchanged); `scratch` holds `count` bytes.
void smooth_121(std::uint8_t* __restrict y, int count, std::uint8_t* __restrict scratch);

/// In-place box mean of radius radius[i] (0: unchanged, at most kMaxBoxRadius) at each sample i;
/// windows are cut at the ends of the line. `scratch` holds `count` bytes.
constexpr int kMaxBoxRadius = kMaxStripeBoxRadius;  // the parameter table's bound
void smooth_box(std::uint8_t* __restrict y, int count, const std::uint8_t* radius, std::uint8_t* __restrict scratch);

/// out[i] for i in [a, b): the box mean of radius `radius` (0..kMaxBoxRadius) of in[0, count)
/// around i, the window cut at the ends. The building block of smooth_box, for callers that know
/// their runs of one radius.
void box_mean(const std::uint8_t* __restrict in, std::uint8_t* __restrict out, int a, int b, int count, int radius);

/// The widest stripe accepted at image row `row`, in pixels (StripeParams' linear rule, or
/// max_width_by_row when it has one entry per row).
inline double max_stripe_width(const StripeParams& params, int row, int height) {
  if (params.max_width_by_row.size() == static_cast<std::size_t>(height))
    return params.max_width_by_row[static_cast<std::size_t>(row)];
  const double bottom = params.max_width_bottom_fraction * height;
  return params.max_width_top + (bottom - params.max_width_top) * row / std::max(1, height - 1);
}

/// `x` rounded to the nearest integer, halves away from zero, as std::lround (which is a call into
/// libm on baseline x86-64, in the stripe search's inner loop); |x| below 2^31.
inline int round_to_int(double x) { return static_cast<int>(x < 0 ? x - 0.5 : x + 0.5); }
/// floor(x) and ceil(x) as integers, for |x| below 2^31: std::floor and std::ceil are calls into
/// libm on baseline x86-64 too (roundsd needs SSE4.1), once or twice per stripe.
inline int floor_to_int(double x) {
  const int t = static_cast<int>(x);  // towards zero
  return t - (x < t ? 1 : 0);
}
inline int ceil_to_int(double x) {
  const int t = static_cast<int>(x);
  return t + (x > t ? 1 : 0);
}

/// The median absolute deviation of normally distributed values times this is their standard
/// deviation (1 / Phi^-1(3/4)).
constexpr double kMadToSigma = 1.4826;

/// Carpet statistics of one frame, from the vertical scan lines below the boundary.
struct CarpetStats {
  int trigger = 0;
  int greenness = 0;  ///< median greenness of green pixels
  bool colour = false;
};

/// The colour classes of the field boundary and the carpet's statistics. Green: greenness
/// (G - max(R, B)) above kGreenFloor and more than 1 / kGreenChromaShare of the chroma, i.e.
/// clearly greener than red and blue, not a grey with a green cast. White (a line, part of the
/// carpet): chroma below kWhiteMaxChroma and luma above kWhiteMinLuma.
constexpr int kGreenFloor = 8;
constexpr int kGreenChromaShare = 4;
constexpr int kWhiteMaxChroma = 40;
constexpr int kWhiteMinLuma = 120;
inline bool is_carpet_green(const PixelColour& c) {
  return c.greenness > kGreenFloor && c.greenness * kGreenChromaShare > c.chroma;
}
inline bool is_line_white(const PixelColour& c) { return c.chroma < kWhiteMaxChroma && c.luma > kWhiteMinLuma; }

/// Index (from the start of a bottom-to-top column) of the topmost carpet pixel before a run of
/// `run_limit` pixels that are neither green nor white, counted from the first green pixel on;
/// -1 if the column has no green pixel.
int column_boundary(const PixelColour* colours, int count, int run_limit);

/// Grey input's carpet: its median grey level and how far a carpet sample may be from the level
/// the column has reached (a line is brighter).
struct GreyCarpetBand {
  int level = 0, tolerance = 255;
};
/// column_boundary for grey input: the level starts at band.level and follows the carpet samples
/// up the column; a run of `run_limit` darker samples, or twice as many brighter, ends the carpet.
int column_boundary_grey(const PixelColour* samples, int count, int run_limit, GreyCarpetBand band);
/// The median grey level of the lower half of every column's `samples_per_column` samples, and
/// `band_sigmas` x their robust step noise (1.4826 x the median absolute step between neighbouring
/// samples / sqrt(2), at least kMinGreyCarpetSigma: a flat synthetic carpet has none) as the
/// tolerance. `histogram`: 256 entries of scratch.
constexpr double kMinGreyCarpetSigma = 2;
GreyCarpetBand grey_carpet_band(const PixelColour* samples, std::size_t columns, int samples_per_column,
                                double band_sigmas, std::uint32_t* histogram);

/// Each point whose y is more than `threshold` above (smaller than) the median y of its
/// `neighbours` neighbours on each side (fewer at the ends), itself included, takes that median.
/// `scratch` holds the original ys. Bounded: neighbours <= 8.
void replace_boundary_outliers(std::vector<SubpixelPoint>& points, int neighbours, double threshold,
                               std::vector<double>& scratch);

/// Lower convex hull (smallest y) of boundary points sorted by x, in place.
void lower_hull(std::vector<SubpixelPoint>& points);

/// Fills `by_x[x]` with the hull's y at each column (linear between hull points, flat beyond).
void boundary_by_column(const std::vector<SubpixelPoint>& hull, int width, std::vector<float>& by_x);

/// Stripe detection along one scan line's pixels; appends candidates and rejections.
struct StripeContext {
  const ImageView* image;
  const ScanLines* lines;
  const StripeParams* params;
  const CarpetStats* carpet;
  const std::vector<float>* boundary_by_x;  ///< empty: no boundary
  double boundary_margin;
  /// Stripes wider than the width rule allows, up to wide_search_factor times, that pass every
  /// other test go here (null: the rule is final, as with a camera model).
  std::vector<LineCandidate>* wide;
};
/// The frame's own width rule from its stripes (StripeParams::wide_search_factor): `wide` stripes
/// that are at most width_fit_slack times the width a robust fit of width against row gives at
/// their row are appended to `candidates`; the others are rejected as too_wide. Widths are taken
/// across the line (a stripe's width along its scan line of `lines` times the sine of its
/// direction's angle to it, at least kWidthFitMinCrossingSine in stripes.cpp). The fit is a
/// Theil-Sen line through the upper-quartile widths of kWidthFitBins bands of rows, over the
/// stripes of `candidates` and `wide` that a neighbouring scan line confirms (a stripe of a similar
/// width on the scan line before or after it, along its direction: see stripes.cpp), or over all of
/// them when those fill no band (bands of at least three stripes; the slope not below 0).
/// `scratch` holds the stripes by scan line and the (row band, width) pairs; `candidates` grows to
/// at most params.max_candidates, and `rejected` gets too_wide entries up to that many in all when
/// params.record_rejected is set.
constexpr int kWidthFitBins = 16;
struct WidthSample {
  int bin;
  float width;
};
struct WidthFitScratch {
  std::vector<WidthSample> samples;
  std::vector<std::uint32_t> scan_begin;  ///< count() + 1 offsets into by_scan
  /// Stripe indices, by scan line and along it: k < candidates.size() is candidates[k], a larger k
  /// is wide[k - candidates.size()].
  std::vector<std::uint32_t> by_scan;
  std::vector<double> along;             ///< per stripe index: its position along its scan line
  std::vector<std::uint32_t> run_split;  ///< per scan line: where its wide stripes start in by_scan
};
void admit_wide_stripes(const ScanLines& lines, const std::vector<LineCandidate>& wide, int height,
                        const StripeParams& params, WidthFitScratch& scratch, std::vector<LineCandidate>& candidates,
                        std::vector<RejectedCandidate>& rejected);

/// Bands of light (StripeParams::light_band_*): each candidate wider than light_band_width_fraction
/// of max_stripe_width at its row, across the stripe (its width along scan line `lines` x the sine
/// of its direction's angle to it), whose contrast is below light_band_contrast_ratio of the
/// candidates' upper-quartile contrast is removed from `candidates` (order kept) and rejected as
/// light_band. Needs kLightBandMinCandidates for the quartile; `scratch` holds the contrasts
/// (reserved by the caller, so that no frame allocates).
constexpr std::size_t kLightBandMinCandidates = 8;
void reject_light_bands(const ScanLines& lines, int height, const StripeParams& params, std::vector<int>& scratch,
                        std::vector<LineCandidate>& candidates, std::vector<RejectedCandidate>& rejected);

/// Each candidate whose neighbouring scan lines (same orientation, one each side) hold a stripe of
/// a similar width (StripeParams::neighbour_width_ratio) such that the chords to both agree in
/// direction within neighbour_angle_deg takes the direction of the chord between those two: on a
/// thin, sharp line the image gradient at one edge pixel follows the aliased staircase of the
/// edge (or a grain of noise), the stripes' sub-pixel centres do not.
constexpr double kNeighbourMinAngleToScanDeg = 20;
struct NeighbourScratch {
  std::vector<std::uint32_t> order, first;
  std::vector<double> along;
  std::vector<SubpixelPoint> refined;  // the new unit directions
};
void directions_from_neighbours(const ScanLines& lines, const StripeParams& params, NeighbourScratch& scratch,
                                std::vector<LineCandidate>& candidates);

/// `luma` holds the scan line's `count` pixels' luma; colour is read from the image where needed.
/// The carpet's trigger is at least 1 (stripes.trigger_min's range): with a trigger below 0 a
/// rise could also be a fall, and the falling-edge search's order of tests would decide.
void find_stripes(const StripeContext& context, int scan, const std::uint8_t* luma, int count,
                  std::vector<LineCandidate>& candidates, std::vector<RejectedCandidate>& rejected);

/// The first i in [from, end) whose gradient g(i) = y[i + span] - y[i - span] is above `trigger`
/// and a peak (g(i) >= g(i - 1), g(i) > g(i + 1)), or `end` if none: the stripe search's rising
/// edges (SSE2 or NEON where available, sixteen positions at a time; the scalar loop is its
/// oracle). Reads y[from - span - 1, end + span].
int next_rising_peak(const std::uint8_t* y, int from, int end, int span, int trigger);
/// The first j in [from, end) whose gradient y[j + span] - y[j - span] is below -fall_trigger or
/// above `rise`, or `end` if none: the falling-edge search's skip (vectorised as next_rising_peak,
/// with the scalar loop as its oracle). Thresholds are clamped to 0..255 (the stripe search's are in it).
/// Reads y[from - span, end + span).
int next_fall_or_stronger_rise(const std::uint8_t* y, int from, int end, int span, int fall_trigger, int rise);

/// Reads one scan line's scan signal into `out` (whole rows of packed pixels are vectorised).
void read_signal(const ImageView& image, const ScanLines& lines, int scan, ScanSignal signal, std::uint8_t* out);

/// Grouping's buffers, kept by the detector across frames.
struct GroupingBuffers {
  /// The candidates by grid cell, cells row by row (cell_items[cell_start[c], cell_start[c + 1])
  /// are cell c's) and column by column: a row or column of cells is one range of items.
  std::vector<std::uint32_t>& cell_start;
  std::vector<std::uint32_t>& cell_items;
  std::vector<std::uint32_t>& column_start;
  std::vector<std::uint32_t>& column_items;
  std::vector<std::uint32_t>& order;
  std::vector<std::uint32_t>& inliers;
  std::vector<std::uint32_t>& run;
  std::vector<std::uint8_t>& used;  ///< per candidate: taken by a piece
  std::vector<double>& projections;
  std::vector<RobustSegment>& pieces;
};

/// Groups candidates into collinear pieces in `buffers.pieces` (deterministic, bounded): the
/// candidates indexed by grid cell, seeds ordered strongest first, and from each free seed a
/// hypothesis grown, refitted and split at gaps.
void group_into_pieces(const std::vector<LineCandidate>& candidates, int width, int height,
                       const GroupingParams& params, GroupingBuffers& buffers);

/// Merges `buffers.pieces` across small gaps, longest first, into `segments` by support, highest
/// first.
void merge_collinear_pieces(const GroupingParams& params, GroupingBuffers& buffers,
                            std::vector<RobustSegment>& segments);

/// Orders segments[first, end) into the already ordered segments[0, first) by support, highest
/// first, ties keeping their order (an insertion sort: at most max_segments entries, and
/// std::stable_sort would allocate). With first = 1 it orders the whole list.
void insert_by_support(std::vector<RobustSegment>& segments, std::size_t first);

/// Cuts segment a-b to the part inside [0, right] x [0, bottom] (Liang-Barsky); false, with a and b
/// unchanged, if no part is inside.
bool clip_segment(SubpixelPoint& a, SubpixelPoint& b, double right, double bottom);

/// Clips each segment to the image's pixel centres, [0, width - 1] x [0, height - 1]: the end
/// extension and the fit can carry an end past the border, where no line is seen. A segment with
/// no part inside is dropped (its inliers are inside, so from the grouping none is).
void clip_to_image(std::vector<RobustSegment>& segments, int width, int height);

/// Records the candidates that no piece took (`used[i] == 0`) as not_on_a_line, up to `cap`
/// rejections in all.
void record_free_candidates(const std::vector<LineCandidate>& candidates, const std::vector<std::uint8_t>& used,
                            std::size_t cap, std::vector<RejectedCandidate>& rejected);

}  // namespace fieldline::robust
