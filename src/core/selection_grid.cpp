#include "fieldline/selection_grid.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "param_ranges.hpp"

namespace fieldline {

void validate(const SelectionGridParams& params) { detail::check_param_ranges(params); }

void SelectionGrid::reset(int width, int height, int cell_size) {
  cell_size_ = cell_size;
  columns_ = (width + cell_size - 1) / cell_size;
  rows_ = (height + cell_size - 1) / cell_size;
  cells_.assign(static_cast<std::size_t>(columns_) * rows_, 0);
}

bool SelectionGrid::claim(int x, int y) {
  const PixelPoint cell = cell_of(x, y);
  std::uint8_t& taken = cells_[static_cast<std::size_t>(cell.y) * columns_ + cell.x];
  if (taken) return false;
  taken = 1;
  return true;
}

void select_points(const std::vector<ScanPoint>& transitions, int width, int height, const SelectionGridParams& params,
                   SelectionGrid& grid, std::vector<ScanPoint>& kept) {
  kept.clear();
  grid.reset(width, height, params.cell_size);
  for (const ScanPoint& point : transitions) {
    if (grid.claim(point.x, point.y)) kept.push_back(point);
  }
}

void sort_points(std::vector<ScanPoint>& points) {
  std::sort(points.begin(), points.end(),
            [](const ScanPoint& a, const ScanPoint& b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
}

}  // namespace fieldline
