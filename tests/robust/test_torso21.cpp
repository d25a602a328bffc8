// Ground truth for real images: the two TORSO-21 pictures (data/samples, MIT) with their per-pixel
// line masks, scored as `fieldline eval --mask` does. The floors are what robust mode reaches
// today, so that it cannot silently get worse. Image 1 is just short of the target (F1 0.896 of
// 0.90); image 2 cannot
// with this scorer: straight segments placed by hand along its painted lines
// (data/samples/torso21_2_hand_segments.json) score F1 0.80. Directions come from the mask's line
// pixels (before: the skeleton's zigzag, F1 0.65), but the skeleton's samples themselves leave the
// line's centre on loops around the grass holes, and the penalty mark is a cross that no straight
// segment covers.

#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "fieldline/io/image_file.hpp"
#include "fieldline/robust_detector.hpp"
#include "fieldline/truth/scoring.hpp"

namespace fieldline {
namespace {

std::string sample(const std::string& name) { return std::string(FIELDLINE_DATA_DIR) + "/samples/" + name; }

MaskTruth truth_of(int index) {
  Image mask;
  to_grey(io::read_image(sample("torso21_" + std::to_string(index) + "_mask.png")).view(), mask);
  return mask_truth(mask.view(), 127);
}

Score score_sample(int index) {
  const Image image = io::read_image(sample("torso21_" + std::to_string(index) + ".png"));
  RobustDetector detector;
  RobustResult result;
  detector.detect(image.view(), result);
  std::vector<DetectedSegment> segments;
  for (const RobustSegment& s : result.segments) segments.push_back({s.start.x, s.start.y, s.end.x, s.end.y});
  return score_against_mask(truth_of(index), segments);
}

TEST(Torso21, IndoorImageWithCentreCircle) {
  // F1 0.920 today (precision 0.989, recall 0.860; 0.896 before the candidates took their
  // directions from their neighbours, stripes.neighbour_directions).
  const Score score = score_sample(1);
  EXPECT_GE(score.precision(), 0.95);
  EXPECT_GE(score.recall(), 0.85);
  EXPECT_GE(score.f1(), 0.91);
}

TEST(Torso21, SunPatchesAreNotLinesAndTheShadedLinesAreFound) {
  // F1 0.775 today (precision 0.899, recall 0.682; 0.780 before the neighbour directions): the main line from the goal
  // area to the bottom edge, through shade and sun, and the goal area's lines; the sun patches' edges are not lines.
  const Score score = score_sample(2);
  EXPECT_GE(score.precision(), 0.85);
  EXPECT_GE(score.recall(), 0.65);
  EXPECT_GE(score.f1(), 0.75);
}

TEST(Torso21, SegmentsEndInsideTheImage) {
  // grouping.extend_px carried 3 of image 1's 14 segments past its 800 px border before the
  // segments were clipped to the image.
  for (int index : {1, 2}) {
    const Image image = io::read_image(sample("torso21_" + std::to_string(index) + ".png"));
    RobustDetector detector;
    RobustResult result;
    detector.detect(image.view(), result);
    ASSERT_FALSE(result.segments.empty());
    for (const RobustSegment& s : result.segments) {
      for (const SubpixelPoint& p : {s.start, s.end}) {
        EXPECT_TRUE(p.x >= 0 && p.x <= image.width() - 1 && p.y >= 0 && p.y <= image.height() - 1)
            << "image " << index << ": " << p.x << "," << p.y;
      }
    }
  }
}

TEST(Torso21, StraightSegmentsByHandBoundWhatImage2CanScore) {
  std::ifstream file(sample("torso21_2_hand_segments.json"));
  ASSERT_TRUE(file) << "torso21_2_hand_segments.json";
  const nlohmann::json json = nlohmann::json::parse(file);
  std::vector<DetectedSegment> segments;
  for (const auto& s : json.at("segments")) {
    segments.push_back({s.at("start")[0], s.at("start")[1], s.at("end")[0], s.at("end")[1]});
  }
  ASSERT_EQ(segments.size(), 6u);
  const Score score = score_against_mask(truth_of(2), segments);
  EXPECT_NEAR(score.f1(), 0.804, 0.005);
  EXPECT_NEAR(score.recall(), 0.706, 0.005);
  // Robust mode reaches most of that bound.
  EXPECT_GE(score_sample(2).f1(), 0.9 * score.f1());
}

}  // namespace
}  // namespace fieldline
