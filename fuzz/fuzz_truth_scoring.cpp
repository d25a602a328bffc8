// Truth and detections JSON -> truth_from_json / segments_from_json -> both scorers. The input is
// the truth JSON, a newline, then the detections JSON (the seeds are written that way).
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "fieldline/config/camera_files.hpp"
#include "fieldline/config/detector_config.hpp"
#include "fieldline/config/scene_files.hpp"
#include "fieldline/config/truth_json.hpp"
#include "fieldline/truth/scoring.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldline;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::size_t split = text.find('\n');
  if (split == std::string::npos) return 0;
  nlohmann::json truth_json, detections_json;
  try {
    truth_json = nlohmann::json::parse(text.substr(0, split));
    detections_json = nlohmann::json::parse(text.substr(split + 1));
  } catch (const nlohmann::json::exception&) {
    return 0;  // malformed JSON or a number out of range (2e308): exit 3 in the command
  }
  std::vector<DetectedSegment> segments;
  try {
    segments = config::segments_from_json(detections_json, "detections.json");
  } catch (const config::ConfigError&) {
    return 0;
  } catch (const std::exception& error) {
    fuzz::unexpected("segments_from_json", error);
  }
  try {
    const GroundTruth truth = config::truth_from_json(truth_json, "truth.json");
    score_segments(truth, segments);
  } catch (const config::ConfigError&) {
  } catch (const std::exception& error) {
    fuzz::unexpected("score_segments", error);
  }
  static const MaskTruth mask = [] {
    Image image(64, 48, PixelFormat::grey8, 255);
    for (int y = 20; y < 24; ++y)
      for (int x = 0; x < 64; ++x) image.row(y)[x] = 127;
    return mask_truth(image.view(), 127);
  }();
  try {
    score_against_mask(mask, segments);
  } catch (const std::exception& error) {
    fuzz::unexpected("score_against_mask", error);
  }
  return 0;
}
