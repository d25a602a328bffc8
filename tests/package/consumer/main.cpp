// Uses an installed fieldline through its installed headers only: robust mode (and the paper
// mode) on a synthetic field image, and, when those components are linked, a PNG round trip
// (io) and the field's distance map (localization). Built by CMake (tests/package/consumer) and
// by hand with pkg-config (tests/package/check_install.sh). Exits non-zero when a check fails.
#include <fieldline/paper_detector.hpp>
#include <fieldline/robust_detector.hpp>
#include <fieldline/version.hpp>
#ifdef FIELDLINE_CONSUMER_IO
#include <fieldline/io/image_file.hpp>
#endif
#ifdef FIELDLINE_CONSUMER_CONFIG
#include <fieldline/config/camera_files.hpp>
#include <fieldline/config/detector_config.hpp>
#include <fieldline/geometry/camera.hpp>
#include <string>
#endif
#ifdef FIELDLINE_CONSUMER_LOCALIZATION
#include <fieldline/geometry/field_model.hpp>
#include <fieldline/localization/distance_map.hpp>
#endif

#include <cmath>
#include <cstdio>

namespace {

int failures = 0;

void check(bool ok, const char* what) {
  std::printf("%s: %s\n", ok ? "ok" : "FAILED", what);
  if (!ok) ++failures;
}

// A green carpet with two white lines 5 px wide: one across at y = 150, one down at x = 160.
fieldline::Image field_image() {
  fieldline::Image image(320, 240, fieldline::PixelFormat::rgb8);
  for (int y = 0; y < image.height(); ++y) {
    std::uint8_t* row = image.row(y);
    for (int x = 0; x < image.width(); ++x) {
      const bool line = (y >= 148 && y <= 152 && x >= 20 && x < 300) || (x >= 158 && x <= 162 && y >= 40);
      row[3 * x + 0] = line ? 235 : 40;
      row[3 * x + 1] = line ? 235 : 140;
      row[3 * x + 2] = line ? 235 : 50;
    }
  }
  return image;
}

// Whether robust mode finds both drawn lines: a long segment along each.
bool finds_both_lines(const fieldline::RobustResult& result) {
  bool across = false, down = false;
  for (const fieldline::RobustSegment& s : result.segments) {
    const double dx = s.end.x - s.start.x, dy = s.end.y - s.start.y;
    const double length = std::hypot(dx, dy);
    if (length > 150 && std::abs(dy) < 0.05 * length && std::abs(s.start.y - 150) < 2) across = true;
    if (length > 100 && std::abs(dx) < 0.05 * length && std::abs(s.start.x - 160) < 2) down = true;
  }
  return across && down;
}

}  // namespace

int main() {
  const fieldline::Image image = field_image();
  fieldline::RobustDetector robust;
  fieldline::RobustResult found;
  robust.detect(image.view(), found);
  std::printf("fieldline %s: robust mode, %zu segments\n", fieldline::kVersion, found.segments.size());
  check(finds_both_lines(found), "core: robust mode finds both lines of the synthetic field");

  fieldline::Image grey(320, 200, fieldline::PixelFormat::grey8, 40);
  for (int y = 40; y < 160; ++y)
    for (int x = 60; x < 260; ++x) grey.row(y)[x] = 200;
  fieldline::PaperDetector paper;
  fieldline::PaperResult paper_found;
  paper.detect(grey.view(), paper_found);
  check(!paper_found.segments.empty(), "core: paper mode finds the rectangle's edges");

#ifdef FIELDLINE_CONSUMER_IO
  const auto png = fieldline::io::encode_png(image.view());
  const fieldline::Image decoded = fieldline::io::decode_image(png.data(), png.size());
  fieldline::RobustResult decoded_found;
  robust.detect(decoded.view(), decoded_found);
  check(finds_both_lines(decoded_found) && decoded_found.segments.size() == found.segments.size(),
        "io: the same lines after a PNG round trip");
#endif

#ifdef FIELDLINE_CONSUMER_LOCALIZATION
  const fieldline::FieldDistanceMap map(fieldline::field_preset("msl"), fieldline::DistanceMapParams{0.1, 1.0});
  check(map.distance(0.0, 3.0) < 0.05 && map.distance(1.0, 3.0) > 0.5,
        "localization: the distance map is zero on the halfway line, not beside it");
#endif

#ifdef FIELDLINE_CONSUMER_CONFIG
  // A team's tuned YAML and their OpenCV calibration (with the mount added), then robust mode with
  // the tuned parameters and the camera's expected line widths.
  const std::string data = FIELDLINE_CONSUMER_DATA_DIR;
  fieldline::config::DetectorConfig tuned;
  fieldline::config::apply_config_file(data + "/configs/robust_tuned_example.yaml", tuned);
  check(tuned.robust.grouping.min_support == 5 && tuned.robust.stripes.noise_factor == 3.0,
        "config: the tuned YAML's values are read");
  const fieldline::PinholeCamera camera =
      fieldline::config::load_pinhole_camera(data + "/cameras/msl_front_opencv.yaml");
  check(camera.intrinsics().fx == 320.0 && camera.intrinsics().k1 == -0.05 && camera.mount().height == 0.75,
        "config: the OpenCV calibration file's intrinsics and mount are read");
  fieldline::RobustParams tuned_params = tuned.robust;
  tuned_params.stripes.max_width_by_row = fieldline::expected_stripe_widths(camera, 0.125);
  fieldline::RobustDetector tuned_robust(tuned_params);
  fieldline::Image wide(camera.intrinsics().width, camera.intrinsics().height, fieldline::PixelFormat::rgb8);
  for (int y = 0; y < wide.height(); ++y) {
    for (int x = 0; x < wide.width(); ++x) {
      const bool line = y >= 298 && y <= 305 && x >= 40 && x < 600;
      std::uint8_t* pixel = wide.row(y) + 3 * x;
      pixel[0] = line ? 235 : 40;
      pixel[1] = line ? 235 : 140;
      pixel[2] = line ? 235 : 50;
    }
  }
  fieldline::RobustResult tuned_found;
  tuned_robust.detect(wide.view(), tuned_found);
  bool long_line = false;
  for (const fieldline::RobustSegment& s : tuned_found.segments)
    long_line = long_line || std::hypot(s.end.x - s.start.x, s.end.y - s.start.y) > 400;
  check(long_line, "config: robust mode with the tuned YAML and the camera's widths finds the line");
#endif
  return failures == 0 ? 0 : 1;
}
