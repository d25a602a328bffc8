#include "fieldline/truth/suite.hpp"

namespace fieldline {

SuiteScene random_scene(const FieldModel& field, const PinholeCamera& camera, Look look, std::uint64_t seed,
                        double min_visible_line_px, int max_tries) {
  SplitMix64 engine(seed);
  SuiteScene best{make_scene(field, camera, RobotPose{}, look, seed), {}};
  double best_length = -1;
  for (int attempt = 0; attempt < max_tries; ++attempt) {
    const RobotPose pose = random_pose(field, engine);
    Scene scene = make_scene(field, camera, pose, look, seed);
    GroundTruth truth = ground_truth(scene);
    const double length = truth.visible_line_length();
    if (length > best_length) {
      best_length = length;
      best = {std::move(scene), std::move(truth)};
    }
    if (length >= min_visible_line_px) break;
  }
  return best;
}

std::uint64_t suite_scene_seed(std::uint64_t suite_seed, int look_index, int index) {
  SplitMix64 mix(suite_seed * 0x100000001B3ULL + static_cast<std::uint64_t>(look_index) * 1000003ULL +
                 static_cast<std::uint64_t>(index));
  return mix.next();
}

}  // namespace fieldline
