// Ground truth for real images: the two TORSO-21 pictures (data/samples, MIT) with their per-pixel
// line masks, scored as `fieldline eval --mask` does. The floors are what robust mode reaches
// today, so that it cannot silently get worse; they are below the project's target (F1 0.85 on
// each), which the README and the issue notes say.

#include <gtest/gtest.h>

#include "fieldline/io/image_file.hpp"
#include "fieldline/robust_detector.hpp"
#include "fieldline/truth/scoring.hpp"

namespace fieldline {
namespace {

Score score_sample(int index) {
  const std::string base = std::string(FIELDLINE_DATA_DIR) + "/samples/torso21_" + std::to_string(index);
  const Image image = io::read_image(base + ".png");
  Image mask;
  to_grey(io::read_image(base + "_mask.png").view(), mask);
  RobustDetector detector;
  RobustResult result;
  detector.detect(image.view(), result);
  std::vector<DetectedSegment> segments;
  for (const RobustSegment& s : result.segments) segments.push_back({s.start.x, s.start.y, s.end.x, s.end.y});
  return score_against_mask(mask_truth(mask.view(), 127), segments);
}

TEST(Torso21, IndoorImageWithCentreCircle) {
  const Score score = score_sample(1);
  EXPECT_GE(score.precision(), 0.90);
  EXPECT_GE(score.recall(), 0.55);
  EXPECT_GE(score.f1(), 0.70);
}

TEST(Torso21, SunPatchesAreNotLinesAndSomeShadedLinesAreFound) {
  // The lines in the shade are faint and covered by grass blades: robust mode finds a quarter of
  // them (F1 ~0.38), and what it reports is not the sun patches' edges.
  const Score score = score_sample(2);
  EXPECT_GE(score.precision(), 0.90);
  EXPECT_GE(score.recall(), 0.20);
  EXPECT_GE(score.f1(), 0.33);
}

}  // namespace
}  // namespace fieldline
