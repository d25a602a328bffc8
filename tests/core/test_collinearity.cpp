#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <limits>
#include <random>
#include <stdexcept>

#include "fieldline/collinearity.hpp"
#include "fieldline/paper_detector.hpp"
#include "support/synthetic.hpp"

namespace fieldline {
namespace {

TEST(Determinant, KnownTriples) {
  EXPECT_EQ(sarrus_determinant({0, 0}, {1, 1}, {2, 2}), 0);
  // Twice the area of the right triangle with legs 2 and 2.
  EXPECT_EQ(sarrus_determinant({0, 0}, {2, 0}, {0, 2}), 4);
  // 1*5 + 3*1 + 6*2 - 3*2 - 6*5 - 1*1 = 5 + 3 + 12 - 6 - 30 - 1 = -17
  EXPECT_EQ(sarrus_determinant({1, 2}, {3, 5}, {6, 1}), -17);
  // Swapping two points flips the sign.
  EXPECT_EQ(sarrus_determinant({3, 5}, {1, 2}, {6, 1}), 17);
  // Largest image: exact in 64 bit.
  EXPECT_EQ(sarrus_determinant({0, 0}, {16383, 0}, {0, 16383}), 16383LL * 16383LL);
}

TEST(CollinearityTest, StrictlyBelowTheTolerance) {
  const CollinearityTest five(5.0);
  EXPECT_TRUE(five({0, 0}, {2, 0}, {0, 2}));   // |d| = 4
  EXPECT_FALSE(five({0, 0}, {5, 0}, {0, 1}));  // |d| = 5: not < 5
  EXPECT_TRUE(CollinearityTest(5.5)({0, 0}, {5, 0}, {0, 1}));
  EXPECT_FALSE(CollinearityTest(0.0)({0, 0}, {1, 1}, {2, 2}));  // |d| < 0 never holds
  EXPECT_TRUE(CollinearityTest(0.5)({0, 0}, {1, 1}, {2, 2}));
}

TEST(SegmentAccumulator, EachMergeCase) {
  SegmentAccumulator segments(5.0);
  // (a) the first collinear triple inserts its extremes.
  EXPECT_EQ(segments.add({0, 0}, {20, 20}), MergeCase::first_segment);
  // (b) a triple whose first point starts a segment moves that segment's end.
  EXPECT_EQ(segments.add({0, 0}, {30, 30}), MergeCase::extended);
  EXPECT_EQ(segments.segments()[0], (Segment{{0, 0}, {30, 30}, 2}));
  // (c) both extremes collinear with the stored segment: its counter grows, nothing inserted.
  EXPECT_EQ(segments.add({10, 10}, {40, 40}), MergeCase::absorbed);
  ASSERT_EQ(segments.segments().size(), 1u);
  EXPECT_EQ(segments.segments()[0], (Segment{{0, 0}, {30, 30}, 3}));
  // (d) one extreme off the line: a new segment with counter 1.
  EXPECT_EQ(segments.add({10, 10}, {40, 0}), MergeCase::inserted);
  ASSERT_EQ(segments.segments().size(), 2u);
  EXPECT_EQ(segments.segments()[1], (Segment{{10, 10}, {40, 0}, 1}));
  // (b) again, on the second segment, found by its start.
  EXPECT_EQ(segments.add({10, 10}, {50, -10}), MergeCase::extended);
  EXPECT_EQ(segments.segments()[1], (Segment{{10, 10}, {50, -10}, 2}));
  segments.clear();
  EXPECT_EQ(segments.add({1, 1}, {2, 2}), MergeCase::first_segment);
}

std::vector<Segment> reference(const std::vector<ScanPoint>& points, double tolerance = 5.0,
                               int cap = kMaxSearchPoints) {
  std::vector<Segment> segments;
  CollinearityParams params;
  params.tolerance = tolerance;
  params.max_search_points = cap;
  find_segments_reference(points, params, segments);
  return segments;
}

TEST(FindSegments, HandTracedDiagonal) {
  // Triples in loop order: (0,1,2) -> (a) insert (p0, p2); (0,1,3) -> (b) end p3, 2;
  // (0,2,3) -> (b) 3; (1,2,3): p1 starts nothing, but p1 and p3 lie on (p0, p3) -> (c) 4.
  const std::vector<ScanPoint> points = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  EXPECT_EQ(reference(points), (std::vector<Segment>{{{0, 0}, {3, 3}, 4}}));
}

TEST(FindSegments, TriplesWithARepeatedRayAreSkipped) {
  // p1 and p2 on the same ray: only (0,1,3) -> (a) and (0,2,3) -> (b) remain.
  const std::vector<ScanPoint> points = {{0, 0, 0}, {1, 1, 1}, {2, 2, 1}, {3, 3, 3}};
  EXPECT_EQ(reference(points), (std::vector<Segment>{{{0, 0}, {3, 3}, 2}}));
  // All on one ray: nothing at all.
  EXPECT_TRUE(reference({{0, 0, 7}, {1, 1, 7}, {2, 2, 7}}).empty());
}

TEST(FindSegments, CapLimitsTheSearchToTheFirstSortedPoints) {
  const std::vector<ScanPoint> points = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}};
  EXPECT_EQ(reference(points, 5.0, 3), (std::vector<Segment>{{{0, 0}, {2, 2}, 1}}));
  CollinearityStats stats;
  std::vector<Segment> segments;
  CollinearityParams params;
  params.max_search_points = 3;
  find_segments_reference(points, params, segments, &stats);
  EXPECT_EQ(stats.search_points, 3);
  EXPECT_EQ(stats.collinear_triples, 1);
}

