#include <gtest/gtest.h>

#include <stdexcept>

#include "fieldline/selection_grid.hpp"

namespace fieldline {
namespace {

TEST(SelectionGrid, PaperExampleIsAMisprintOf6And4) {
  SelectionGrid grid;
  grid.reset(320, 200, 20);
  EXPECT_EQ(grid.columns(), 16);
  EXPECT_EQ(grid.rows(), 10);
  // The paper says "[120,80] -> [6,8]"; 120 / 20 = 6 and 80 / 20 = 4.
  EXPECT_EQ(grid.cell_of(120, 80), (PixelPoint{6, 4}));
  EXPECT_EQ(grid.cell_of(19, 19), (PixelPoint{0, 0}));
  EXPECT_EQ(grid.cell_of(20, 39), (PixelPoint{1, 1}));
}

TEST(SelectionGrid, PartialCellsRoundUp) {
  SelectionGrid grid;
  grid.reset(321, 201, 20);
  EXPECT_EQ(grid.columns(), 17);
  EXPECT_EQ(grid.rows(), 11);
  EXPECT_TRUE(grid.claim(320, 200));
  EXPECT_TRUE(grid.occupied(16, 10));
}

TEST(SelectionGrid, FirstPointPerCellWinsAndTheGridIsClearedPerImage) {
  const std::vector<ScanPoint> transitions = {
      {5, 5, 0}, {15, 15, 0}, {25, 5, 0},  // (15,15) shares cell (0,0) with (5,5)
      {6, 6, 1}, {30, 30, 1},              // (6,6) in cell (0,0) again: dropped
  };
  SelectionGrid grid;
  std::vector<ScanPoint> kept;
  select_points(transitions, 40, 40, SelectionGridParams{20}, grid, kept);
  EXPECT_EQ(kept, (std::vector<ScanPoint>{{5, 5, 0}, {25, 5, 0}, {30, 30, 1}}));
  // A second image starts from an empty grid.
  select_points({{15, 15, 3}}, 40, 40, SelectionGridParams{20}, grid, kept);
  EXPECT_EQ(kept, (std::vector<ScanPoint>{{15, 15, 3}}));
}

TEST(SortPoints, ByYThenX) {
  std::vector<ScanPoint> points = {{30, 10, 0}, {5, 20, 1}, {10, 10, 2}, {0, 0, 3}};
  sort_points(points);
  EXPECT_EQ(points, (std::vector<ScanPoint>{{0, 0, 3}, {10, 10, 2}, {30, 10, 0}, {5, 20, 1}}));
}

TEST(SelectionGrid, CellSizeGuards) {
  EXPECT_THROW(validate(SelectionGridParams{0}), std::invalid_argument);
  EXPECT_THROW(validate(SelectionGridParams{-3}), std::invalid_argument);
  EXPECT_THROW(validate(SelectionGridParams{kMaxCellSize + 1}), std::invalid_argument);
  EXPECT_THROW(validate(SelectionGridParams{1}), std::invalid_argument);  // issue 13: bounded work
  EXPECT_NO_THROW(validate(SelectionGridParams{kMinCellSize}));
}

}  // namespace
}  // namespace fieldline
