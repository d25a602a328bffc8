// Robust mode's stage 8 (src/robust/field_features.cpp): intersections of hand-placed segments,
// the ellipse fit on exact and noisy points, and the centre circle of a rendered scene.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "field_features.hpp"  // src/robust: the stage's free functions
#include "fieldline/field_features.hpp"
#include "fieldline/robust_detector.hpp"
#include "fieldline/truth/feature_scoring.hpp"
#include "fieldline/truth/renderer.hpp"
#include "fieldline/truth/scene.hpp"

namespace fieldline {
namespace {

constexpr double kPi = 3.14159265358979323846;

RobustSegment segment(double x0, double y0, double x1, double y1) {
  RobustSegment s;
  s.start = {x0, y0};
  s.end = {x1, y1};
  s.support = 10;
  return s;
}

std::vector<FieldIntersection> intersections_of(const std::vector<RobustSegment>& segments,
                                                const FeatureParams& params = {}) {
  std::vector<FieldIntersection> out;
  robust::find_intersections(segments, params, out);
  return out;
}

TEST(FieldIntersections, LCornerWhereBothEnd) {
  // (100, 100)-(200, 100) and (200, 100)-(200, 250): both end at (200, 100), at 90 degrees.
  const auto found = intersections_of({segment(100, 100, 198, 100), segment(200, 103, 200, 250)});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].type, IntersectionType::l_corner);
  EXPECT_NEAR(found[0].at.x, 200, 1e-9);
  EXPECT_NEAR(found[0].at.y, 100, 1e-9);
  EXPECT_NEAR(found[0].angle_deg, 90, 1e-9);
  EXPECT_EQ(found[0].first, 0);
  EXPECT_EQ(found[0].second, 1);
}

TEST(FieldIntersections, TJunctionNamesTheStemFirst) {
  // A stem from (150, 200) up to (150, 105) ends on the interior of (50, 100)-(300, 100).
  const auto found = intersections_of({segment(50, 100, 300, 100), segment(150, 200, 150, 105)});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].type, IntersectionType::t_junction);
  EXPECT_NEAR(found[0].at.x, 150, 1e-9);
  EXPECT_NEAR(found[0].at.y, 100, 1e-9);
  EXPECT_EQ(found[0].first, 1);  // the stem
  EXPECT_EQ(found[0].second, 0);
}

TEST(FieldIntersections, XCrossingAtItsAngle) {
  // y = x through (100, 100)-(300, 300) crosses y = 200 (x 50..350) at (200, 200), 45 degrees.
  const auto found = intersections_of({segment(100, 100, 300, 300), segment(50, 200, 350, 200)});
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].type, IntersectionType::x_crossing);
  EXPECT_NEAR(found[0].at.x, 200, 1e-9);
  EXPECT_NEAR(found[0].at.y, 200, 1e-9);
  EXPECT_NEAR(found[0].angle_deg, 45, 1e-9);
}

TEST(FieldIntersections, NearParallelRejected) {
  // 20 degrees apart, below intersection_min_angle_deg (25): no intersection though they touch.
  const double angle = 20 * kPi / 180;
  const auto found = intersections_of(
      {segment(100, 100, 300, 100), segment(300, 100, 300 + 100 * std::cos(angle), 100 + 100 * std::sin(angle))});
  EXPECT_TRUE(found.empty());
  FeatureParams lower;
  lower.intersection_min_angle_deg = 15;
  EXPECT_EQ(intersections_of({segment(100, 100, 300, 100),
                              segment(300, 100, 300 + 100 * std::cos(angle), 100 + 100 * std::sin(angle))},
                             lower)
                .size(),
            1u);
}

TEST(FieldIntersections, GapThreshold) {
  // The vertical segment stops 11 px short of the horizontal one: inside a 12 px gap, outside 10.
  const std::vector<RobustSegment> segments{segment(50, 100, 300, 100), segment(150, 200, 150, 111)};
  FeatureParams params;
  params.intersection_gap_px = 12;
  const auto within = intersections_of(segments, params);
  ASSERT_EQ(within.size(), 1u);
  EXPECT_EQ(within[0].type, IntersectionType::t_junction);
  params.intersection_gap_px = 10;
  EXPECT_TRUE(intersections_of(segments, params).empty());
}

