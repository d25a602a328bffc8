#include "fieldline/paper_detector.hpp"

#include "stage_clock.hpp"

namespace fieldline {

void validate(const PaperParams& params) {
  validate(params.detection_lines);
  validate(params.transitions);
  validate(params.selection_grid);
  validate(params.collinearity);
}

namespace {
using Clock = detail::StageClock;
using detail::microseconds;
const PaperParams& validated(const PaperParams& params) {
  validate(params);
  return params;
}
}  // namespace

// Everything a detector keeps between frames besides its params.
struct PaperDetector::State {
  explicit State(const CollinearityParams& collinearity) : search(collinearity) {}
  DetectionLines lines;
  RayOffsets offsets;
  SelectionGrid grid;
  CollinearitySearch search;
  std::vector<Segment> rank_scratch;
};

PaperDetector::PaperDetector(const PaperParams& params)
    : params_(validated(params)), state_(std::make_unique<State>(params_.collinearity)) {}
PaperDetector::~PaperDetector() = default;
PaperDetector::PaperDetector(const PaperDetector& other)
    : params_(other.params_),
      state_(other.state_ ? std::make_unique<State>(*other.state_)
                          : std::make_unique<State>(other.params_.collinearity)) {}
PaperDetector& PaperDetector::operator=(const PaperDetector& other) {
  if (this != &other) *this = PaperDetector(other);
  return *this;
}
// A moved-from detector has no state; its next detect() makes a new one.
PaperDetector::PaperDetector(PaperDetector&& other) noexcept = default;
PaperDetector& PaperDetector::operator=(PaperDetector&& other) noexcept = default;

const DetectionLines& PaperDetector::detection_lines() const {
  static const DetectionLines none;
  return state_ ? state_->lines : none;
}

void PaperDetector::detect(const ImageView& image, PaperResult& result) {
  const Clock::time_point start = Clock::now();
  validate_image(image);
  result.width = image.width;
  result.height = image.height;
  result.origin = {};
  result.ray_endpoints.clear();
  result.transitions.clear();
  result.points.clear();
  result.segments.clear();
  result.grid_columns = result.grid_rows = result.search_points = 0;
  result.timing = {};
  if (image.width < 2 || image.height < 2) {
    result.timing.total_us = microseconds(start, Clock::now());
    return;
  }

  if (!state_) state_ = std::make_unique<State>(params_.collinearity);  // after a move
  State& st = *state_;
  // Stages 1-2: detection lines (rebuilt only when the size changes; their byte offsets when the
  // layout changes) and transitions.
  if (st.lines.width != image.width || st.lines.height != image.height) {
    make_detection_lines(image.width, image.height, params_.detection_lines, st.lines);
  }
  if (!st.offsets.matches(st.lines, image)) make_ray_offsets(st.lines, image, st.offsets);
  result.origin = st.lines.origin;
  result.ray_endpoints.assign(st.lines.endpoints.begin(), st.lines.endpoints.end());
  // Worst cases, so that no later frame of this size grows them: a transition per ray pixel,
  // a kept point per grid cell. (Segments grow with the frames' content and keep their memory.)
  result.transitions.reserve(st.lines.pixels.size());
  const auto cells = [&](int side) {
    return (side + params_.selection_grid.cell_size - 1) / params_.selection_grid.cell_size;
  };
  result.points.reserve(static_cast<std::size_t>(cells(image.width)) * cells(image.height));
  find_transitions(image, st.lines, st.offsets, params_.transitions, result.transitions);
  const Clock::time_point scanned = Clock::now();

  // Stages 3-4: one point per grid cell, then sorted by y, x.
  select_points(result.transitions, image.width, image.height, params_.selection_grid, st.grid, result.points);
  sort_points(result.points);
  result.grid_columns = st.grid.columns();
  result.grid_rows = st.grid.rows();
  const Clock::time_point selected = Clock::now();

  // Stages 5-7: collinear triples, segments, ranking.
  st.search.run(result.points, result.segments);
  result.search_points = st.search.stats().search_points;
  rank_segments(result.segments, st.rank_scratch);
  const Clock::time_point finished = Clock::now();

  result.timing.scan_us = microseconds(start, scanned);
  result.timing.select_us = microseconds(scanned, selected);
  result.timing.collinear_us = microseconds(selected, finished);
  result.timing.total_us = microseconds(start, finished);
}

}  // namespace fieldline
