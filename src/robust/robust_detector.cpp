#include "fieldline/robust_detector.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "../core/param_ranges.hpp"
#include "../core/stage_clock.hpp"
#include "field_features.hpp"
#include "robust_stages.hpp"

namespace fieldline {

const char* reject_reason_name(RejectReason reason) {
  switch (reason) {
    case RejectReason::above_field_boundary: return "above_field_boundary";
    case RejectReason::too_wide: return "too_wide";
    case RejectReason::low_contrast: return "low_contrast";
    case RejectReason::not_white: return "not_white";
    case RejectReason::sides_not_green: return "sides_not_green";
    case RejectReason::not_on_a_line: return "not_on_a_line";
    case RejectReason::light_band: return "light_band";
  }
  return "unknown";
}

namespace {

// The columns' colours, read row by row (memory order) rather than column by column, with the
// pixel format and the scan signal fixed outside the loops.
// Column pixels between two colour samples: a sixtieth of the height, 4 to 8 rows. The boundary
// and the carpet's greenness need no more (at 640x480 every 4 rows and every 8 give the same
// segments on the tuning split; the read is 7 % faster), and the boundary's step stays under 2 %
// of the height. Grey input's boundary follows the mean grey level over kGreyLevelStep rows,
// whose noise it was tuned for.
constexpr int kColourStepMin = 4, kColourStepMax = 8, kColourStepsPerHeight = 60;
constexpr int kGreyLevelStep = 4;

// Column k's i-th sample from the bottom is pixel row h - 1 - i * step; its scan signal goes to
// signal[first[k] + i] and, every `colour_every` samples, its colour to
// colours[k * ceil(n / colour_every) + i / colour_every]. `read_colour(row, k)` and
// `read_signal(row, k)` read column k's pixel of a row.
// The row loop of the column read: `write_signals(row, out)` writes every column's sample of one
// image row to out[first[k]].
template <typename ReadColour, typename WriteSignals>
void read_column_rows(const ImageView& image, const ScanLines& lines, const std::vector<std::uint32_t>& first, int n,
                      int colour_every, std::vector<PixelColour>& colours, std::vector<std::uint8_t>& signal,
                      ReadColour read_colour, WriteSignals write_signals) {
  // Plain pointers: the byte stores below may alias anything, so the vectors' data would be
  // reloaded for every sample.
  const std::size_t columns = first.size();
  PixelColour* const colour_data = colours.data();
  std::uint8_t* const signal_data = signal.data();
  const int h = image.height, step = lines.column_step;
  const std::ptrdiff_t row_bytes = static_cast<std::ptrdiff_t>(image.width) * bytes_per_pixel(image.format);
  // A column's samples run bottom to top, but its rows are read top to bottom: in rising memory
  // order, which the hardware prefetchers follow (a cold 640x480 frame's read takes about 7 us
  // less than bottom to top). The row a few steps ahead is fetched while this one is read, because
  // a camera frame arrives in memory, not in the cache.
  constexpr int kPrefetchRows = 4;
  for (int i = n - 1; i >= 0; --i) {
    const std::uint8_t* row = image.row(h - 1 - i * step);
    if (i >= kPrefetchRows) {
      const std::uint8_t* ahead = image.row(h - 1 - (i - kPrefetchRows) * step);
      for (std::ptrdiff_t b = 0; b < row_bytes; b += 64) FIELDLINE_PREFETCH(ahead + b);
    }
    write_signals(row, signal_data + i);
    // Colour every few samples is enough for the boundary and the carpet's statistics.
    if (i % colour_every == 0) {
      const std::size_t samples = static_cast<std::size_t>((n + colour_every - 1) / colour_every);
      PixelColour* colour_out = colour_data + i / colour_every;
      for (std::size_t k = 0; k < columns; ++k) colour_out[k * samples] = read_colour(row, k);
    }
  }
}

template <typename ReadColour, typename ReadSignal>
void read_columns_as(const ImageView& image, const ScanLines& lines, const std::vector<std::uint32_t>& first, int n,
                     int colour_every, std::vector<PixelColour>& colours, std::vector<std::uint8_t>& signal,
                     ReadColour read_colour, ReadSignal read_signal) {
  read_column_rows(
      image, lines, first, n, colour_every, colours, signal, read_colour,
      [columns = first.size(), first_sample = first.data(), read_signal](const std::uint8_t* row, std::uint8_t* out) {
        for (std::size_t k = 0; k < columns; ++k) out[first_sample[k]] = read_signal(row, k);
      });
}

// Three (or four, alpha last) bytes per pixel with red at byte `R` and blue at byte `2 - R` (rgb8,
// rgba8: R = 0; bgr8, bgra8: R = 2).
template <int R>
void read_columns_3(const ImageView& image, const ScanLines& lines, const std::vector<std::uint32_t>& first,
                    const std::vector<std::ptrdiff_t>& bytes, int n, int colour_every, ScanSignal signal,
                    std::vector<PixelColour>& colours, std::vector<std::uint8_t>& out) {
  const std::ptrdiff_t* at = bytes.data();
  const auto colour = [at](const std::uint8_t* row, std::size_t k) {
    const std::uint8_t* p = row + at[k];
    return colour_of_rgb(p[R], p[1], p[2 - R]);
  };
  if (signal == ScanSignal::min_channel) {
    read_columns_as(image, lines, first, n, colour_every, colours, out, colour,
                    [at](const std::uint8_t* row, std::size_t k) {
                      const std::uint8_t* p = row + at[k];
                      return min_channel(p[0], p[1], p[2]);
                    });
  } else {
    read_columns_as(image, lines, first, n, colour_every, colours, out, colour,
                    [at](const std::uint8_t* row, std::size_t k) {
                      const std::uint8_t* p = row + at[k];
                      return luma(p[R], p[1], p[2 - R]);
                    });
  }
}

// Two bytes per pixel, 4:2:2 with Y, U, V at Yuv422Layout's offsets (yuyv8 or uyvy8): column k's pixel is
// x = at[k] / 2, its pair starts at the even pixel.
template <int Y, int U, int V>
void read_columns_422(const ImageView& image, const ScanLines& lines, const std::vector<std::uint32_t>& first,
                      const std::vector<std::ptrdiff_t>& bytes, int n, int colour_every, ScanSignal signal,
                      std::vector<PixelColour>& colours, std::vector<std::uint8_t>& out,
                      std::vector<std::uint8_t>& scratch, std::vector<std::int16_t>& offsets) {
  const std::ptrdiff_t* at = bytes.data();
  const auto colour = [at](const std::uint8_t* row, std::size_t k) {
    return yuv422_colour(row + at[k], static_cast<int>(at[k] / 2), Yuv422Layout{Y, U, V});
  };
  if (signal == ScanSignal::luma) {
    read_columns_as(image, lines, first, n, colour_every, colours, out, colour,
                    [at](const std::uint8_t* row, std::size_t k) { return row[at[k] + Y]; });
    return;
  }
  // min(R, G, B) = clamp(Y + m(U, V)): the row's chroma bytes are gathered first, so that the
  // offsets m are computed in one vectorised loop over the columns.
  const std::size_t columns = first.size();
  scratch.resize(2 * columns);
  std::uint8_t* u = scratch.data();
  std::uint8_t* v = u + columns;
  offsets.resize(columns);
  std::int16_t* m = offsets.data();
  const std::uint32_t* first_sample = first.data();
  read_column_rows(image, lines, first, n, colour_every, colours, out, colour,
                   [&](const std::uint8_t* row, std::uint8_t* signal_out) {
                     for (std::size_t k = 0; k < columns; ++k) {
                       const std::uint8_t* pair = row + at[k] - ((at[k] >> 1) & 1) * 2;
                       u[k] = pair[U];
                       v[k] = pair[V];
                     }
                     robust::yuv_min_offsets(u, v, m, static_cast<int>(columns));
                     for (std::size_t k = 0; k < columns; ++k)
                       signal_out[first_sample[k]] = clamp_byte(row[at[k] + Y] + m[k]);
                   });
}

// `bytes[k]`: column k's byte offset within a row.
// `scratch` and `offsets`: buffers for the YUYV or UYVY chroma (resized here, kept by the caller).
void read_columns_of(const ImageView& image, const ScanLines& lines, const std::vector<std::uint32_t>& first,
                     const std::vector<std::ptrdiff_t>& bytes, int n, int colour_every, ScanSignal signal,
                     std::vector<PixelColour>& colours, std::vector<std::uint8_t>& out,
                     std::vector<std::uint8_t>& scratch, std::vector<std::int16_t>& offsets) {
  switch (image.format) {
    case PixelFormat::rgb8:
    case PixelFormat::rgba8:  // a column's pixel is at its byte offset; alpha is never read
      read_columns_3<0>(image, lines, first, bytes, n, colour_every, signal, colours, out);
      break;
    case PixelFormat::bgr8:
    case PixelFormat::bgra8:
      read_columns_3<2>(image, lines, first, bytes, n, colour_every, signal, colours, out);
      break;
    case PixelFormat::yuyv8:
      read_columns_422<kYuyvLayout.y, kYuyvLayout.u, kYuyvLayout.v>(image, lines, first, bytes, n, colour_every, signal,
                                                                    colours, out, scratch, offsets);
      break;
    case PixelFormat::uyvy8:
      read_columns_422<kUyvyLayout.y, kUyvyLayout.u, kUyvyLayout.v>(image, lines, first, bytes, n, colour_every, signal,
                                                                    colours, out, scratch, offsets);
      break;
    case PixelFormat::grey8: {  // the grey level is the signal and the sample's luma
      const std::ptrdiff_t* at = bytes.data();
      read_columns_as(
          image, lines, first, n, colour_every, colours, out,
          [at](const std::uint8_t* row, std::size_t k) {
            PixelColour c;
            c.luma = row[at[k]];
            return c;
          },
          [at](const std::uint8_t* row, std::size_t k) { return row[at[k]]; });
      break;
    }
  }
}

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

using Clock = detail::StageClock;
using detail::microseconds;

// Median of a histogram of values 0..size-1; 0 when empty.
int histogram_median(const std::uint32_t* histogram, int size) {
  std::uint64_t total = 0;
  for (int i = 0; i < size; ++i) total += histogram[i];
  if (total == 0) return 0;
  std::uint64_t seen = 0;
  for (int i = 0; i < size; ++i) {
    seen += histogram[i];
    if (2 * seen >= total) return i;
  }
  return size - 1;
}

// The carpet's gradient statistics read every this many samples of a column: plenty for a median.
constexpr int kStatisticsStep = 4;
// Images with a side below this give an empty result (no stripe has room for its flanks).
constexpr int kMinImageSide = 8;

}  // namespace

const char* robust_stage_name(RobustStage stage) {
  switch (stage) {
    case RobustStage::read_columns: return "read_columns";
    case RobustStage::field_boundary: return "field_boundary";
    case RobustStage::carpet_statistics: return "carpet_statistics";
    case RobustStage::read_rows: return "read_rows";
    case RobustStage::candidates: return "candidates";
    case RobustStage::width_rule: return "width_rule";
    case RobustStage::directions: return "directions";
    case RobustStage::grouping: return "grouping";
    case RobustStage::merging: return "merging";
    case RobustStage::clip_to_image: return "clip_to_image";
    case RobustStage::features: return "features";
    case RobustStage::count: break;
  }
  return "unknown";
}

void validate(const RobustParams& p) {
  validate(p.scan);
  detail::check_param_ranges(p.stripes);
  detail::check_param_ranges(p.boundary);
  detail::check_param_ranges(p.grouping);
  detail::check_param_ranges(p.features);
  // What a range cannot say.
  const StripeParams& s = p.stripes;
  require(s.trigger_max >= s.trigger_min, "stripes.trigger_max must be at least trigger_min (" +
                                              detail::param_number_text(s.trigger_min) + "), got " +
                                              detail::param_number_text(s.trigger_max));
  for (float w : s.max_width_by_row) {
    require(std::isfinite(w) && w >= 1 && w <= 4096, "stripes.max_width_by_row entries must be in 1..4096 px");
  }
}

namespace {
const RobustParams& validated(const RobustParams& params) {
  validate(params);
  return params;
}

// Per-stage timing: each mark() closes the stage that ran since the previous one.
class StageTimer {
 public:
  explicit StageTimer(RobustTimings& timing) : timing_(timing), start_(Clock::now()), last_(start_) {}
  void mark(RobustStage stage) {
    const Clock::time_point now = Clock::now();
    timing_.stage_us[static_cast<std::size_t>(stage)] = microseconds(last_, now);
    last_ = now;
  }
  // The totals by the coarse groups that RobustTimings has always reported.
  void finish() {
    const auto us = [&](RobustStage stage) { return timing_.stage_us[static_cast<std::size_t>(stage)]; };
    timing_.scan_us =
        us(RobustStage::read_columns) + us(RobustStage::field_boundary) + us(RobustStage::carpet_statistics);
    timing_.candidates_us = us(RobustStage::read_rows) + us(RobustStage::candidates) + us(RobustStage::width_rule) +
                            us(RobustStage::directions);
    timing_.grouping_us = us(RobustStage::grouping) + us(RobustStage::merging) + us(RobustStage::clip_to_image);
    timing_.features_us = us(RobustStage::features);
    timing_.total_us = microseconds(start_, Clock::now());
  }