TEST(FieldIntersections, ChordsOfAnEllipseAreSkipped) {
  std::vector<RobustSegment> segments{segment(100, 100, 198, 100), segment(200, 103, 200, 250)};
  segments[1].circle = 0;
  EXPECT_TRUE(intersections_of(segments).empty());
}

// Points of centre (320.5, 240.25), semi-axes 150 and 60, major axis at 30 degrees.
FieldEllipse known_ellipse() {
  FieldEllipse e;
  e.centre = {320.5, 240.25};
  e.semi_major = 150;
  e.semi_minor = 60;
  e.angle = 30 * kPi / 180;
  return e;
}

TEST(EllipseFit, ExactPointsGiveTheEllipseBack) {
  const FieldEllipse truth = known_ellipse();
  std::vector<SubpixelPoint> points;
  for (int k = 0; k < 40; ++k) points.push_back(truth.point_at(0.3 + 2 * kPi * k / 40));
  FieldEllipse fitted;
  ASSERT_TRUE(fit_ellipse(points.data(), points.size(), fitted));
  EXPECT_NEAR(fitted.centre.x, truth.centre.x, 1e-6);
  EXPECT_NEAR(fitted.centre.y, truth.centre.y, 1e-6);
  EXPECT_NEAR(fitted.semi_major, truth.semi_major, 1e-6);
  EXPECT_NEAR(fitted.semi_minor, truth.semi_minor, 1e-6);
  EXPECT_NEAR(fitted.angle, truth.angle, 1e-6);
  for (const SubpixelPoint& p : points) EXPECT_NEAR(ellipse_distance(fitted, p.x, p.y), 0, 1e-6);
}

TEST(EllipseFit, ExactPointsOfAQuarterArc) {
  // A third of the arc only (as a partly visible circle gives): still exact.
  const FieldEllipse truth = known_ellipse();
  std::vector<SubpixelPoint> points;
  for (int k = 0; k < 30; ++k) points.push_back(truth.point_at(1.0 + 2.1 * k / 29));
  FieldEllipse fitted;
  ASSERT_TRUE(fit_ellipse(points.data(), points.size(), fitted));
  EXPECT_NEAR(fitted.centre.x, truth.centre.x, 1e-6);
  EXPECT_NEAR(fitted.centre.y, truth.centre.y, 1e-6);
  EXPECT_NEAR(fitted.semi_major, truth.semi_major, 1e-6);
  EXPECT_NEAR(fitted.semi_minor, truth.semi_minor, 1e-6);
  EXPECT_NEAR(fitted.angle, truth.angle, 1e-6);
}

TEST(EllipseFit, NoisyPointsWithinTheirNoise) {
  // 200 points with 0.5 px Gaussian-like noise (a sum of uniforms from the raw engine, seed 7).
  const FieldEllipse truth = known_ellipse();
  std::mt19937 engine(7);
  const auto noise = [&] {
    double sum = 0;
    for (int k = 0; k < 12; ++k) sum += static_cast<double>(engine()) / 4294967296.0;
    return 0.5 * (sum - 6);
  };
  std::vector<SubpixelPoint> points;
  for (int k = 0; k < 200; ++k) {
    const SubpixelPoint p = truth.point_at(2 * kPi * k / 200);
    points.push_back({p.x + noise(), p.y + noise()});
  }
  FieldEllipse fitted;
  ASSERT_TRUE(fit_ellipse(points.data(), points.size(), fitted));
  EXPECT_NEAR(fitted.centre.x, truth.centre.x, 0.3);
  EXPECT_NEAR(fitted.centre.y, truth.centre.y, 0.3);
  EXPECT_NEAR(fitted.semi_major, truth.semi_major, 0.5);
  EXPECT_NEAR(fitted.semi_minor, truth.semi_minor, 0.5);
  EXPECT_NEAR(fitted.angle, truth.angle, 0.01);
  robust::measure_ellipse(points.data(), points.size(), fitted);
  EXPECT_NEAR(fitted.rms_px, 0.5, 0.1);  // the noise's own spread
  EXPECT_DOUBLE_EQ(fitted.coverage(), 1.0);
}

