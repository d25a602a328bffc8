// After warm-up, a localization frame touches no heap: observations into reused vectors, the
// tracker's update, and a global search. A replaced global operator new counts every allocation
// made while counting is on.

#include <gtest/gtest.h>

#include "fieldline/localization/observations.hpp"
#include "fieldline/localization/tracker.hpp"
#include "fieldline/truth/ground_points.hpp"

#include "support/allocation_counter.hpp"

namespace fieldline {
namespace {

std::vector<GroundObservation> observations_at(const FieldModel& field, const RobotPose& pose, std::uint64_t seed) {
  LineView view;
  view.sigma = 0.01;
  std::vector<GroundObservation> out;
  for (const LinePoint& p : visible_line_points(field, pose, view, seed)) out.push_back({p.point, 0.02});
  return out;
}

TEST(LocalizationNoAllocation, CountingWorks) {
  counting = true;
  allocations = 0;
  auto* probe = new int(3);
  counting = false;
  delete probe;
  EXPECT_EQ(allocations.load(), 1);
}

TEST(LocalizationNoAllocation, TrackingFramesAndGlobalSearchesAfterWarmUpAllocateNothing) {
  const FieldModel field = field_preset("spl");
  const FieldDistanceMap map(field);
  const PoseRefiner refiner(map);
  PoseTracker tracker(refiner);
  // A drive precomputed outside the counted region; the tracker starts from nothing, so the first
  // frames run global searches and fill the bank.
  std::vector<std::vector<GroundObservation>> frames;
  std::vector<Odometry> motions;
  RobotPose truth{-2.0, 1.0, 0.3};
  for (int i = 0; i < 60; ++i) {
    const Odometry step{0.03, 0.0, 0.01};
    truth = apply_odometry(truth, step);
    motions.push_back(step);
    frames.push_back(observations_at(field, truth, 10 + i));
  }
  tracker.reset_global(0);
  for (int i = 0; i < 20; ++i) {
    tracker.add_odometry((i + 1) / 30.0, motions[i]);
    tracker.add_observations((i + 1) / 30.0, frames[i]);
  }
  // Image segments to observations, through reused vectors.
  PinholeIntrinsics intrinsics;
  CameraMount mount;
  const PinholeCamera camera(intrinsics, mount);
  std::vector<ImageSegment> segments = {{{100, 400}, {540, 380}}, {{320, 470}, {300, 200}}};
  std::vector<GroundObservation> projected;
  observations_from_segments(segments, camera, {}, projected);

  counting = true;
  allocations = 0;
  int searches = 0;
  for (int i = 20; i < 60; ++i) {
    tracker.add_odometry((i + 1) / 30.0, motions[i]);
    const TrackerUpdate u = tracker.add_observations((i + 1) / 30.0, frames[i]);
    searches += u.global_search;
    observations_from_segments(segments, camera, {}, projected);
  }
  tracker.reset_global(3.0);  // a global search on the next frame
  tracker.add_observations(3.1, frames[59]);
  counting = false;
  EXPECT_EQ(allocations.load(), 0);
  EXPECT_FALSE(projected.empty());
  EXPECT_EQ(tracker.hypotheses().empty(), false);
  (void)searches;
}

}  // namespace
}  // namespace fieldline