TEST(RankSegments, HighestCounterFirstTiesInInsertionOrder) {
  std::vector<Segment> segments = {
      {{0, 0}, {1, 0}, 2}, {{0, 1}, {1, 1}, 5}, {{0, 2}, {1, 2}, 2}, {{0, 3}, {1, 3}, 5}, {{0, 4}, {1, 4}, 1}};
  rank_segments(segments);
  const std::vector<int> rows = {segments[0].start.y, segments[1].start.y, segments[2].start.y, segments[3].start.y,
                                 segments[4].start.y};
  EXPECT_EQ(rows, (std::vector<int>{1, 3, 0, 2, 4}));
}

TEST(CollinearityParams, Guards) {
  CollinearityParams params;
  params.tolerance = -1;
  EXPECT_THROW(validate(params), std::invalid_argument);
  params.tolerance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate(params), std::invalid_argument);
  params.tolerance = std::numeric_limits<double>::infinity();
  EXPECT_THROW(validate(params), std::invalid_argument);
  params.tolerance = 5;
  params.max_search_points = -1;
  EXPECT_THROW(validate(params), std::invalid_argument);
  params.max_search_points = kMaxSearchPoints + 1;
  EXPECT_THROW(validate(params), std::invalid_argument);
  EXPECT_THROW(CollinearitySearch{params}, std::invalid_argument);
  CollinearitySearch search;
  std::vector<Segment> segments;
  EXPECT_THROW(search.run({{-1, 0, 0}, {1, 1, 1}, {2, 2, 2}}, segments), std::invalid_argument);
}

// The oracle: the fast search must equal the reference exactly, segment by segment, in order.
void expect_same_as_reference(const std::vector<ScanPoint>& points, const CollinearityParams& params,
                              const std::string& label) {
  std::vector<Segment> expected;
  CollinearityStats expected_stats;
  find_segments_reference(points, params, expected, &expected_stats);
  CollinearitySearch search(params);
  std::vector<Segment> actual;
  search.run(points, actual);
  ASSERT_EQ(actual, expected) << label;
  EXPECT_EQ(search.stats().collinear_triples, expected_stats.collinear_triples) << label;
}

TEST(CollinearitySearchOracle, RandomPointSetsIncludingTiesAndDegenerateCases) {
  std::mt19937 engine(20261212);
  for (int trial = 0; trial < 1000; ++trial) {
    CollinearityParams params;
    const int kind = trial % 5;
    // A small lattice makes collinear triples, equal y (ties in the sort) and shared rays common.
    const int size = kind == 0 ? 6 : kind == 1 ? 12 : kind == 2 ? 40 : 320;
    const int count = test::uniform(engine, 0, kind == 4 ? 8 : 60);
    const int rays = test::uniform(engine, 1, 8);
    params.tolerance = static_cast<double>(test::uniform(engine, 0, 40)) / 2.0;
    params.max_search_points = trial % 7 == 0 ? test::uniform(engine, 1, 30) : kMaxSearchPoints;
    const bool distinct = kind != 3;  // kind 3: duplicate coordinates, the general (b) path
    const auto points = test::random_points(engine, count, size, kind == 2 ? 3 : size, rays, distinct);
    expect_same_as_reference(points, params, "trial " + std::to_string(trial));
  }
}

TEST(CollinearitySearchOracle, RandomImagesThroughThePipeline) {
  std::mt19937 engine(7);
  for (int trial = 0; trial < 1000; ++trial) {
    const int width = test::uniform(engine, 2, 96);
    const int height = test::uniform(engine, 2, 64);
    Image image = test::noise_image(width, height, static_cast<std::uint32_t>(engine()));
    if (trial % 3 == 0) {  // smoother images: few transitions, long runs of equal grey
      for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) image.row(y)[x] = image.row(y)[x] > 128 ? 200 : 20;
    }
    PaperParams params;
    params.detection_lines.ray_count = test::uniform(engine, 2, 48);
    params.transitions.trigger = test::uniform(engine, 0, 120);
    params.selection_grid.cell_size = test::uniform(engine, 2, 12);
    params.collinearity.tolerance = test::uniform(engine, 1, 30);
    params.collinearity.max_search_points = kMaxSearchPoints;
    PaperDetector detector(params);
    PaperResult result;
    detector.detect(image.view(), result);
    std::vector<Segment> expected;
    find_segments_reference(result.points, params.collinearity, expected);
    rank_segments(expected);
    ASSERT_EQ(result.segments, expected) << "trial " << trial;
  }
}