TEST(EllipseFit, CollinearPointsAreNoEllipse) {
  std::vector<SubpixelPoint> points;
  for (int k = 0; k < 20; ++k) points.push_back({10.0 + 5 * k, 20.0 + 2 * k});
  FieldEllipse fitted;
  EXPECT_FALSE(fit_ellipse(points.data(), points.size(), fitted));
}

// The MSL field from 4 m behind the centre circle, looking at it (the default camera: 640x480,
// 0.7 m up, pitched 0.4 rad down): the whole circle is in view.
Scene centre_circle_scene() {
  const FieldModel field = field_preset("msl");
  const PinholeCamera camera{PinholeIntrinsics{}, CameraMount{}};
  Scene scene = make_scene(field, camera, RobotPose{-4.0, 0.3, 0.0}, Look::clean, 3);
  scene.goals = false;
  return scene;
}

// The truth's centre circle, or null.
const TruthEllipse* centre_circle_of(const GroundTruth& truth) {
  for (const TruthEllipse& e : truth.features.ellipses)
    if (e.arc == "centre circle") return &e;
  return nullptr;
}

TEST(FieldFeatures, RenderedCentreCircleIsAnEllipseNotChords) {
  const Scene scene = centre_circle_scene();
  const Image image = render_scene(scene);
  const GroundTruth truth = ground_truth(scene);
  const TruthEllipse* circle = centre_circle_of(truth);
  ASSERT_NE(circle, nullptr);
  ASSERT_GT(circle->visible_fraction, 0.9);

  RobustDetector detector;
  RobustResult result;
  detector.detect(image.view(), result);
  ASSERT_FALSE(result.features.ellipses.empty());
  const FieldEllipse& found = result.features.ellipses.front();
  const FieldEllipse& expected = circle->ellipse;
  EXPECT_NEAR(found.centre.x, expected.centre.x, 2.0);
  EXPECT_NEAR(found.centre.y, expected.centre.y, 2.0);
  EXPECT_NEAR(found.semi_major, expected.semi_major, 0.02 * expected.semi_major);
  EXPECT_NEAR(found.semi_minor, expected.semi_minor, 0.03 * expected.semi_minor);
  EXPECT_GT(found.coverage(), 0.8);
  EXPECT_LT(found.rms_px, 1.0);
  // The chords are marked and belong to it; no straight segment lies along the circle.
  int chords = 0;
  for (const RobustSegment& s : result.segments) {
    const double mx = (s.start.x + s.end.x) / 2, my = (s.start.y + s.end.y) / 2;
    const bool on_circle = ellipse_distance(expected, s.start.x, s.start.y) < 4 &&
                           ellipse_distance(expected, s.end.x, s.end.y) < 4 && ellipse_distance(expected, mx, my) < 4;
    if (s.circle >= 0) {
      EXPECT_EQ(s.circle, 0);
      EXPECT_TRUE(on_circle) << s.start.x << "," << s.start.y << " - " << s.end.x << "," << s.end.y;
      ++chords;
    } else {
      EXPECT_FALSE(on_circle) << "unmarked chord " << s.start.x << "," << s.start.y << " - " << s.end.x << ","
                              << s.end.y;
    }
  }
  EXPECT_GE(chords, 3);
  EXPECT_EQ(found.chords, chords);
  // No intersection among the chords (they would be false L corners).
  for (const FieldIntersection& x : result.features.intersections) {
    EXPECT_LT(result.segments[static_cast<std::size_t>(x.first)].circle, 0);
    EXPECT_LT(result.segments[static_cast<std::size_t>(x.second)].circle, 0);
  }
  EXPECT_GT(result.timing.features_us, 0);
}

