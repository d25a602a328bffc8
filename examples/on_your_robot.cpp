// On your robot: the configuration you tuned, your camera's calibration, one detector and one
// tracker for the whole game, then frame after frame: lines, ground points, pose.
//
//   on_your_robot TUNED.yaml CAMERA.yaml FRAME...
//
// TUNED.yaml is what `fieldline config` printed (edited); CAMERA.yaml a fieldline, OpenCV or ROS
// camera file with the camera's mount. Frames come from image files here; on a robot they are the
// camera driver's buffers (fieldline::ImageView over them, no copy).
#include <cstdio>
#include <exception>
#include <vector>

#include <fieldline/config/camera_files.hpp>
#include <fieldline/config/detector_config.hpp>
#include <fieldline/geometry/field_model.hpp>
#include <fieldline/io/image_file.hpp>
#include <fieldline/localization/distance_map.hpp>
#include <fieldline/localization/observations.hpp>
#include <fieldline/localization/pose_refinement.hpp>
#include <fieldline/localization/tracker.hpp>
#include <fieldline/robust_detector.hpp>

int main(int argc, char** argv) try {
  if (argc < 4) {
    std::fprintf(stderr, "usage: on_your_robot TUNED.yaml CAMERA.yaml FRAME...\n");
    return 2;
  }
  // Once, at start-up: everything is validated here (one-line fieldline::config::ConfigError).
  fieldline::config::DetectorConfig tuned;
  fieldline::config::apply_config_file(argv[1], tuned);
  const fieldline::PinholeCamera camera = fieldline::config::load_pinhole_camera(argv[2]);
  fieldline::RobustParams params = tuned.robust;
  params.stripes.max_width_by_row = fieldline::expected_stripe_widths(camera, 0.125);  // 12.5 cm lines
  fieldline::RobustDetector detector(params);
  const fieldline::FieldModel field = fieldline::field_preset("msl");
  const fieldline::FieldDistanceMap map(field);  // about 0.1 s and 14 MB for an MSL field
  const fieldline::PoseRefiner refiner(map);
  fieldline::TrackerParams tracking;
  // The field is symmetric: a robot that starts in its own half says so, or both mirror images stay.
  tracking.global.side = fieldline::FieldSide::own_half;
  fieldline::PoseTracker tracker(refiner, tracking);
  tracker.reset_global(0.0);  // or tracker.reset(pose, covariance, time) where the robot is put down

  // Reused every frame: after the first, a frame allocates nothing.
  fieldline::RobustResult lines;
  std::vector<fieldline::ImageSegment> segments;
  std::vector<fieldline::GroundObservation> observations;
  for (int i = 3; i < argc; ++i) {
    const double time = (i - 3) / 30.0;  // seconds: the frame's timestamp
    const fieldline::Image frame = fieldline::io::read_image(argv[i]);
    detector.detect(frame.view(), lines);
    fieldline::image_segments(lines.segments, segments);
    fieldline::observations_from_segments(segments, camera, {}, observations);
    // With odometry, before each frame: tracker.add_odometry(time, motion_since_the_last_call);
    const fieldline::TrackerUpdate update = tracker.add_observations(time, observations);
    std::printf("%s: %zu segments, %s, x %.3f m, y %.3f m, theta %.3f rad\n", argv[i], lines.segments.size(),
                fieldline::tracker_status_name(update.status), update.pose.x, update.pose.y, update.pose.theta);
  }
  return 0;
} catch (const std::exception& error) {
  std::fprintf(stderr, "on_your_robot: %s\n", error.what());
  return 2;
}