// Replays the reference's loop and counts the rule each collinear triple took, so that a test can
// show it exercises what it claims to.
std::array<std::int64_t, 4> merge_cases(const std::vector<ScanPoint>& points, const CollinearityParams& params) {
  std::array<std::int64_t, 4> cases{};
  SegmentAccumulator accumulator(params.tolerance);
  const CollinearityTest collinear(params.tolerance);
  const std::size_t n = std::min(points.size(), static_cast<std::size_t>(params.max_search_points));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      for (std::size_t k = j + 1; k < n; ++k) {
        const ScanPoint &a = points[i], &b = points[j], &c = points[k];
        if (a.ray == b.ray || b.ray == c.ray || a.ray == c.ray) continue;
        if (!collinear({a.x, a.y}, {b.x, b.y}, {c.x, c.y})) continue;
        ++cases[static_cast<std::size_t>(accumulator.add({a.x, a.y}, {c.x, c.y}))];
      }
  return cases;
}

// Issue 13's slowest corner, where rule (c) dominates: 640x480 uniform noise with every paper
// parameter that scales work at its cap (trigger 0, cell 2, 1024 rays, 256 search points) and the
// paper's tolerance 5. The fast search's rule (c) answers from a per-k memo over the segments
// collinear with p_i; here it must still equal the naive scan, at the cap and below it.
TEST(CollinearitySearchOracle, UniformNoiseAtTheCapsRuleCHeavy) {
  PaperParams params;
  params.transitions.trigger = 0;
  params.selection_grid.cell_size = 2;
  params.detection_lines.ray_count = 1024;
  params.collinearity.tolerance = 5;
  params.collinearity.max_search_points = kMaxSearchPoints;
  PaperDetector detector(params);
  PaperResult result;
  for (const std::uint32_t seed : {13u, 2024u}) {
    const Image image = test::noise_image(640, 480, seed);
    detector.detect(image.view(), result);
    ASSERT_GE(result.points.size(), static_cast<std::size_t>(kMaxSearchPoints));
    const auto cases = merge_cases(result.points, params.collinearity);
    // Rule (c) is the bulk of the work: over a million absorbed triples (of about two million
    // collinear ones), each of which the naive update scans the stored segments (about 28) for.
    EXPECT_GT(cases[static_cast<std::size_t>(MergeCase::absorbed)], 1000000) << "seed " << seed;
    EXPECT_GT(cases[static_cast<std::size_t>(MergeCase::inserted)], 20) << "seed " << seed;
    RecordProperty("absorbed_seed_" + std::to_string(seed),
                   std::to_string(cases[static_cast<std::size_t>(MergeCase::absorbed)]));
    for (const int cap : {kMaxSearchPoints, 192, 160, 128}) {
      for (const double tolerance : {5.0, 2.0, 12.5}) {
        CollinearityParams search_params = params.collinearity;
        search_params.max_search_points = cap;
        search_params.tolerance = tolerance;
        expect_same_as_reference(result.points, search_params,
                                 "seed " + std::to_string(seed) + ", cap " + std::to_string(cap) + ", tolerance " +
                                     std::to_string(tolerance));
      }
    }
    // And through the detector: its ranked segments equal the ranked reference.
    std::vector<Segment> expected;
    find_segments_reference(result.points, params.collinearity, expected);
    rank_segments(expected);
    ASSERT_EQ(result.segments, expected) << "seed " << seed;
  }
}

// 256 distinct points packed into small boxes: many stored segments are collinear with each p_i,
// so rule (c)'s candidate lists are long and its first match often lies deep in them.
TEST(CollinearitySearchOracle, DenseLatticesAtTheCap) {
  std::mt19937 engine(131313);
  for (int trial = 0; trial < 40; ++trial) {
    CollinearityParams params;
    params.max_search_points = kMaxSearchPoints;
    params.tolerance = static_cast<double>(test::uniform(engine, 1, 120)) / 4.0;
    const int width = test::uniform(engine, 17, 64);
    const int height = test::uniform(engine, 17, 64);
    const int rays = test::uniform(engine, 2, 64);
    const auto points = test::random_points(engine, kMaxSearchPoints, width, height, rays, true);
    expect_same_as_reference(points, params, "lattice trial " + std::to_string(trial));
  }
}

}  // namespace
}  // namespace fieldline
