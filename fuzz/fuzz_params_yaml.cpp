// Params YAML -> apply_yaml_config -> both detectors on a small fixed image.
#include <cstdint>
#include <string>

#include "fieldline/config/detector_config.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldline;
  config::DetectorConfig config;
  try {
    config::apply_yaml_config(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml", config);
  } catch (const config::ConfigError& error) {
    // Exit 2 in the command; its message must be one line.
    fuzz::expect_one_line_message("apply_yaml_config", error.what());
    return 0;
  } catch (const std::exception& error) {
    fuzz::unexpected("apply_yaml_config", error);
  }
  static const Image frame = [] {
    Image image(80, 50, PixelFormat::rgb8, 60);
    for (int y = 0; y < 50; ++y)
      for (int x = 30; x < 33; ++x) std::fill(image.row(y) + 3 * x, image.row(y) + 3 * x + 3, 230);
    return image;
  }();
  try {
    PaperDetector paper(config.paper);
    PaperResult paper_result;
    try {
      paper.detect(frame.view(), paper_result);
    } catch (const std::invalid_argument&) {
      // A pixel origin outside this image (exit 2 in the command).
    }
    RobustDetector robust(config.robust);
    RobustResult robust_result;
    robust.detect(frame.view(), robust_result);
  } catch (const std::exception& error) {
    fuzz::unexpected("detect", error);
  }
  return 0;
}
