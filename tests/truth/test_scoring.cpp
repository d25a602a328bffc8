#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "fieldline/truth/scoring.hpp"

namespace fieldline {
namespace {

// Two straight lines: a horizontal one at v = 100 (half-width 4) and a vertical one at u = 300
// (half-width 2), plus a limit along v = 20.
GroundTruth two_lines() {
  GroundTruth truth;
  truth.width = 640;
  truth.height = 480;
  TruthPiece horizontal{"horizontal", {}};
  for (int u = 50; u <= 250; u += 2) horizontal.samples.push_back({double(u), 100, 4});
  TruthPiece vertical{"vertical", {}};
  for (int v = 150; v <= 450; v += 2) vertical.samples.push_back({300, double(v), 2});
  truth.lines = {horizontal, vertical};
  TruthPiece limit{"carpet edge", {}};
  for (int u = 0; u <= 600; u += 2) limit.samples.push_back({double(u), 20, 0});
  truth.limits = {limit};
  return truth;
}

std::vector<DetectedSegment> truth_as_detection(const GroundTruth& truth, double shift_u = 0, double shift_v = 0) {
  std::vector<DetectedSegment> segments;
  for (const TruthPiece& piece : truth.lines)
    for (std::size_t i = 1; i < piece.samples.size(); ++i)
      segments.push_back({piece.samples[i - 1].u + shift_u, piece.samples[i - 1].v + shift_v,
                          piece.samples[i].u + shift_u, piece.samples[i].v + shift_v});
  return segments;
}

TEST(Scoring, GroundTruthAsDetectionIsPerfect) {
  const GroundTruth truth = two_lines();
  const Score score = score_segments(truth, truth_as_detection(truth));
  EXPECT_DOUBLE_EQ(score.precision(), 1.0);
  EXPECT_DOUBLE_EQ(score.recall(), 1.0);
  EXPECT_DOUBLE_EQ(score.f1(), 1.0);
  EXPECT_NEAR(score.endpoint_error(), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(score.truth_length, 200 + 300);
}

TEST(Scoring, OneSegmentPerLineIsUnfragmented) {
  const GroundTruth truth = two_lines();
  const Score score = score_segments(truth, {{50, 101, 250, 99}, {300, 150, 301, 450}});
  EXPECT_NEAR(score.precision(), 1.0, 1e-12);
  EXPECT_NEAR(score.recall(), 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(score.fragmentation(), 1.0);
  // Endpoints: (50,101) and (250,99) are 1 px off; (300,150) on, (301,450) 1 px off.
  EXPECT_NEAR(score.endpoint_error(), 0.75, 1e-9);
  // Half of the horizontal line: the segment covers the 2 px true edges whose midpoints (51, 53,
  // ...) lie within half-width + 3 = 7 px of it, up to 157: 54 edges, so (108 + 300) / 500.
  const Score half = score_segments(truth, {{50, 100, 150, 100}, {300, 150, 300, 450}});
  EXPECT_NEAR(half.recall(), 0.816, 1e-9);
  // Three pieces of the vertical line: fragmentation (1 + 3) / 2.
  const Score pieces =
      score_segments(truth, {{50, 100, 250, 100}, {300, 150, 300, 240}, {300, 250, 300, 340}, {300, 350, 300, 450}});
  EXPECT_DOUBLE_EQ(pieces.fragmentation(), 2.0);
}

TEST(Scoring, ShiftedTenPixelsOffIsWrong) {
  const GroundTruth truth = two_lines();
  // Off by 10 px, beyond half-width + 3 for both lines (4 + 3 and 2 + 3).
  const Score score = score_segments(truth, truth_as_detection(truth, 10, 10));
  EXPECT_LT(score.precision(), 0.05);
  EXPECT_LT(score.recall(), 0.05);
  // Within half-width + 3 still counts.
  const Score close = score_segments(truth, {{50, 106.5, 250, 106.5}});
  EXPECT_DOUBLE_EQ(close.precision(), 1.0);
}

TEST(Scoring, AnglesLimitsAndEmptyInput) {
  const GroundTruth truth = two_lines();
  const Score none = score_segments(truth, {});
  EXPECT_DOUBLE_EQ(none.recall(), 0.0);
  EXPECT_TRUE(std::isnan(none.precision()));
  EXPECT_DOUBLE_EQ(none.f1(), 0.0);
  // Along the limit: correct for precision, no recall, no line identity.
  const Score limit = score_segments(truth, {{100, 21, 500, 21}});
  EXPECT_DOUBLE_EQ(limit.precision(), 1.0);
  EXPECT_DOUBLE_EQ(limit.recall(), 0.0);
  EXPECT_TRUE(std::isnan(limit.fragmentation()));
  // A segment crossing the horizontal line at 45 degrees: a few pixels near it are correct,
  // and it covers nothing (angle over 15 degrees).
  const Score crossing = score_segments(truth, {{100, 50, 200, 150}});
  EXPECT_DOUBLE_EQ(crossing.covered_length, 0.0);
  EXPECT_LT(crossing.precision(), 0.2);
  // Thin true lines (width under 2 px) are not required.
  GroundTruth thin = truth;
  for (TruthSample& s : thin.lines[1].samples) s.half_width = 0.5;
  EXPECT_DOUBLE_EQ(score_segments(thin, {}).truth_length, 200);
  // Totals add up over images (a micro average): the first image finds its 200 px of 500, the
  // second its 300 px of 500, so the pair's recall is 500 / 1000.
  Score sum = score_segments(truth, {{50, 100, 250, 100}});
  sum += score_segments(truth, {{300, 150, 300, 450}});
  EXPECT_DOUBLE_EQ(sum.truth_length, 1000);
  EXPECT_NEAR(sum.recall(), 0.5, 1e-12);
}

Image synthetic_mask() {
  // 100x100: outside the field above row 10 (0), field (255) below, a line band (127) at
  // rows 48..52, columns 10..89: a 5 px wide, 80 px long line centred on row 50.
  Image mask(100, 100, PixelFormat::grey8, 255);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 100; ++x) mask.row(y)[x] = 0;
  for (int y = 48; y <= 52; ++y)
    for (int x = 10; x <= 89; ++x) mask.row(y)[x] = 127;
  return mask;
}

TEST(MaskScoring, SyntheticMaskWithAKnownAnswer) {
  const Image mask = synthetic_mask();
  const MaskTruth truth = mask_truth(mask.view(), 127);
  ASSERT_FALSE(truth.centre.empty());
  for (const auto& c : truth.centre) {
    EXPECT_NEAR(c.v, 50, 0.01);
    EXPECT_NEAR(c.half_width, 2.5, 0.01);
  }
  const double centre_length = static_cast<double>(truth.centre.size());
  EXPECT_NEAR(centre_length, 76, 6);  // thinning shortens the band's ends a little
  const Score full = score_against_mask(truth, {{10, 50, 89, 50}});
  EXPECT_DOUBLE_EQ(full.precision(), 1.0);
  EXPECT_DOUBLE_EQ(full.recall(), 1.0);
  // A segment to x = 49.5 covers the centre pixels up to x = 49.5 + half-width 2.5 + 3 = 55.
  const Score half = score_against_mask(truth, {{10, 50, 49.5, 50}});
  double expected = 0;
  for (const auto& c : truth.centre) expected += c.u <= 55.0;
  EXPECT_DOUBLE_EQ(half.covered_length, expected);
  EXPECT_NEAR(half.recall(), 0.55, 0.06);
  const Score off = score_against_mask(truth, {{10, 80, 89, 80}});
  EXPECT_DOUBLE_EQ(off.precision(), 0.0);
  EXPECT_DOUBLE_EQ(off.recall(), 0.0);
  // Along the field boundary (row 10 is the first field row): correct, but no recall.
  const Score boundary = score_against_mask(truth, {{20, 10, 80, 10}});
  EXPECT_DOUBLE_EQ(boundary.precision(), 1.0);
  EXPECT_DOUBLE_EQ(boundary.recall(), 0.0);
  // Perpendicular through the line: the part within 3 px of line pixels is correct.
  const Score across = score_against_mask(truth, {{50, 30, 50, 70}});
  EXPECT_NEAR(across.precision(), (5.0 + 6.0) / 40.0, 0.03);
  EXPECT_DOUBLE_EQ(across.recall(), 0.0);
  EXPECT_THROW(mask_truth(mask.view(), 99), std::invalid_argument);
}

// A ragged real-looking mask: a 9 px wide line at 30 degrees with ragged edges and grass through
// its paint (fixed seed), as on TORSO-21 image 2. The skeleton of such a mask
// zigzags; the direction of each centre sample comes from the line pixels of a width-sized disc,
// so a segment along the painted line covers it (a skeleton-step direction leaves much of it
// uncovered at the 15-degree tolerance).
TEST(MaskScoring, DirectionsComeFromTheLinePixelsNotTheSkeletonsZigzag) {
  const double angle = 30 * 3.14159265358979 / 180, du = std::cos(angle), dv = std::sin(angle);
  Image mask(240, 160, PixelFormat::grey8, 255);
  std::uint64_t state = 12345;
  const auto next_unit = [&state] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  for (int y = 0; y < 160; ++y) {
    for (int x = 0; x < 240; ++x) {
      const double along = (x - 20) * du + (y - 20) * dv, across = -(x - 20) * dv + (y - 20) * du;
      // Ragged edges (the band's edge moves by up to 3 px from pixel to pixel) and holes (8 %).
      const double edge = 4.5 + 6 * (next_unit() - 0.5);
      if (along >= 0 && along <= 200 && std::abs(across) <= edge && next_unit() >= 0.08) mask.row(y)[x] = 127;
    }
  }
  const MaskTruth truth = mask_truth(mask.view(), 127);
  ASSERT_GT(truth.centre.size(), 50u);
  // Directions: most centre samples within 15 degrees of the line's 30 (65 % here, against 36 %
  // from the skeleton's step; the rest sit on the skeleton's loops around holes and its spurs,
  // which only count where they are wide enough).
  int within = 0;
  for (const auto& c : truth.centre) within += std::abs(c.direction_u * du + c.direction_v * dv) >= std::cos(0.2618);
  EXPECT_GE(within, static_cast<int>(0.6 * static_cast<double>(truth.centre.size())))
      << within << " of " << truth.centre.size();
  // The segment along the painted line's centre covers it (recall 0.45 with skeleton-step directions).
  const Score along = score_against_mask(truth, {{20, 20, 20 + 200 * du, 20 + 200 * dv}});
  EXPECT_GE(along.recall(), 0.9) << along.recall();
  EXPECT_GE(along.precision(), 0.99);
}

// Hardening (issue 13), defect 4: coordinates near the double range are scored without a
// float-to-int overflow (caught by -fsanitize=float-cast-overflow) and without hanging.
TEST(Scoring, HugeFiniteCoordinatesDoNotOverflow) {
  const GroundTruth truth = two_lines();
  const std::vector<DetectedSegment> segments = {
      {1e308, 1e308, -1e308, 5}, {-1e308, -1e308, 1e308, 1e308}, {1e308, 100, 1e308, 100}, {50, 100, 250, 100}};
  const Score score = score_segments(truth, segments);
  EXPECT_GT(score.correct_length, 190.0);
  GroundTruth wild = truth;
  wild.lines.push_back({"wild", {{1e308, -1e308, 1e300}, {-1e308, 1e308, 1e300}}});
  wild.limits.push_back({"wild limit", {{-1e308, 5, 0}, {1e308, 5, 0}}});
  EXPECT_NO_THROW(score_segments(wild, segments));
  Image mask(60, 40, PixelFormat::grey8, 255);
  for (int x = 0; x < 60; ++x) mask.row(20)[x] = 127;
  const MaskTruth mask_truth_ = mask_truth(mask.view(), 127);
  const Score masked = score_against_mask(mask_truth_, segments);
  EXPECT_GE(masked.correct_length, 0.0);
}

// Defect 5: a segment two billion pixels long is clipped to the image (plus a margin) before it is
// sampled; its length outside counts as detected, never as correct.
TEST(Scoring, HugeSegmentsAreClippedToTheImageBeforeSampling) {
  const GroundTruth truth = two_lines();
  const auto start = std::chrono::steady_clock::now();
  const Score score = score_segments(truth, {{-1e9, 100, 1e9, 100}});
  Image mask(60, 40, PixelFormat::grey8, 255);
  for (int y = 19; y <= 21; ++y)
    for (int x = 0; x < 60; ++x) mask.row(y)[x] = 127;
  const Score masked = score_against_mask(mask_truth(mask.view(), 127), {{-1e9, 20, 1e9, 20}});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 2.0);
  EXPECT_DOUBLE_EQ(score.detected_length, 2e9);
  EXPECT_NEAR(score.correct_length, 200 + 2 * (4 + 3), 2.0);  // the true line and its tolerance band
  EXPECT_GT(score.recall(), 0.3);
  EXPECT_NEAR(masked.correct_length, 60, 2.0);  // only pixels inside the mask can be correct
  EXPECT_DOUBLE_EQ(masked.recall(), 1.0);
}

}  // namespace
}  // namespace fieldline