 private:
  RobustTimings& timing_;
  Clock::time_point start_, last_;
};
}  // namespace

// Everything a detector keeps between frames besides its params: the scan lines of the last
// image layout and every per-frame buffer, allocated when the layout changes and reused. Each
// stage of detect() is one member function over these buffers.
struct RobustDetector::State {
  ScanLines lines_;
  std::vector<std::uint8_t> luma_;               // every scan line's scan signal
  std::vector<std::uint8_t> smoothing_scratch_;  // one scan line's signal before smoothing
  std::vector<std::uint8_t> radius_by_row_;      // box radius per image row
  struct BoxRun {
    int begin, end, radius;
  };
  std::vector<BoxRun> column_runs_;           // column samples [begin, end) of one box radius
  std::vector<std::uint8_t> line_radius_;     // per sample of one row or ray
  std::vector<PixelColour> colours_;          // the columns' colours (boundary, statistics)
  std::vector<int> column_index_;             // scan line index of each column
  std::vector<std::uint32_t> column_first_;   // its first pixel in ScanLines::pixels
  std::vector<std::ptrdiff_t> column_bytes_;  // its byte offset within a row
  int column_samples_ = 0;                    // samples per column
  int colour_every_ = 1;                      // column samples per colour sample
  int colour_samples_ = 0;                    // colour samples per column, from the bottom
  std::vector<std::uint8_t> chroma_scratch_;  // YUYV, UYVY: one row's U and V at the columns
  std::vector<std::int16_t> chroma_offsets_;  // and their min(R, G, B) - Y offsets
  std::vector<int> column_top_;               // per column: its topmost carpet sample, -1 if none
  std::vector<int> column_top_colour_;        // and its topmost carpet colour sample
  std::vector<std::uint32_t> gradient_histogram_;
  std::vector<std::uint32_t> greenness_histogram_;
  std::vector<SubpixelPoint> boundary_points_;
  std::vector<float> boundary_by_x_;
  std::vector<double> boundary_ys_;                         // the columns' tops before the outlier test
  std::vector<std::uint32_t> cell_start_, cell_items_;      // the grouping's grid, row by row
  std::vector<std::uint32_t> column_start_, column_items_;  // and column by column
  std::vector<std::uint32_t> order_, inliers_, run_;
  std::vector<std::uint8_t> used_;
  std::vector<double> projections_;
  std::vector<RobustSegment> pieces_;
  robust::FieldFeatureStage features_;  // the features stage's buffers
  std::vector<LineCandidate> wide_;     // stripes beyond the width rule, for the frame's own rule
  std::vector<int> contrast_scratch_;   // the candidates' contrasts, for the light-band test
  robust::WidthFitScratch width_fit_;
  robust::NeighbourScratch neighbour_scratch_;
  robust::CarpetStats carpet_;
  bool use_boundary_ = false;  // this frame: colour input and params.boundary.enabled

