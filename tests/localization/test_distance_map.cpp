#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fieldline/localization/distance_map.hpp"
#include "fieldline/truth/scene.hpp"

namespace fieldline {
namespace {

TEST(DistanceMap, NearestLinePointByHand) {
  const FieldModel field = field_preset("spl");  // line centres: 9 x 6 m, circle radius 0.75
  // Beside the halfway line (x = 0), outside the circle: 0.15 m from the halfway line, 0.757 m
  // from the circle, 1.5 m from the touch line.
  EXPECT_NEAR(distance_to_lines(field, {0.15, 1.5}), 0.15, 1e-12);
  // Inside the circle, closer to it than to the halfway line or the centre mark (0.65 m away):
  // (0.7, 0) is 0.05 m from the circle.
  EXPECT_NEAR(distance_to_lines(field, {0.7, 0.0}), 0.05, 1e-12);
  // Outside the field beyond the corner (4.5, 3): the corner itself is nearest.
  const FieldPoint q = nearest_line_point(field, {5.5, 4.0});
  EXPECT_NEAR(q.x, 4.5, 1e-12);
  EXPECT_NEAR(q.y, 3.0, 1e-12);
  EXPECT_NEAR(distance_to_lines(field, {5.5, 4.0}), std::hypot(1.0, 1.0), 1e-12);
}

TEST(DistanceMap, ArcEndpointsAreNearestOutsideTheArcsSpan) {
  FieldModel field;
  field.carpet_half_length = field.carpet_half_width = 3;
  // A quarter circle of radius 1 from angle 0 to pi/2 about the origin.
  field.arcs.push_back({"quarter", {0, 0}, 1.0, 0, 3.14159265358979323846 / 2});
  EXPECT_NEAR(distance_to_lines(field, {2.0, 2.0}), std::hypot(2.0, 2.0) - 1, 1e-12);  // inside the span
  // At angle -pi/2 (outside the span): the nearer endpoint is (1, 0).
  EXPECT_NEAR(distance_to_lines(field, {0.0, -2.0}), std::hypot(1.0, 2.0), 1e-12);
  // At angle pi: the nearer endpoint is (0, 1).
  EXPECT_NEAR(distance_to_lines(field, {-2.0, 0.0}), std::hypot(2.0, 1.0), 1e-12);
}

TEST(DistanceMap, MatchesBruteForceAtRandomPoints) {
  for (const char* preset : {"msl", "spl"}) {
    const FieldModel field = field_preset(preset);
    const FieldDistanceMap map(field);
    SplitMix64 rng(7);
    int within_a_millimetre = 0, n = 4000;
    double worst = 0;
    for (int i = 0; i < n; ++i) {
      const double x = rng.uniform(-field.carpet_half_length, field.carpet_half_length);
      const double y = rng.uniform(-field.carpet_half_width, field.carpet_half_width);
      const double error = std::abs(map.distance(x, y) - distance_to_lines(field, {x, y}));
      worst = std::max(worst, error);
      if (error < 1e-3) ++within_a_millimetre;
    }
    // Along straight lines the tangent lines are exact; only cells where the nearest line changes
    // (medial axes, line ends) or curves (arcs) are off, and by less than a cell.
    EXPECT_GT(within_a_millimetre, 0.97 * n) << preset;
    EXPECT_LT(worst, map.params().resolution) << preset;
  }
}

TEST(DistanceMap, JacobianMatchesFiniteDifferences) {
  const FieldModel field = field_preset("msl");
  const FieldDistanceMap map(field);
  SplitMix64 rng(11);
  const double h = 1e-6;
  int checked = 0;
  for (int i = 0; i < 500; ++i) {
    const double x = rng.uniform(-11, 11), y = rng.uniform(-7, 7);
    // Central differences inside one cell (the interpolant is smooth there).
    const double res = map.params().resolution;
    const double fx = (x - map.min_x()) / res - std::floor((x - map.min_x()) / res);
    const double fy = (y - map.min_y()) / res - std::floor((y - map.min_y()) / res);
    if (fx < 0.01 || fx > 0.99 || fy < 0.01 || fy > 0.99) continue;
    const LineOffset o = map.offset(x, y);
    const LineOffset px = map.offset(x + h, y), mx = map.offset(x - h, y);
    const LineOffset py = map.offset(x, y + h), my = map.offset(x, y - h);
    EXPECT_NEAR(o.jacobian[0], (px.x - mx.x) / (2 * h), 1e-4);
    EXPECT_NEAR(o.jacobian[1], (py.x - my.x) / (2 * h), 1e-4);
    EXPECT_NEAR(o.jacobian[2], (px.y - mx.y) / (2 * h), 1e-4);
    EXPECT_NEAR(o.jacobian[3], (py.y - my.y) / (2 * h), 1e-4);
    ++checked;
  }
  EXPECT_GT(checked, 400);
}

TEST(DistanceMap, OffsetAcrossAStraightLineIsExactBelowTheResolution) {
  // 3 mm beside the halfway line, well inside one 2 cm cell: an interpolated distance would be
  // flat here; the interpolated offset is exact.
  const FieldDistanceMap map(field_preset("msl"));
  for (double dx : {-0.013, -0.003, 0.0, 0.003, 0.007}) {
    EXPECT_NEAR(map.offset(dx, 1.0).x, dx, 1e-6);
    EXPECT_NEAR(map.offset(dx, 1.0).y, 0.0, 1e-6);
  }
}

TEST(DistanceMap, GrowsBeyondTheGrid) {
  const FieldModel field = field_preset("spl");
  const FieldDistanceMap map(field);
  const double edge_x = map.min_x() + (map.columns() - 1) * map.params().resolution;
  const double d0 = map.distance(edge_x, 0.0);
  EXPECT_NEAR(map.distance(edge_x + 2.0, 0.0), d0 + 2.0, 1e-3);
  EXPECT_NEAR(map.distance(-edge_x - 5.0, 0.0), d0 + 5.0, 1e-3);
  EXPECT_EQ(map.offset(edge_x + 2.0, 0.0).jacobian[0], 1.0);
}

// Found by fuzz_localization: a NaN point (or a pose with a NaN) reached static_cast<int>(NaN),
// undefined behaviour (on x86-64 an index of INT_MIN, a read far outside the grid).
TEST(DistanceMap, NonFinitePointsGiveANonFiniteOffsetWithoutLeavingTheGrid) {
  const FieldModel field = field_preset("spl");
  const FieldDistanceMap map(field);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (const FieldPoint p : {FieldPoint{nan, 0.0}, FieldPoint{0.0, nan}, FieldPoint{nan, nan}, FieldPoint{inf, -inf},
                             FieldPoint{-inf, 1.0}}) {
    const LineOffset o = map.offset(p.x, p.y);
    EXPECT_FALSE(std::isfinite(o.x) && std::isfinite(o.y)) << p.x << ", " << p.y;
  }
  EXPECT_TRUE(std::isnan(map.distance(nan, 1.0)));
}

TEST(DistanceMap, RejectsBadParamsAndEmptyFields) {
  const FieldModel field = field_preset("spl");
  EXPECT_THROW(FieldDistanceMap(field, {0.001, 1.0}), std::invalid_argument);
  EXPECT_THROW(FieldDistanceMap(field, {0.02, -1.0}), std::invalid_argument);
  EXPECT_THROW(FieldDistanceMap(field, {std::nan(""), 1.0}), std::invalid_argument);
  FieldModel empty = field;
  empty.lines.clear();
  empty.arcs.clear();
  EXPECT_THROW((FieldDistanceMap(empty)), std::invalid_argument);
}

}  // namespace
}  // namespace fieldline