// At a junction the crossing line's paint breaks a line's stripes short of it, by more as the
// lines widen: on rendered 640x480 scenes (the default camera, seeded poses with junctions in
// view) the segments' ends fall 13 to 25 px short of many true junctions, which the default
// intersection_gap_px (28) reaches and 12 px does not. Scored as the eval does (score_features).
TEST(FieldFeatures, RenderedJunctionsAreFoundWhereTheStripesStopShort) {
  const FieldModel field = field_preset("msl");
  const PinholeCamera camera{PinholeIntrinsics{}, CameraMount{}};
  FeatureScore near_gap, default_gap;
  const RobotPose poses[] = {{5.5, 2.5, 0.2},   {5.5, -2.5, -0.2}, {6.0, 0.0, 0.0},   {-5.5, 2.0, 3.0},
                             {0.0, -3.5, -1.4}, {-1.0, 3.5, 1.7},  {6.5, -4.0, -0.6}, {-6.0, -3.0, -2.6}};
  for (int k = 0; k < 8; ++k) {
    const Scene scene = make_scene(field, camera, poses[k], Look::clean, 100 + static_cast<std::uint64_t>(k));
    const Image image = render_scene(scene);
    const GroundTruth truth = ground_truth(scene);
    RobustParams twelve;
    twelve.features.intersection_gap_px = 12;
    for (auto [params, score] : {std::pair{RobustParams{}, &default_gap}, std::pair{twelve, &near_gap}}) {
      RobustDetector detector(params);
      RobustResult result;
      detector.detect(image.view(), result);
      *score += score_features(truth, result.features);
    }
  }
  // Measured: 15 complete true junctions; 12 px finds 3 of its 9, the default 6 of its 10.
  EXPECT_EQ(default_gap.true_intersections, 15);
  EXPECT_GE(default_gap.intersection_hits, 2 * near_gap.intersection_hits);
  EXPECT_GE(default_gap.intersection_hits, 6);
  EXPECT_GE(default_gap.intersection_precision(), near_gap.intersection_precision());
}

// The circle's segments follow its arc (FeatureParams::arc_pieces): every piece's ends and middle
// lie within arc_sagitta_px of the fitted ellipse, and within 2 px of the true one, where the
// grouping's chords strayed by their sagitta; together they cover the arc where its candidates
// are. The segment list stays ordered by support.
TEST(FieldFeatures, TheCircleIsShortPiecesAlongItsArcNotChords) {
  const Scene scene = centre_circle_scene();
  const Image image = render_scene(scene);
  const GroundTruth truth = ground_truth(scene);
  const TruthEllipse* circle = centre_circle_of(truth);
  ASSERT_NE(circle, nullptr);
  const auto worst_middle = [](const RobustResult& r, const FieldEllipse& e, double& circle_length) {
    double worst = 0;
    circle_length = 0;
    for (const RobustSegment& s : r.segments) {
      if (s.circle != 0) continue;
      worst = std::max(worst, ellipse_distance(e, (s.start.x + s.end.x) / 2, (s.start.y + s.end.y) / 2));
      circle_length += std::hypot(s.end.x - s.start.x, s.end.y - s.start.y);
    }
    return worst;
  };
  RobustParams chords_kept;
  chords_kept.features.arc_pieces = false;
  RobustDetector with_chords(chords_kept);
  RobustResult chords;
  with_chords.detect(image.view(), chords);
  RobustDetector detector;
  RobustResult result;
  detector.detect(image.view(), result);
  ASSERT_FALSE(result.features.ellipses.empty());
  const FieldEllipse& found = result.features.ellipses.front();
  double chord_length = 0, piece_length = 0;
  const double chord_worst = worst_middle(chords, chords.features.ellipses.front(), chord_length);
  const double piece_worst = worst_middle(result, found, piece_length);
  const FeatureParams defaults;
  EXPECT_LE(piece_worst, defaults.arc_sagitta_px + 1e-9);
  EXPECT_GT(chord_worst, 2 * defaults.arc_sagitta_px) << "the chords already followed the arc";
  double perimeter = 0;
  for (int k = 0; k < 360; ++k) {
    const SubpixelPoint a = found.point_at(k * 2 * kPi / 360), b = found.point_at((k + 1) * 2 * kPi / 360);
    perimeter += std::hypot(b.x - a.x, b.y - a.y);
  }
  EXPECT_GT(piece_length, 0.8 * perimeter);
  EXPECT_GT(piece_length, chord_length);
  int pieces = 0;
  for (std::size_t i = 0; i < result.segments.size(); ++i) {
    const RobustSegment& s = result.segments[i];
    if (i > 0) {
      EXPECT_GE(result.segments[i - 1].support, s.support);
    }
    if (s.circle < 0) continue;
    ++pieces;
    for (const SubpixelPoint& p :
         {s.start, s.end, SubpixelPoint{(s.start.x + s.end.x) / 2, (s.start.y + s.end.y) / 2}}) {
      EXPECT_LT(ellipse_distance(circle->ellipse, p.x, p.y), 2.0) << p.x << "," << p.y;
    }
  }
  EXPECT_EQ(found.chords, pieces);
  EXPECT_LT(pieces, defaults.max_arc_pieces);
  // With no pieces allowed, the circle keeps its chords, marked, as with arc_pieces off.
  RobustParams capped;
  capped.features.max_arc_pieces = 0;
  RobustDetector none(capped);
  RobustResult without;
  none.detect(image.view(), without);
  ASSERT_EQ(without.segments.size(), chords.segments.size());
  for (std::size_t i = 0; i < without.segments.size(); ++i) {
    EXPECT_EQ(without.segments[i].circle, chords.segments[i].circle);
    EXPECT_EQ(without.segments[i].start.x, chords.segments[i].start.x);
  }
}

