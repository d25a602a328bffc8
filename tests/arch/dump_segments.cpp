// Paper-mode and robust-mode segments of fixed inputs, and localization on fixed ground points, as text, one line per
// segment, so that two builds (x86-64 and arm64, scripts/compare_arch.sh) can be compared line by line.
//
//   fieldline_dump_segments [IMAGE...]
//
// Besides the images named (read with fieldline::io, when this build has it), every run dumps a
// fixed set of rendered scenes: one per look, at 320x200, from the standard suite's camera.
// Each input first gets an "image" line with its size and an FNV-1a hash of its pixels, so that a
// difference in the renderer is told apart from a difference in the detectors.
// Integers are printed as they are; floating-point values with 17 significant digits (exact for
// a double), so that the comparison decides the tolerance, not the printing.

#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>

#include "fieldline/localization/tracker.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"
#include "fieldline/truth/ground_points.hpp"
#include "fieldline/truth/suite.hpp"
#if defined(FIELDLINE_DUMP_WITH_IO)
#include "fieldline/io/image_file.hpp"
#endif

namespace {

std::uint64_t pixel_hash(const fieldline::ImageView& image) {
  std::uint64_t hash = 14695981039346656037ull;
  const int row_bytes = image.width * fieldline::bytes_per_pixel(image.format);
  for (int y = 0; y < image.height; ++y) {
    const std::uint8_t* row = image.row(y);
    for (int i = 0; i < row_bytes; ++i) hash = (hash ^ row[i]) * 1099511628211ull;
  }
  return hash;
}

void dump(const std::string& name, const fieldline::ImageView& image) {
  std::printf("image %s %dx%d %016llx\n", name.c_str(), image.width, image.height,
              static_cast<unsigned long long>(pixel_hash(image)));
  fieldline::PaperDetector paper;
  fieldline::PaperResult paper_result;
  paper.detect(image, paper_result);
  int index = 0;
  for (const fieldline::Segment& s : paper_result.segments)
    std::printf("paper %s %d %d %d %d %d %d\n", name.c_str(), index++, s.start.x, s.start.y, s.end.x, s.end.y, s.count);
  fieldline::RobustDetector robust;
  fieldline::RobustResult robust_result;
  robust.detect(image, robust_result);
  index = 0;
  for (const fieldline::RobustSegment& s : robust_result.segments)
    std::printf("robust %s %d %d %.17g %.17g %.17g %.17g %.17g %.17g\n", name.c_str(), index++, s.support, s.start.x,
                s.start.y, s.end.x, s.end.y, s.width, s.confidence);
}

// Localization on ground points of fixed poses: the global search's best pose and a 30-frame
// track. Floating point throughout, so compared within the tolerance.
void dump_localization() {
  for (const char* preset : {"spl", "msl"}) {
    const fieldline::FieldModel field = fieldline::field_preset(preset);
    const fieldline::FieldDistanceMap map(field);
    const fieldline::PoseRefiner refiner(map);
    fieldline::GlobalLocalizer global(refiner);
    fieldline::SplitMix64 rng(7);
    for (int i = 0; i < 3; ++i) {
      fieldline::RobotPose truth = fieldline::random_pose(field, rng);
      fieldline::LineView view;
      view.half_fov = 3.14159265358979323846;
      view.sigma = 0.01;
      auto to_observations = [](const std::vector<fieldline::LinePoint>& points) {
        std::vector<fieldline::GroundObservation> out;
        for (const fieldline::LinePoint& p : points) out.push_back({p.point, 0.02});
        return out;
      };
      std::vector<fieldline::PoseHypothesis> hypotheses;
      global.search(to_observations(fieldline::visible_line_points(field, truth, view, 10 + i)), hypotheses);
      if (!hypotheses.empty()) {
        const fieldline::RobotPose& p = hypotheses.front().estimate.pose;
        std::printf("localization global_%s_%d %.17g %.17g %.17g %.17g\n", preset, i, p.x, p.y, p.theta,
                    hypotheses.front().estimate.quality);
      }
      fieldline::PoseTracker tracker(refiner);
      fieldline::PoseCovariance start{};
      start[0][0] = start[1][1] = 0.01;
      start[2][2] = 0.001;
      tracker.reset(truth, start, 0);
      const fieldline::Odometry step{0.03, 0.005, 0.01};
      for (int frame = 1; frame <= 30; ++frame) {
        truth = fieldline::apply_odometry(truth, step);
        tracker.add_odometry(frame / 30.0, step);
        tracker.add_observations(frame / 30.0,
                                 to_observations(fieldline::visible_line_points(field, truth, view, 100 + frame)));
      }
      const fieldline::TrackedHypothesis h = tracker.current();
      std::printf("localization track_%s_%d %.17g %.17g %.17g %.17g %.17g\n", preset, i, h.pose.x, h.pose.y,
                  h.pose.theta, h.covariance[0][0], h.covariance[1][1]);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  try {
#if defined(FIELDLINE_DUMP_WITH_IO)
    for (int i = 1; i < argc; ++i) {
      const std::string path = argv[i];
      dump(path.substr(path.find_last_of('/') + 1), fieldline::io::read_image(path).view());
    }
#else
    if (argc > 1) {
      std::fprintf(stderr, "fieldline_dump_segments: built without fieldline::io, cannot read %s\n", argv[1]);
      return 2;
    }
#endif
    // The camera and seeds of tests/robust's rendered-scene test.
    fieldline::PinholeIntrinsics k;
    k.fx = k.fy = 320;
    k.k1 = -0.05;
    k.k2 = 0.01;
    fieldline::CameraMount mount;
    mount.height = 0.75;
    mount.pitch = 0.349;
    const fieldline::PinholeCamera camera = fieldline::PinholeCamera(k, mount).resized(320, 200);
    const fieldline::FieldModel field = fieldline::field_preset("msl");
    for (fieldline::Look look : fieldline::all_looks()) {
      for (int i = 0; i < 2; ++i) {
        const fieldline::SuiteScene scene = fieldline::random_scene(
            field, camera, look, fieldline::suite_scene_seed(2026, static_cast<int>(look), i), 100);
        dump(std::string("rendered_") + fieldline::look_name(look) + "_" + std::to_string(i),
             fieldline::render_scene(scene.scene).view());
      }
    }
    dump_localization();
  } catch (const std::exception& error) {
    std::fprintf(stderr, "fieldline_dump_segments: %s\n", error.what());
    return 3;
  }
  return 0;
}
