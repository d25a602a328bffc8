#pragma once
// Random scenes for evaluation suites: poses are drawn until enough painted line is in view, so
// that no scene of a suite shows only the surroundings.

#include <cstdint>

#include "fieldline/truth/renderer.hpp"

namespace fieldline {

struct SuiteScene {
  Scene scene;
  GroundTruth truth;
};

/// Draws poses from SplitMix64(seed) (at most `max_tries`) until the ground truth shows at least
/// `min_visible_line_px` of line at least 2 px wide; if none does, the pose with the most line.
/// The scene's look objects are seeded with `seed` too. Deterministic.
SuiteScene random_scene(const FieldModel& field, const PinholeCamera& camera, Look look, std::uint64_t seed,
                        double min_visible_line_px, int max_tries = 200);

/// A randomised scene: the field with the drawn line width, the drawn camera at width x height,
/// and the drawn occluders placed in front of it (robots and people within the field of view,
/// the ball, goal nets), from SplitMix64(seed). Deterministic.
Scene make_varied_scene(const FieldModel& field, const SceneVariation& variation, const PinholeCamera& camera,
                        const RobotPose& pose, std::uint64_t seed);

/// As random_scene, for a randomised scene: poses from SplitMix64(seed) until enough line shows.
SuiteScene random_varied_scene(const FieldModel& field, const SceneVariation& variation, int width, int height,
                               std::uint64_t seed, double min_visible_line_px, int max_tries = 200);

/// The seed of scene `index` of look number `look_index` in a suite with seed `suite_seed`.
std::uint64_t suite_scene_seed(std::uint64_t suite_seed, int look_index, int index);

}  // namespace fieldline