// ---- Arc pieces on hand-made candidates (the stage alone) ---------------------------------

// An ellipse's candidates every 2 px of arc over `ranges` of t (radians), those inside the image,
// with their tangent directions, and the grouping's chords over them (about 24 px each), the
// segment list by support as the grouping leaves it.
void add_arc(RobustResult& r, const FieldEllipse& e, const std::vector<std::pair<double, double>>& ranges) {
  for (const auto& [from, to] : ranges) {
    std::vector<SubpixelPoint> run;
    const auto close_chords = [&] {
      for (std::size_t k = 0; k + 1 < run.size();) {
        std::size_t j = k;
        while (j + 1 < run.size() && std::hypot(run[j + 1].x - run[k].x, run[j + 1].y - run[k].y) <= 24) ++j;
        if (j == k) break;
        RobustSegment chord = segment(run[k].x, run[k].y, run[j].x, run[j].y);
        chord.support = static_cast<int>(j - k + 1);
        chord.width = 4;
        r.segments.push_back(chord);
        k = j;
      }
      run.clear();
    };
    for (double t = from; t <= to;) {
      const SubpixelPoint p = e.point_at(t);
      if (p.x >= 0 && p.y >= 0 && p.x <= r.width - 1 && p.y <= r.height - 1) {
        LineCandidate c;
        c.at = p;
        c.width = 4;
        const double du = -e.semi_major * std::sin(t), dv = e.semi_minor * std::cos(t);
        const double gx = du * std::cos(e.angle) - dv * std::sin(e.angle),
                     gy = du * std::sin(e.angle) + dv * std::cos(e.angle);
        c.dx = gx / std::hypot(gx, gy), c.dy = gy / std::hypot(gx, gy);
        r.candidates.push_back(c);
        run.push_back(p);
      } else {
        close_chords();
      }
      t += 2 / std::hypot(e.semi_major * std::sin(t), e.semi_minor * std::cos(t));
    }
    close_chords();
  }
  std::stable_sort(r.segments.begin(), r.segments.end(),
                   [](const RobustSegment& a, const RobustSegment& b) { return a.support > b.support; });
}

