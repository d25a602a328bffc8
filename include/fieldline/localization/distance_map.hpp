#pragma once
// The field's distance map: for any ground point, the offset from the nearest painted line's
// centre line (lines and arcs of a FieldModel), precomputed once per field on a fine grid and
// read back with bilinear interpolation.
//
// What a node stores: the tangent line of its nearest line point (a unit normal n and n . q), so a
// lookup evaluates the signed distance n . p - n . q of each of the cell's four corners' tangent
// lines and keeps the smallest. Along a straight line this is exact at any position inside the
// cell, far below the grid's resolution; across a medial axis (half-way between two lines, where
// the nearest line switches) each corner still measures the distance to its own line, so there
// is no false minimum. Interpolating distances instead would give every line a flat floor one
// cell wide, and interpolating offset vectors would put a false line on every medial axis.

#include <cstddef>
#include <vector>

#include "fieldline/geometry/field_model.hpp"

namespace fieldline {

/// The nearest point of the field's painted centre lines (lines and arcs; spots are not lines)
/// to `point`, by brute force over every primitive. The reference the map is built from and
/// tested against.
FieldPoint nearest_line_point(const FieldModel& field, const FieldPoint& point);
double distance_to_lines(const FieldModel& field, const FieldPoint& point);

struct DistanceMapParams {
  double resolution = 0.02;  ///< metres between grid nodes (0.005..0.5)
  double margin = 1.0;       ///< metres the grid extends beyond the carpet's edge (0..10)
};

/// Throws std::invalid_argument naming the field.
void validate(const DistanceMapParams& params);

/// The offset of a point from its nearest line centre (as the point minus its foot on the
/// nearest corner's tangent line) and its 2x2 Jacobian d(offset)/d(point), row-major:
/// {d ox/dx, d ox/dy, d oy/dx, d oy/dy} (= n n^T inside the grid).
struct LineOffset {
  double x = 0, y = 0;
  double jacobian[4] = {1, 0, 0, 1};
};

class FieldDistanceMap {
 public:
  /// Builds the grid (about 1 M nodes for a 22 x 14 m field at 2 cm; tens of milliseconds).
  /// Throws std::invalid_argument for bad params or a field without lines.
  explicit FieldDistanceMap(const FieldModel& field, const DistanceMapParams& params = {});

  /// Offset from the nearest line centre, from the cell's corners' tangent lines. Outside the
  /// grid, the offset at the nearest grid point plus the remaining displacement (so distances
  /// keep growing).
  LineOffset offset(double x, double y) const;
  /// |offset(x, y)|.
  double distance(double x, double y) const;

  const FieldModel& field() const { return field_; }
  const DistanceMapParams& params() const { return params_; }
  double min_x() const { return min_x_; }
  double min_y() const { return min_y_; }
  int columns() const { return columns_; }
  int rows() const { return rows_; }
  std::size_t memory_bytes() const { return nodes_.size() * sizeof(Node); }

 private:
  FieldModel field_;
  DistanceMapParams params_;
  double min_x_ = 0, min_y_ = 0, inverse_resolution_ = 0;
  int columns_ = 0, rows_ = 0;
  struct Node {
    float nx, ny, c;  ///< tangent line of the nearest line point: nx * x + ny * y = c
  };
  std::vector<Node> nodes_;  ///< row-major from (min_x, min_y)
};

}  // namespace fieldline
