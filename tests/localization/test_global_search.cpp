#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "fieldline/localization/global_search.hpp"
#include "ground_points.hpp"

namespace fieldline {
namespace {

using test::heading_error_deg;
using test::position_error;
using test::visible_points;

bool right_up_to_mirror(const RobotPose& estimate, const RobotPose& truth) {
  const RobotPose m = mirrored(truth);
  return (position_error(estimate, truth) < 0.2 && heading_error_deg(estimate, truth) < 5) ||
         (position_error(estimate, m) < 0.2 && heading_error_deg(estimate, m) < 5);
}

// Two non-parallel lines in view: the observations' directions span the plane.
bool two_non_parallel_lines(const FieldModel& field, const RobotPose& pose, const test::ViewParams& view) {
  int along_x = 0, along_y = 0;
  for (const FieldLine& line : field.lines) {
    int seen = 0;
    std::vector<GroundObservation> one;
    FieldModel single;
    single.lines.push_back(line);
    seen = static_cast<int>(visible_points(single, pose, view).size());
    if (seen < 8) continue;
    (std::abs(line.end.x - line.start.x) > std::abs(line.end.y - line.start.y) ? along_x : along_y) += 1;
  }
  return along_x > 0 && along_y > 0;
}

TEST(GlobalSearch, FindsThePoseAndItsMirrorWithEqualWeights) {
  const FieldModel field = field_preset("msl");
  const FieldDistanceMap& map = test::preset_map("msl");
  const PoseRefiner refiner(map);
  GlobalLocalizer global(refiner);
  const RobotPose truth{-7.0, 3.0, 2.4};  // looking at the own penalty area's corner
  const auto observations = visible_points(field, truth);
  std::vector<PoseHypothesis> hypotheses;
  global.search(observations, hypotheses);
  ASSERT_GE(hypotheses.size(), 2u);
  const RobotPose& first = hypotheses[0].estimate.pose;
  const RobotPose& second = hypotheses[1].estimate.pose;
  EXPECT_TRUE(right_up_to_mirror(first, truth));
  EXPECT_LT(position_error(mirrored(first), second), 0.01);  // the pair is the mirror image
  EXPECT_NEAR(hypotheses[0].weight, hypotheses[1].weight, 0.05);
}

TEST(GlobalSearch, ASidePriorDecidesTheMirror) {
  const FieldModel field = field_preset("msl");
  const FieldDistanceMap& map = test::preset_map("msl");
  const PoseRefiner refiner(map);
  GlobalSearchParams params;
  params.side = FieldSide::own_half;
  GlobalLocalizer global(refiner, params);
  const RobotPose truth{-7.0, 3.0, 2.4};
  std::vector<PoseHypothesis> hypotheses;
  global.search(visible_points(field, truth), hypotheses);
  ASSERT_FALSE(hypotheses.empty());
  EXPECT_LT(position_error(hypotheses[0].estimate.pose, truth), 0.02);
  for (const PoseHypothesis& h : hypotheses) EXPECT_LE(h.estimate.pose.x, 0.0);
}

// With two non-parallel lines in view, the best hypothesis is right (up to the mirror image) or
// the view is ambiguous: the found pose explains the observations at least as well as the true
// pose does (an L-shaped corner fits every corner of the same shape). And the true pose is in the
// hypothesis list on nearly every frame.
TEST(GlobalSearch, RightOrAmbiguousOnAtLeast95PercentOfFramesWithTwoNonParallelLines) {
  for (const char* preset : {"msl", "spl"}) {
    const FieldModel field = field_preset(preset);
    const FieldDistanceMap& map = test::preset_map(preset);
    const PoseRefiner refiner(map);
    GlobalLocalizer global(refiner);
    SplitMix64 rng(21);
    test::ViewParams view;
    view.sigma = 0.02;
    view.max_range = preset == std::string("msl") ? 6.0 : 4.0;
    int frames = 0, right = 0, right_or_ambiguous = 0, listed = 0;
    std::vector<PoseHypothesis> hypotheses;
    while (frames < 100) {
      const RobotPose truth = random_pose(field, rng);
      if (!two_non_parallel_lines(field, truth, view)) continue;
      const auto observations = visible_points(field, truth, view, 1000 + frames);
      global.search(observations, hypotheses);
      ++frames;
      ASSERT_FALSE(hypotheses.empty());
      bool in_list = false;
      for (const PoseHypothesis& h : hypotheses) in_list = in_list || right_up_to_mirror(h.estimate.pose, truth);
      listed += in_list;
      if (right_up_to_mirror(hypotheses[0].estimate.pose, truth)) {
        ++right;
        ++right_or_ambiguous;
      } else {
        const double truth_quality = refiner.refine(observations, truth).quality;
        if (hypotheses[0].estimate.quality >= truth_quality - 0.005) ++right_or_ambiguous;
      }
    }
    // The figures the README quotes: this test prints them.
    std::printf(
        "global search, %s: right %d %%, right or ambiguous %d %%, truth among the hypotheses %d %% of %d frames\n",
        preset, right, right_or_ambiguous, listed, frames);
    EXPECT_GE(right_or_ambiguous, 95) << preset;
    EXPECT_GE(listed, 90) << preset;
    EXPECT_GE(right, 80) << preset;
  }
}

TEST(GlobalSearch, TooFewObservationsGiveNoHypotheses) {
  const FieldDistanceMap& map = test::preset_map("spl");
  const PoseRefiner refiner(map);
  GlobalLocalizer global(refiner);
  std::vector<PoseHypothesis> hypotheses(3);
  global.search({{{1, 0}, 0.02}}, hypotheses);
  EXPECT_TRUE(hypotheses.empty());
}

TEST(GlobalSearch, RejectsOutOfRangeParams) {
  GlobalSearchParams p;
  p.position_step = 0.01;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = {};
  p.heading_step_deg = 0;
  EXPECT_THROW(validate(p), std::invalid_argument);
  p = {};
  p.max_search_observations = 1000;
  EXPECT_THROW(validate(p), std::invalid_argument);
}

}  // namespace
}  // namespace fieldline