FieldEllipse ellipse_at(double x, double y, double a, double b, double angle) {
  FieldEllipse e;
  e.centre = {x, y};
  e.semi_major = a, e.semi_minor = b, e.angle = angle;
  return e;
}

RobustResult run_features(RobustResult r, const FeatureParams& params = {}) {
  robust::FieldFeatureStage stage;
  stage.run(params, r);
  return r;
}

// Each piece's ends and middle within arc_sagitta_px of the ellipse (1e-6 for rounding).
void expect_on_arc(const RobustResult& r, const FieldEllipse& e, int circle, double tolerance) {
  for (const RobustSegment& s : r.segments) {
    if (s.circle != circle) continue;
    for (const SubpixelPoint& p :
         {s.start, s.end, SubpixelPoint{(s.start.x + s.end.x) / 2, (s.start.y + s.end.y) / 2}}) {
      EXPECT_LT(ellipse_distance(e, p.x, p.y), tolerance) << p.x << "," << p.y;
    }
    EXPECT_GE(std::hypot(s.end.x - s.start.x, s.end.y - s.start.y), 1.0);
  }
}

// Two runs of 120 degrees, at 72 rotations, so that the runs and the gaps cross t = 0 in every
// way: the pieces' supports add up to the ellipse's candidates, every piece lies on the arc, and
// the pieces span the runs and their extensions, not the gaps.
TEST(ArcPieces, RunsAcrossTheWrapAddUp) {
  const FeatureParams params;
  for (int rotation = 0; rotation < 72; ++rotation) {
    const double start = rotation * 2 * kPi / 72;
    RobustResult r;
    r.width = 640, r.height = 480;
    const FieldEllipse truth = ellipse_at(320, 240, 150, 90, 0.2);
    add_arc(r, truth, {{start, start + 2 * kPi / 3}, {start + kPi, start + kPi + 2 * kPi / 3}});
    const RobustResult out = run_features(r, params);
    ASSERT_EQ(out.features.ellipses.size(), 1u) << rotation;
    const FieldEllipse& e = out.features.ellipses[0];
    int support = 0;
    double length = 0;
    for (const RobustSegment& s : out.segments) {
      ASSERT_EQ(s.circle, 0) << "a chord was kept";
      support += s.support;
      length += std::hypot(s.end.x - s.start.x, s.end.y - s.start.y);
      // Its middle's t lies in a run (extended by a little more than arc_extend_px in t).
      const double t = ellipse_parameter(e, (s.start.x + s.end.x) / 2, (s.start.y + s.end.y) / 2);
      const auto in = [&](double from) { return std::remainder(t - from - kPi / 3, 2 * kPi) <= kPi / 3 + 0.1; };
      EXPECT_TRUE(in(start) || in(start + kPi)) << rotation << ": a piece in a gap at t " << t;
    }
    EXPECT_EQ(support, e.points) << rotation;
    expect_on_arc(out, e, 0, params.arc_sagitta_px + 1e-6);
    double runs = 0;
    for (const double from : {start, start + kPi}) {
      double t = from;
      for (int k = 0; k < 600; ++k, t += 2 * kPi / 3 / 600) {
        const SubpixelPoint a = e.point_at(t), b = e.point_at(t + 2 * kPi / 3 / 600);
        runs += std::hypot(b.x - a.x, b.y - a.y);
      }
    }
    // The runs' arcs, each end extended by arc_extend_px, as chords (a little shorter); the
    // candidates' last sample may fall up to 2 px short of each run's end
    // (measured: 0.8 to 4.5 px short over the 72 rotations), never longer (no piece twice).
    EXPECT_LT(length, runs + 4 * params.arc_extend_px) << rotation;
    EXPECT_GT(length, runs + 4 * params.arc_extend_px - 8.0) << rotation;
  }
}

