// Localization's cost: one tracking update against the number of line points, the single-frame
// refinement, a global search from nothing, and building a field's distance map. Observations are
// ground points of the field's lines as a robot sees them (1 cm noise), so the figures do not
// include the detector (bench_stages has it).
//
//   build/bench/fieldline_bench_localization --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "fieldline/localization/tracker.hpp"
#include "fieldline/truth/ground_points.hpp"
#include "fieldline/truth/scene.hpp"

namespace fieldline {
namespace {

// `count` observations of the lines around `pose` (all around the robot, as an omnidirectional
// camera sees them), thinned or repeated to exactly that many.
std::vector<GroundObservation> observations(const FieldModel& field, const RobotPose& pose, std::size_t count,
                                            std::uint64_t seed) {
  LineView view;
  view.half_fov = 3.14159265358979323846;
  view.max_range = 8.0;
  view.spacing = 0.02;
  view.sigma = 0.01;
  const std::vector<LinePoint> points = visible_line_points(field, pose, view, seed);
  std::vector<GroundObservation> out;
  for (std::size_t k = 0; k < count && !points.empty(); ++k) {
    const LinePoint& p = points[(k * points.size()) / count % points.size()];
    out.push_back({p.point, 0.01 + 0.01 * std::hypot(p.point.x, p.point.y)});
  }
  return out;
}

const FieldModel& field(const char* preset) {
  static const FieldModel msl = field_preset("msl"), spl = field_preset("spl");
  return preset[0] == 'm' ? msl : spl;
}

const FieldDistanceMap& map(const char* preset) {
  static const FieldDistanceMap msl(field("msl")), spl(field("spl"));
  return preset[0] == 'm' ? msl : spl;
}

// One frame of tracking: odometry in, observations in, one hypothesis (the usual case in a game).
void BM_TrackingUpdate(benchmark::State& state) {
  const auto count = static_cast<std::size_t>(state.range(0));
  const PoseRefiner refiner(map("msl"));
  PoseTracker tracker(refiner);
  const Odometry step{0.04, 0.0, 0.01};
  std::vector<std::vector<GroundObservation>> frames;
  std::vector<RobotPose> truth;
  RobotPose pose{-4.0, -2.0, 0.4};
  for (int i = 0; i < 64; ++i) {
    pose = apply_odometry(pose, step);
    truth.push_back(pose);
    frames.push_back(observations(field("msl"), pose, count, 100 + i));
  }
  PoseCovariance start{};
  start[0][0] = start[1][1] = 0.01;
  start[2][2] = 0.001;
  tracker.reset(apply_odometry(truth.front(), {-0.04, 0, -0.01}), start, 0);
  double time = 0;
  std::size_t frame = 0;
  for (auto _ : state) {
    time += 1.0 / 30;
    tracker.add_odometry(time, step);
    const TrackerUpdate u = tracker.add_observations(time, frames[frame]);
    benchmark::DoNotOptimize(u.pose.x);
    if (++frame == frames.size()) {
      state.PauseTiming();
      frame = 0;
      tracker.reset(apply_odometry(truth.front(), {-0.04, 0, -0.01}), start, time);
      state.ResumeTiming();
    }
  }
  state.counters["points"] = double(count);
}
BENCHMARK(BM_TrackingUpdate)->Arg(50)->Arg(100)->Arg(300)->Arg(400)->Unit(benchmark::kMicrosecond);

// The refinement alone from 10 cm and 3 degrees off.
void BM_Refine(benchmark::State& state) {
  const auto count = static_cast<std::size_t>(state.range(0));
  const PoseRefiner refiner(map("msl"));
  const RobotPose truth{3.0, 1.0, 2.0};
  const auto obs = observations(field("msl"), truth, count, 7);
  for (auto _ : state) {
    const PoseEstimate e = refiner.refine(obs, {truth.x + 0.1, truth.y - 0.05, truth.theta + 0.05});
    benchmark::DoNotOptimize(e.pose.x);
  }
}
BENCHMARK(BM_Refine)->Arg(100)->Arg(300)->Unit(benchmark::kMicrosecond);

// Global localization from nothing, over random poses of the field.
void BM_GlobalSearch(benchmark::State& state, const char* preset) {
  const PoseRefiner refiner(map(preset));
  GlobalLocalizer global(refiner);
  SplitMix64 rng(3);
  std::vector<std::vector<GroundObservation>> frames;
  while (frames.size() < 32) {
    const auto obs = observations(field(preset), random_pose(field(preset), rng), 300, frames.size());
    if (obs.size() == 300) frames.push_back(obs);
  }
  std::vector<PoseHypothesis> hypotheses;
  std::size_t frame = 0;
  for (auto _ : state) {
    global.search(frames[frame], hypotheses);
    benchmark::DoNotOptimize(hypotheses.data());
    frame = (frame + 1) % frames.size();
  }
  state.counters["grid_poses"] = double(global.grid_poses());
}
BENCHMARK_CAPTURE(BM_GlobalSearch, msl, "msl")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_GlobalSearch, spl, "spl")->Unit(benchmark::kMillisecond);

void BM_DistanceMapBuild(benchmark::State& state, const char* preset) {
  for (auto _ : state) {
    const FieldDistanceMap built(field(preset));
    benchmark::DoNotOptimize(built.columns());
  }
  state.counters["MB"] = double(FieldDistanceMap(field(preset)).memory_bytes()) / 1e6;
}
BENCHMARK_CAPTURE(BM_DistanceMapBuild, msl, "msl")->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(BM_DistanceMapBuild, spl, "spl")->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace fieldline

BENCHMARK_MAIN();