  void prepare_layout(const ImageView& image, const RobustParams& params);
  // The stages of one frame, in order.
  void read_columns(const ImageView& image, const RobustParams& params);
  void find_field_boundary(const ImageView& image, const RobustParams& params, RobustResult& result);
  void measure_carpet(const RobustParams& params, RobustResult& result);
  void read_rows(const ImageView& image, const RobustParams& params);
  void find_candidates(const ImageView& image, const RobustParams& params, RobustResult& result);
  void fit_width_rule(const ImageView& image, const RobustParams& params, RobustResult& result);
  void group_candidates(const ImageView& image, const RobustParams& params, RobustResult& result);
  void merge_pieces(const RobustParams& params, RobustResult& result);

 private:
  void smooth_column(const StripeParams& params, std::uint8_t* y, int count);
  void smooth_row_or_ray(const StripeParams& params, int scan, std::uint8_t* y, int count);
  void read_and_smooth(const ImageView& image, const StripeParams& params, int scan);
  robust::GroupingBuffers grouping_buffers() {
    return {cell_start_, cell_items_, column_start_, column_items_, order_,
            inliers_,    run_,        used_,         projections_,  pieces_};
  }
};

RobustDetector::RobustDetector(const RobustParams& params)
    : params_(validated(params)), state_(std::make_unique<State>()) {}
RobustDetector::~RobustDetector() = default;
RobustDetector::RobustDetector(const RobustDetector& other)
    : params_(other.params_), state_(std::make_unique<State>(other.state_ ? *other.state_ : State{})) {}
RobustDetector& RobustDetector::operator=(const RobustDetector& other) {
  if (this != &other) *this = RobustDetector(other);
  return *this;
}
// A moved-from detector has no state; its next detect() makes a new one.
RobustDetector::RobustDetector(RobustDetector&& other) noexcept = default;
RobustDetector& RobustDetector::operator=(RobustDetector&& other) noexcept = default;

void RobustDetector::detect(const ImageView& image, RobustResult& result) {
  StageTimer timer(result.timing = {});
  validate_image(image);
  result.width = image.width;
  result.height = image.height;
  result.trigger = 0;
  result.field_boundary.clear();
  result.candidates.clear();
  result.rejected.clear();
  result.segments.clear();
  result.features.clear();
  if (image.width < kMinImageSide || image.height < kMinImageSide) return timer.finish();
  if (!state_) state_ = std::make_unique<State>();  // after a move
  State& st = *state_;
  if (!st.lines_.matches(image)) {
    make_scan_lines(image, params_.scan, st.lines_);
    st.prepare_layout(image, params_);
  }
  st.read_columns(image, params_);
  timer.mark(RobustStage::read_columns);
  st.find_field_boundary(image, params_, result);
  timer.mark(RobustStage::field_boundary);
  st.measure_carpet(params_, result);
  timer.mark(RobustStage::carpet_statistics);
  st.read_rows(image, params_);
  timer.mark(RobustStage::read_rows);
  st.find_candidates(image, params_, result);
  timer.mark(RobustStage::candidates);
  st.fit_width_rule(image, params_, result);
  timer.mark(RobustStage::width_rule);
  robust::directions_from_neighbours(st.lines_, params_.stripes, st.neighbour_scratch_, result.candidates);
  timer.mark(RobustStage::directions);
  st.group_candidates(image, params_, result);
  timer.mark(RobustStage::grouping);
  st.merge_pieces(params_, result);
  timer.mark(RobustStage::merging);
  robust::clip_to_image(result.segments, image.width, image.height);
  timer.mark(RobustStage::clip_to_image);
  // result.segments are final here but for the features stage, which replaces a fitted circle's
  // chords by pieces along its arc (features.arc_pieces); stages that use them follow, one call each.
  st.features_.run(params_.features, result);  // marks the circle's chords in result.segments
  timer.mark(RobustStage::features);
  timer.finish();
}

// Everything that follows from the scan lines and the params alone, once per image layout.
void RobustDetector::State::prepare_layout(const ImageView& image, const RobustParams& params) {
  luma_.resize(lines_.pixels.size());
  // Scratch for one scan line (a Bresenham line has at most max(W, H) pixels).
  const std::size_t longest = static_cast<std::size_t>(std::max(image.width, image.height));
  smoothing_scratch_.resize(longest);
  line_radius_.resize(longest);
  // The box radius per image row follows the widest stripe expected there.
  radius_by_row_.resize(static_cast<std::size_t>(image.height));
  for (int row = 0; row < image.height; ++row) {
    const double radius =
        params.stripes.box_radius_fraction * robust::max_stripe_width(params.stripes, row, image.height);
    radius_by_row_[static_cast<std::size_t>(row)] =
        static_cast<std::uint8_t>(std::clamp(static_cast<int>(radius), 0, params.stripes.box_radius_max));
  }
  // Every column has the same rows: one radius per column sample, as runs of one radius.
  column_runs_.clear();
  for (int i = 0; i * lines_.column_step < image.height; ++i) {
    const int r = radius_by_row_[static_cast<std::size_t>(image.height - 1 - i * lines_.column_step)];
    if (column_runs_.empty() || column_runs_.back().radius != r) column_runs_.push_back({i, i, r});
    column_runs_.back().end = i + 1;
  }
  // The columns: their scan lines, first samples, byte offsets within a row and sample count
  // (every column_step rows), and room for a colour sample every few rows (grey input: a mean
  // grey level every kGreyLevelStep rows).
  column_index_.clear();
  for (int s = 0; s < lines_.count(); ++s) {
    if (lines_.vertical[static_cast<std::size_t>(s)]) column_index_.push_back(s);
  }
  const std::size_t columns = column_index_.size();
  column_first_.resize(columns);
  column_bytes_.resize(columns);
  for (std::size_t k = 0; k < columns; ++k) {
    const auto scan = static_cast<std::size_t>(column_index_[k]);
    column_first_[k] = lines_.begin[scan];
    column_bytes_[k] = static_cast<std::ptrdiff_t>(lines_.start[scan].x) * bytes_per_pixel(image.format);
  }
  column_samples_ =
      columns ? static_cast<int>(lines_.begin[static_cast<std::size_t>(column_index_[0]) + 1] - column_first_[0]) : 0;
  const int colour_step = image.format == PixelFormat::grey8
                              ? kGreyLevelStep
                              : std::clamp(image.height / kColourStepsPerHeight, kColourStepMin, kColourStepMax);
  colour_every_ = std::max(1, colour_step / lines_.column_step);
  colour_samples_ = (column_samples_ + colour_every_ - 1) / colour_every_;
  colours_.resize(columns * static_cast<std::size_t>(colour_samples_));
  column_top_.resize(columns);
  boundary_ys_.reserve(columns);
  column_top_colour_.resize(columns);
  // Bounded by max_candidates: reserved once, so that no frame allocates.
  wide_.reserve(static_cast<std::size_t>(params.stripes.max_candidates));
  width_fit_.samples.reserve(2 * static_cast<std::size_t>(params.stripes.max_candidates));
  width_fit_.by_scan.reserve(2 * static_cast<std::size_t>(params.stripes.max_candidates));
  width_fit_.along.reserve(2 * static_cast<std::size_t>(params.stripes.max_candidates));
  width_fit_.scan_begin.reserve(static_cast<std::size_t>(lines_.count()) + 1);
  width_fit_.run_split.reserve(static_cast<std::size_t>(lines_.count()));
  contrast_scratch_.reserve(static_cast<std::size_t>(params.stripes.max_candidates));
  gradient_histogram_.resize(256);
  greenness_histogram_.resize(256);
}

void RobustDetector::State::smooth_column(const StripeParams& params, std::uint8_t* y, int count) {
  std::uint8_t* scratch = smoothing_scratch_.data();
  if (params.box_radius_fraction > 0) {
    std::memcpy(scratch, y, static_cast<std::size_t>(count));
    for (const BoxRun& run : column_runs_) {
      if (run.radius > 0 && run.begin < count)
        robust::box_mean(scratch, y, run.begin, std::min(run.end, count), count, run.radius);
    }
  }
  if (params.smoothing) robust::smooth_121(y, count, scratch);
}

// A row has one radius; a ray one per pixel.
void RobustDetector::State::smooth_row_or_ray(const StripeParams& params, int scan, std::uint8_t* y, int count) {
  std::uint8_t* scratch = smoothing_scratch_.data();
  const bool box = params.box_radius_fraction > 0;
  const PixelPoint origin = lines_.start[static_cast<std::size_t>(scan)],
                   step = lines_.step[static_cast<std::size_t>(scan)];
  if (box && step.y == 0 && step.x != 0) {
    std::memcpy(scratch, y, static_cast<std::size_t>(count));
    robust::box_mean(scratch, y, 0, count, count, radius_by_row_[static_cast<std::size_t>(origin.y)]);
  } else if (box) {
    for (int i = 0; i < count; ++i)
      line_radius_[static_cast<std::size_t>(i)] = radius_by_row_[static_cast<std::size_t>(lines_.pixel_of(scan, i).y)];
    robust::smooth_box(y, count, line_radius_.data(), scratch);
  }
  if (params.smoothing) robust::smooth_121(y, count, scratch);
}

void RobustDetector::State::read_and_smooth(const ImageView& image, const StripeParams& params, int scan) {
  const std::uint32_t first = lines_.begin[static_cast<std::size_t>(scan)];
  const int count = static_cast<int>(lines_.begin[static_cast<std::size_t>(scan) + 1] - first);
  robust::read_signal(image, lines_, scan, params.signal, luma_.data() + first);
  smooth_row_or_ray(params, scan, luma_.data() + first, count);
}

// Stage 1. With a boundary to find: the columns' signal and their colours, read row by row
// (memory order) rather than column by column, then each column smoothed. Without one (the boundary
// off, or grey input with boundary.grey off): every scan line, since none is skipped.
void RobustDetector::State::read_columns(const ImageView& image, const RobustParams& params) {
  carpet_ = {};
  carpet_.colour = image.format != PixelFormat::grey8;
  use_boundary_ = params.boundary.enabled && (carpet_.colour || params.boundary.grey);
  if (!use_boundary_) {
    for (int s = 0; s < lines_.count(); ++s) read_and_smooth(image, params.stripes, s);
    return;
  }
  read_columns_of(image, lines_, column_first_, column_bytes_, column_samples_, colour_every_, params.stripes.signal,
                  colours_, luma_, chroma_scratch_, chroma_offsets_);
  for (std::size_t k = 0; k < column_index_.size(); ++k)
    smooth_column(params.stripes, luma_.data() + column_first_[k], column_samples_);
}

// Stage 2. The top of the carpet in each column from its colours, and the lower convex hull of
// those points.
void RobustDetector::State::find_field_boundary(const ImageView& image, const RobustParams& params,
                                                RobustResult& result) {
  boundary_points_.clear();
  boundary_by_x_.clear();
  if (!use_boundary_) return;
  const int n = column_samples_;
  const double run_fraction = carpet_.colour ? params.boundary.run_fraction : params.boundary.grey_run_fraction;
  const int run_limit = std::max(3, static_cast<int>(run_fraction * image.height));
  const int run_samples = std::max(2, run_limit / (colour_every_ * lines_.column_step));
  robust::GreyCarpetBand grey_band;
  if (!carpet_.colour) {
    // Grey input: each sample becomes the mean of the smoothed signal over its colour_every_
    // rows, so that the level's tolerance is not set by sensor noise.
    for (std::size_t k = 0; k < column_index_.size(); ++k) {
      const std::uint8_t* y = luma_.data() + column_first_[k];
      PixelColour* c = colours_.data() + k * static_cast<std::size_t>(colour_samples_);
      for (int i = 0; i < colour_samples_; ++i) {
        const int a = i * colour_every_, e = std::min(n, a + colour_every_);
        int sum = 0;
        for (int j = a; j < e; ++j) sum += y[j];
        c[i].luma = static_cast<std::uint8_t>(sum / std::max(1, e - a));
      }
    }
    grey_band = robust::grey_carpet_band(colours_.data(), column_index_.size(), colour_samples_,
                                         params.boundary.grey_band, greenness_histogram_.data());
  }
  for (std::size_t k = 0; k < column_index_.size(); ++k) {
    const PixelColour* c = colours_.data() + k * static_cast<std::size_t>(colour_samples_);
    const int top_sample = carpet_.colour ? robust::column_boundary(c, colour_samples_, run_samples)
                                          : robust::column_boundary_grey(c, colour_samples_, run_samples, grey_band);
    const int top = top_sample < 0 ? -1 : std::min(n - 1, colour_every_ * top_sample + colour_every_ - 1);
    column_top_colour_[k] = top_sample;
    column_top_[k] = top;
    // A column without any green (a vignetted corner, a robot filling it) says nothing about
    // where the carpet ends; the hull interpolates across it.
    if (top >= 0) {
      const PixelPoint column = lines_.start[static_cast<std::size_t>(column_index_[k])];
      boundary_points_.push_back({double(column.x), double(lines_.pixel_of(column_index_[k], top).y)});
    }
  }
  if (boundary_points_.empty()) return;
  robust::replace_boundary_outliers(
      boundary_points_, carpet_.colour ? params.boundary.outlier_columns : params.boundary.grey_outlier_columns,
      params.boundary.outlier_fraction * image.height, boundary_ys_);
  robust::lower_hull(boundary_points_);
  robust::boundary_by_column(boundary_points_, image.width, boundary_by_x_);
  result.field_boundary.assign(boundary_points_.begin(), boundary_points_.end());
}

// Stage 3. The carpet's gradient noise (the adaptive trigger) and its median greenness, from the
// columns below the boundary (without one: from every scan line).
void RobustDetector::State::measure_carpet(const RobustParams& params, RobustResult& result) {
  std::fill(gradient_histogram_.begin(), gradient_histogram_.end(), 0u);
  std::fill(greenness_histogram_.begin(), greenness_histogram_.end(), 0u);
  std::uint32_t* gradients = gradient_histogram_.data();
  std::uint32_t* greens = greenness_histogram_.data();
  const int span = params.stripes.edge_span;
  if (use_boundary_) {
    for (std::size_t k = 0; k < column_index_.size(); ++k) {
      const std::uint8_t* y = luma_.data() + column_first_[k];
      const int top = column_top_[k];
      for (int i = span; i + span <= top; i += kStatisticsStep)
        ++gradients[std::min(255, std::abs(int{y[i + span]} - int{y[i - span]}))];
      const PixelColour* c = colours_.data() + k * static_cast<std::size_t>(colour_samples_);
      for (int i = 1; i <= column_top_colour_[k]; ++i) {
        if (c[i].greenness > robust::kGreenFloor) ++greens[std::min(255, int{c[i].greenness})];
      }
    }
  } else {
    for (int s = 0; s < lines_.count(); ++s) {
      const std::uint32_t first = lines_.begin[static_cast<std::size_t>(s)];
      const int count = static_cast<int>(lines_.begin[static_cast<std::size_t>(s) + 1] - first);
      const std::uint8_t* y = luma_.data() + first;
      for (int i = span; i + span < count; ++i)
        ++gradients[std::min(255, std::abs(int{y[i + span]} - int{y[i - span]}))];
    }
  }
  // The carpet's gradient noise, robust to the lines in it.
  const double sigma = robust::kMadToSigma * histogram_median(gradients, 256);
  carpet_.trigger = std::clamp(static_cast<int>(std::lround(params.stripes.noise_factor * sigma)),
                               params.stripes.trigger_min, params.stripes.trigger_max);
  carpet_.greenness = histogram_median(greens, 256);
  result.trigger = carpet_.trigger;
}

// Stage 4. With a boundary, the rows and rays still unread, those entirely above it skipped.
void RobustDetector::State::read_rows(const ImageView& image, const RobustParams& params) {
  if (!use_boundary_) return;  // read with the columns
  float highest_field = 0;
  if (!boundary_by_x_.empty()) highest_field = *std::min_element(boundary_by_x_.begin(), boundary_by_x_.end());
  for (int s = 0; s < lines_.count(); ++s) {
    if (lines_.vertical[static_cast<std::size_t>(s)] ||
        lines_.start[static_cast<std::size_t>(s)].y < highest_field - params.boundary.margin_px)
      continue;
    read_and_smooth(image, params.stripes, s);
  }
}

// Stage 5. Two-sided candidates on every scan line read.
void RobustDetector::State::find_candidates(const ImageView& image, const RobustParams& params, RobustResult& result) {
  float highest_field = 0;
  if (!boundary_by_x_.empty()) highest_field = *std::min_element(boundary_by_x_.begin(), boundary_by_x_.end());
  // A camera model's widths are final; otherwise the frame's own widths extend the linear rule.
  const bool camera_widths = params.stripes.max_width_by_row.size() == static_cast<std::size_t>(image.height);
  wide_.clear();
  std::vector<LineCandidate>* wide = !camera_widths && params.stripes.wide_search_factor > 1 ? &wide_ : nullptr;
  const robust::StripeContext context{
      &image, &lines_, &params.stripes, &carpet_, &boundary_by_x_, params.boundary.margin_px, wide};
  for (int s = 0; s < lines_.count(); ++s) {
    const std::uint32_t first = lines_.begin[static_cast<std::size_t>(s)];
    const int count = static_cast<int>(lines_.begin[static_cast<std::size_t>(s) + 1] - first);
    if (use_boundary_ && !lines_.vertical[static_cast<std::size_t>(s)] &&
        lines_.start[static_cast<std::size_t>(s)].y < highest_field - params.boundary.margin_px)
      continue;  // not read (read_rows)
    robust::find_stripes(context, s, luma_.data() + first, count, result.candidates, result.rejected);
  }
}

// Stage 6. The stripes wider than the linear rule that the frame's own widths admit.
void RobustDetector::State::fit_width_rule(const ImageView& image, const RobustParams& params, RobustResult& result) {
  robust::admit_wide_stripes(lines_, wide_, image.height, params.stripes, width_fit_, result.candidates,
                             result.rejected);
  // With colour, the colour tests have let through only whitish stripes between green sides. Grey
  // input (light_band_grey) has nothing else against the bands: sun bands and mowing stripes
  // widen the frame's width rule, then pass as lines.
  if ((carpet_.colour && params.stripes.use_colour) || params.stripes.light_band_grey) {
    robust::reject_light_bands(lines_, image.height, params.stripes, contrast_scratch_, result.candidates,
                               result.rejected);
  }
}

// Stage 7. Candidates into collinear pieces (robust/line_grouping.cpp).
void RobustDetector::State::group_candidates(const ImageView& image, const RobustParams& params, RobustResult& result) {
  robust::GroupingBuffers buffers = grouping_buffers();
  robust::group_into_pieces(result.candidates, image.width, image.height, params.grouping, buffers);
}

// Stage 8. Pieces merged across gaps into result.segments, by support; the candidates no segment
// took recorded as rejected.
void RobustDetector::State::merge_pieces(const RobustParams& params, RobustResult& result) {
  robust::GroupingBuffers buffers = grouping_buffers();
  robust::merge_collinear_pieces(params.grouping, buffers, result.segments);
  if (params.stripes.record_rejected)
    robust::record_free_candidates(result.candidates, buffers.used,
                                   static_cast<std::size_t>(params.stripes.max_candidates), result.rejected);
}

}  // namespace fieldline