// A circle with one gap of 20 px (under arc_gap_px) is one closed run: once round, no piece
// twice, none missing.
TEST(ArcPieces, AClosedEllipseIsGoneRoundOnce) {
  RobustResult r;
  r.width = 320, r.height = 240;
  const FieldEllipse truth = ellipse_at(160, 120, 80, 80, 0);
  add_arc(r, truth, {{0.25, 2 * kPi}});  // 0.25 rad of 80 px: 20 px
  const RobustResult out = run_features(r);
  ASSERT_EQ(out.features.ellipses.size(), 1u);
  double length = 0;
  for (const RobustSegment& s : out.segments) {
    ASSERT_EQ(s.circle, 0);
    length += std::hypot(s.end.x - s.start.x, s.end.y - s.start.y);
  }
  EXPECT_NEAR(length, 2 * kPi * 80, 0.01 * 2 * kPi * 80);
  for (int degree = 0; degree < 360; ++degree) {  // every point of the circle near a piece
    const SubpixelPoint p = truth.point_at(degree * kPi / 180);
    double nearest = 1e9;
    for (const RobustSegment& s : out.segments) {
      const double dx = s.end.x - s.start.x, dy = s.end.y - s.start.y;
      const double t = std::clamp(((p.x - s.start.x) * dx + (p.y - s.start.y) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
      nearest = std::min(nearest, std::hypot(p.x - s.start.x - t * dx, p.y - s.start.y - t * dy));
    }
    EXPECT_LT(nearest, 1.0) << degree;
  }
}

// The best ellipse takes its pieces first; one whose pieces do not fit in what is left of
// max_arc_pieces keeps its chords (marked), rather than vanishing from the segment list.
TEST(ArcPieces, AnEllipseLeftWithoutBudgetKeepsItsChords) {
  RobustResult r;
  r.width = 640, r.height = 480;
  add_arc(r, ellipse_at(300, 240, 170, 170, 0), {{0, 2 * kPi}});
  add_arc(r, ellipse_at(560, 400, 60, 40, 0), {{0, 2 * kPi}});
  const std::vector<RobustSegment> chords = r.segments;
  FeatureParams roomy;
  roomy.max_arc_pieces = 4096;
  const RobustResult all = run_features(r, roomy);
  ASSERT_EQ(all.features.ellipses.size(), 2u);
  const int first = all.features.ellipses[0].chords, second = all.features.ellipses[1].chords;
  ASSERT_GT(first, 0);
  ASSERT_GT(second, 0);
  FeatureParams tight;
  tight.max_arc_pieces = first + second - 1;
  const RobustResult out = run_features(r, tight);
  ASSERT_EQ(out.features.ellipses.size(), 2u);
  EXPECT_EQ(out.features.ellipses[0].chords, first);
  int kept = 0;
  for (const RobustSegment& s : out.segments) {
    if (s.circle != 1) continue;
    ++kept;
    const bool a_chord = std::any_of(chords.begin(), chords.end(), [&](const RobustSegment& c) {
      return c.start.x == s.start.x && c.start.y == s.start.y && c.end.x == s.end.x && c.end.y == s.end.y;
    });
    EXPECT_TRUE(a_chord) << "the second ellipse's segment is not one of its chords";
  }
  EXPECT_GT(kept, 0);
  EXPECT_EQ(out.features.ellipses[1].chords, kept);
  expect_on_arc(out, out.features.ellipses[0], 0, FeatureParams{}.arc_sagitta_px + 1e-6);
}

// An ellipse that yields no piece (here every candidate is its own run: arc_gap_px below their
// 2 px spacing) keeps its chords rather than vanishing from the segment list.
TEST(ArcPieces, AnEllipseWithoutPiecesKeepsItsChords) {
  RobustResult r;
  r.width = 320, r.height = 240;
  add_arc(r, ellipse_at(160, 120, 80, 80, 0), {{0, 2 * kPi - 0.05}});  // no two samples closer than 2 px
  const std::size_t chords = r.segments.size();
  FeatureParams no_runs;
  no_runs.arc_gap_px = 1;
  const RobustResult out = run_features(r, no_runs);
  ASSERT_EQ(out.features.ellipses.size(), 1u);
  EXPECT_EQ(out.segments.size(), chords);
  EXPECT_EQ(out.features.ellipses[0].chords, static_cast<int>(chords));
  for (const RobustSegment& s : out.segments) EXPECT_EQ(s.circle, 0);
}

// Pieces cut by the image border stay on the arc and inside the image (clipped, not clamped).
TEST(ArcPieces, PiecesCutByTheBorderStayOnTheArc) {
  for (const FieldEllipse& truth : {ellipse_at(40, 120, 80, 80, 0), ellipse_at(160, 235, 100, 40, 0)}) {
    RobustResult r;
    r.width = 320, r.height = 240;
    add_arc(r, truth, {{0, 2 * kPi}});
    const RobustResult out = run_features(r);
    ASSERT_EQ(out.features.ellipses.size(), 1u);
    expect_on_arc(out, out.features.ellipses[0], 0, FeatureParams{}.arc_sagitta_px + 1e-6);
    for (const RobustSegment& s : out.segments) {
      for (const SubpixelPoint& p : {s.start, s.end}) {
        EXPECT_TRUE(p.x >= 0 && p.y >= 0 && p.x <= r.width - 1 && p.y <= r.height - 1) << p.x << "," << p.y;
      }
    }
  }
}

// A far circle's chords parted by occluders: one chain over a short arc (too flat to fix the
// ellipse alone: its fit misses the rest of the arc) and single chords beyond chain_gap_px of each
// other. The hypothesis takes the single chords near its fit (grow_gate_fraction) and finds the
// ellipse; without them it finds none, or a small one round the tip.
TEST(FieldFeatures, APartedCircleGrowsFromItsChainByTheSingleChords) {
  RobustResult r;
  r.width = 640, r.height = 480;
  const FieldEllipse truth = ellipse_at(320, 250, 240, 110, 0.1);
  // The chain round the tip of the major axis (about 150 px of arc), single chords beyond.
  std::vector<std::pair<double, double>> runs = {{-0.7, 0.7}};
  for (double t = 1.0; t < 2 * kPi - 1.0; t += 0.42) runs.push_back({t, t + 0.1});
  add_arc(r, truth, runs);
  // The candidates off the arc by a stripe's centre noise (fixed seed), across the line.
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0, 0.7);
  for (LineCandidate& c : r.candidates) {
    const double off = noise(random);
    c.at.x += -c.dy * off, c.at.y += c.dx * off;
  }
  // No two single chords within chain_gap_px of each other or of the chain (else they would chain).
  FeatureParams no_gate, no_tries;
  no_gate.grow_gate_fraction = 0;
  no_tries.max_grow_segments = 0;
  for (const FeatureParams& without : {no_gate, no_tries}) {
    for (const FieldEllipse& e : run_features(r, without).features.ellipses)  // the tip's own ellipse, if any
      EXPECT_GT(std::abs(e.semi_major - truth.semi_major), 50) << "found without the single chords";
  }
  const RobustResult out = run_features(r);
  ASSERT_EQ(out.features.ellipses.size(), 1u);
  const FieldEllipse& e = out.features.ellipses[0];
  EXPECT_NEAR(e.centre.x, truth.centre.x, 0.5);
  EXPECT_NEAR(e.centre.y, truth.centre.y, 0.5);
  EXPECT_NEAR(e.semi_major, truth.semi_major, 0.5);
  EXPECT_NEAR(e.semi_minor, truth.semi_minor, 0.5);
  EXPECT_GE(e.coverage(), 0.5);
}

TEST(FieldFeatures, DisabledFindsNothingAndMarksNothing) {
  const Image image = render_scene(centre_circle_scene());
  RobustParams params;
  params.features.enabled = false;
  RobustDetector detector(params);
  RobustResult result;
  detector.detect(image.view(), result);
  EXPECT_TRUE(result.features.ellipses.empty());
  EXPECT_TRUE(result.features.intersections.empty());
  for (const RobustSegment& s : result.segments) EXPECT_EQ(s.circle, -1);
}

}  // namespace
}  // namespace fieldline
