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

PaperDetector::PaperDetector(const PaperParams& params)
    : params_(validated(params)), search_(params.collinearity) {}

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

  // Stages 1-2: detection lines (rebuilt only when the size changes; their byte offsets when the
  // layout changes) and transitions.
  if (lines_.width != image.width || lines_.height != image.height) {
    make_detection_lines(image.width, image.height, params_.detection_lines, lines_);
  }
  if (!offsets_.matches(lines_, image)) make_ray_offsets(lines_, image, offsets_);
  result.origin = lines_.origin;
  result.ray_endpoints.assign(lines_.endpoints.begin(), lines_.endpoints.end());
  // Worst cases, so that no later frame of this size grows them: a transition per ray pixel,
  // a kept point per grid cell. (Segments grow with the frames' content and keep their memory.)
  result.transitions.reserve(lines_.pixels.size());
  const auto cells = [&](int side) { return (side + params_.selection_grid.cell_size - 1) / params_.selection_grid.cell_size; };
  result.points.reserve(static_cast<std::size_t>(cells(image.width)) * cells(image.height));
  find_transitions(image, lines_, offsets_, params_.transitions, result.transitions);
  const Clock::time_point scanned = Clock::now();

  // Stages 3-4: one point per grid cell, then sorted by y, x.
  select_points(result.transitions, image.width, image.height, params_.selection_grid, grid_, result.points);
  sort_points(result.points);
  result.grid_columns = grid_.columns();
  result.grid_rows = grid_.rows();
  const Clock::time_point selected = Clock::now();

  // Stages 5-7: collinear triples, segments, ranking.
  search_.run(result.points, result.segments);
  result.search_points = search_.stats().search_points;
  rank_segments(result.segments, rank_scratch_);
  const Clock::time_point finished = Clock::now();

  result.timing.scan_us = microseconds(start, scanned);
  result.timing.select_us = microseconds(scanned, selected);
  result.timing.collinear_us = microseconds(selected, finished);
  result.timing.total_us = microseconds(start, finished);
}

}  // namespace fieldline
