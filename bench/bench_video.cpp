// Video input speed (issue 12): decoding plus detection of a 640x480 H.264 clip on one core,
// decoding included, and the detector's share of that time (its own per-stage clock).
//
//   build/bench/fieldline_bench_video [--frames 300] [--rounds 5] [--width 640 --height 480]
//
// The clip is made here: frames rendered by the repo's renderer (a robot walking and turning on an
// MSL field, the noisy look) and encoded in memory by libx264 with its defaults (CRF 23, preset
// medium, B-frames), as a camera recording would be. Each round reads the whole clip from a file
// in /tmp (page cache) with one decoder thread and one detector on one thread; frames/s is per CPU
// second of that thread (one core's work, which a loaded, shared machine does not change much;
// the wall-clock rate is given beside it), the median of the rounds. The detector's share is its
// own clock (total_us of every frame, a steady clock) over the round's wall time. Decode-only rounds time the
// reader alone.

#include <time.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "bench_support.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"
#include "support/video_clips.hpp"

namespace {

using namespace fieldline;
using Clock = std::chrono::steady_clock;

double thread_cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

struct Round {
  double seconds = 0;      // wall clock
  double cpu_seconds = 0;  // this thread's CPU time: one core's work, whatever else the machine runs
  double detector_us = 0;  // the detector's own total_us, summed over the frames
  long frames = 0;
};

enum class Work { decode_only, paper, robust };

Round run_round(const std::string& path, PixelFormat format, Work work) {
  video::VideoReader reader(path, {format, 1});
  PaperDetector paper;
  PaperResult paper_result;
  RobustDetector robust;
  RobustResult robust_result;
  Image image;
  video::VideoFrame frame;
  Round round;
  const auto start = Clock::now();
  const double cpu_start = thread_cpu_seconds();
  while (reader.read(image, frame)) {
    if (work == Work::paper) {
      paper.detect(image.view(), paper_result);
      round.detector_us += paper_result.timing.total_us;
    } else if (work == Work::robust) {
      robust.detect(image.view(), robust_result);
      round.detector_us += robust_result.timing.total_us;
    }
    ++round.frames;
  }
  round.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  round.cpu_seconds = thread_cpu_seconds() - cpu_start;
  return round;
}

int int_flag(int argc, char** argv, const std::string& name, int fallback) {
  for (int i = 1; i + 1 < argc; ++i) {
    if (argv[i] == name) return std::atoi(argv[i + 1]);
  }
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = int_flag(argc, argv, "--frames", 300);
  const int rounds = int_flag(argc, argv, "--rounds", 5);
  const int width = int_flag(argc, argv, "--width", 640), height = int_flag(argc, argv, "--height", 480);

  // Rendering is not timed; it uses every core, then the rounds run on one.
  test::WalkingClip clip = test::walking_clip(width, height, Look::noisy, 11);
  clip.step = 0.01;
  clip.turn = 0.004;
  std::vector<Image> rendered(static_cast<std::size_t>(frames));
  {
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::thread> threads;
    for (unsigned t = 0; t < cores; ++t) {
      threads.emplace_back([&, t] {
        for (int i = static_cast<int>(t); i < frames; i += static_cast<int>(cores))
          rendered[static_cast<std::size_t>(i)] = clip.frame(i);
      });
    }
    for (std::thread& thread : threads) thread.join();
  }
  video::EncodeOptions options;
  options.container = "mp4";
  options.codec = "libx264";
  options.fps = 30;
  video::VideoEncoder encoder(width, height, options);
  for (Image& image : rendered) {
    encoder.add(image.view());
    image = Image();
  }
  const std::vector<std::uint8_t> bytes = encoder.finish();
  const std::string path =
      (std::filesystem::temp_directory_path() / ("fieldline_bench_video_" + std::to_string(::getpid()) + ".mp4"))
          .string();
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));

  std::printf(
      "# fieldline_bench_video: %d frames %dx%d, H.264 (libx264 defaults: CRF 23, preset medium), %.0f kB "
      "(%.1f kB/frame), %d rounds, median\n",
      frames, width, height, static_cast<double>(bytes.size()) / 1e3, static_cast<double>(bytes.size()) / 1e3 / frames,
      rounds);
  std::printf("# %s\n\n", bench::machine_description().c_str());
  std::printf(
      "| work (one thread) | format | frames/s (CPU time) | ms/frame (CPU) | frames/s (wall) | detector's share |\n"
      "|---|---|---|---|---|---|\n");
  struct Case {
    const char* name;
    PixelFormat format;
    Work work;
  };
  const Case cases[] = {{"decode only", PixelFormat::grey8, Work::decode_only},
                        {"decode + paper mode", PixelFormat::grey8, Work::paper},
                        {"decode only", PixelFormat::yuyv8, Work::decode_only},
                        {"decode + robust mode", PixelFormat::yuyv8, Work::robust},
                        {"decode only", PixelFormat::rgb8, Work::decode_only},
                        {"decode + robust mode", PixelFormat::rgb8, Work::robust}};
  for (const Case& c : cases) {
    std::vector<Round> results;
    for (int r = 0; r < rounds; ++r) results.push_back(run_round(path, c.format, c.work));
    std::sort(results.begin(), results.end(),
              [](const Round& a, const Round& b) { return a.cpu_seconds < b.cpu_seconds; });
    const Round& median = results[results.size() / 2];
    if (median.frames != frames)
      std::fprintf(stderr, "warning: %ld frames decoded, %d encoded\n", median.frames, frames);
    const double fps = static_cast<double>(median.frames) / median.cpu_seconds;
    const char* format = c.format == PixelFormat::grey8 ? "grey8" : c.format == PixelFormat::yuyv8 ? "yuyv8" : "rgb8";
    char share[32] = "-";
    if (c.work != Work::decode_only)
      std::snprintf(share, sizeof share, "%.0f %%", 100.0 * median.detector_us / 1e6 / median.seconds);
    std::printf("| %s | %s | %.0f | %.3f | %.0f | %s |\n", c.name, format, fps,
                1e3 * median.cpu_seconds / static_cast<double>(median.frames),
                static_cast<double>(median.frames) / median.seconds, share);
  }
  std::filesystem::remove(path);
  return 0;
}
