// A fixed workload for counting instructions under QEMU (scripts/count_arm64_instructions.sh):
// paper mode (or, with --robust, robust mode) on one image, FRAMES frames after a warm-up.
// Valgrind has no arm64 build that runs here, so the count comes from QEMU's instruction trace;
// the difference between FRAMES = N and FRAMES = 0 divided by N is the count per frame, with the
// start-up (loading, reading the image, the warm-up) cancelled out.
//
//   fieldline_frame_workload [--robust] IMAGE FRAMES

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "fieldline/io/image_file.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"

namespace {

template <typename Detector, typename Result>
std::size_t run(const fieldline::Image& image, int frames) {
  Detector detector;
  Result result;
  detector.detect(image.view(), result);  // warm-up: buffers sized, tables built
  std::size_t segments = 0;
  for (int frame = 0; frame < frames; ++frame) {
    detector.detect(image.view(), result);
    segments += result.segments.size();
  }
  return segments;
}

}  // namespace

int main(int argc, char** argv) {
  const bool robust = argc == 4 && std::string(argv[1]) == "--robust";
  if (argc != 3 && !robust) {
    std::fprintf(stderr, "usage: fieldline_frame_workload [--robust] IMAGE FRAMES\n");
    return 2;
  }
  const int frames = std::atoi(argv[argc - 1]);
  try {
    const fieldline::Image image = fieldline::io::read_image(argv[argc - 2]);
    const std::size_t segments = robust ? run<fieldline::RobustDetector, fieldline::RobustResult>(image, frames)
                                        : run<fieldline::PaperDetector, fieldline::PaperResult>(image, frames);
    std::printf("%zu segments in %d frames\n", segments, frames);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "fieldline_frame_workload: %s\n", error.what());
    return 3;
  }
  return 0;
}
