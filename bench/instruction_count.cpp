// A fixed workload for `valgrind --tool=callgrind`: the paper mode (or, with --robust, robust mode)
// on one bundled image, ten frames after a warm-up. Callgrind counts instructions, not seconds, so the figure is stable
// on a noisy machine; tests/perf/check_instructions.sh compares it with bench/instruction_baseline.txt.
//
//   valgrind --tool=callgrind --toggle-collect=fieldline_measured_frames
//            build/bench/fieldline_instruction_count [--robust] bench/data/noisy_320x200.png

#include <cstdio>
#include <string>

#include "fieldline/io/image_file.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"

extern "C" __attribute__((noinline)) std::size_t fieldline_measured_frames(fieldline::PaperDetector& detector,
                                                                           const fieldline::Image& image,
                                                                           fieldline::PaperResult& result) {
  std::size_t segments = 0;
  for (int frame = 0; frame < 10; ++frame) {
    detector.detect(image.view(), result);
    segments += result.segments.size();
  }
  return segments;
}

extern "C" __attribute__((noinline)) std::size_t fieldline_measured_robust_frames(fieldline::RobustDetector& detector,
                                                                                  const fieldline::Image& image,
                                                                                  fieldline::RobustResult& result) {
  std::size_t segments = 0;
  for (int frame = 0; frame < 10; ++frame) {
    detector.detect(image.view(), result);
    segments += result.segments.size();
  }
  return segments;
}

int main(int argc, char** argv) {
  const bool robust = argc == 3 && std::string(argv[1]) == "--robust";
  if (argc != 2 && !robust) {
    std::fprintf(stderr, "usage: fieldline_instruction_count [--robust] IMAGE\n");
    return 2;
  }
  const char* path = argv[argc - 1];
  try {
    const fieldline::Image image = fieldline::io::read_image(path);
    if (robust) {
      fieldline::RobustDetector detector;
      fieldline::RobustResult result;
      detector.detect(image.view(), result);  // warm-up
      std::printf("%zu segments in 10 frames\n", fieldline_measured_robust_frames(detector, image, result));
      return 0;
    }
    fieldline::PaperDetector detector;
    fieldline::PaperResult result;
    detector.detect(image.view(), result);  // warm-up: buffers sized, rays built
    std::printf("%zu segments in 10 frames\n", fieldline_measured_frames(detector, image, result));
  } catch (const std::exception& error) {
    std::fprintf(stderr, "fieldline_instruction_count: %s: %s\n", path, error.what());
    return 3;
  }
  return 0;
}
