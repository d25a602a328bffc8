#pragma once
// Stages 3 and 4: the selection grid keeps one point per cell (the paper's Fig. 5), then the
// kept points are sorted by y, then x.

#include <cstdint>
#include <vector>

#include "fieldline/transitions.hpp"

namespace fieldline {

struct SelectionGridParams {
  /// Cell side in pixels, 2..4096. The paper: "20 pixels size cells", a 16x10 grid at 320x200.
  /// The lower bound bounds the work: at most W*H/4 kept points to sort (76,800 at 640x480).
  int cell_size = 20;
};

inline constexpr int kMinCellSize = 2;
inline constexpr int kMaxCellSize = 4096;

/// Throws std::invalid_argument naming "selection_grid.cell_size" when out of range.
void validate(const SelectionGridParams& params);

/// The boolean grid: ceil(W/c) x ceil(H/c) cells, cleared for every image.
class SelectionGrid {
 public:
  /// Sizes the grid for a width x height image (reusing memory) and clears every cell.
  void reset(int width, int height, int cell_size);
  int columns() const { return columns_; }
  int rows() const { return rows_; }
  int cell_size() const { return cell_size_; }
  /// Cell of a pixel by integer division: (x / c, y / c). The paper's example "[120,80] with
  /// 20 pixels cells -> [6,8]" is a misprint: 80 / 20 = 4, so the cell is [6,4].
  PixelPoint cell_of(int x, int y) const { return {x / cell_size_, y / cell_size_}; }
  bool occupied(int column, int row) const { return cells_[static_cast<std::size_t>(row) * columns_ + column] != 0; }
  /// Marks the cell of (x, y) and returns true if it was free; false if already taken.
  bool claim(int x, int y);

 private:
  std::vector<std::uint8_t> cells_;
  int columns_ = 0;
  int rows_ = 0;
  int cell_size_ = 1;
};

/// Keeps the first transition that lands in each cell, in the order of `transitions`
/// (rays in index order, each outwards), into `kept` (cleared first). `grid` is reset here.
void select_points(const std::vector<ScanPoint>& transitions, int width, int height, const SelectionGridParams& params,
                   SelectionGrid& grid, std::vector<ScanPoint>& kept);

/// Sorts by y, then by x, ascending. Kept points have distinct coordinates (one per cell),
/// so the order is total.
void sort_points(std::vector<ScanPoint>& points);

}  // namespace fieldline
