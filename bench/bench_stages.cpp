// Per-stage benchmarks of the paper mode on the standard suite's images (rendered at start-up),
// at 320x200, 640x480 and 1280x960, plus the worst case (uniform noise) and the collinearity
// search against its naive reference. Every benchmark also reports per-frame median and 99th
// percentile in microseconds (counters median_us, p99_us): Google Benchmark's own columns are means.
//
//   build/bench/fieldline_bench_stages [--scenes N] [google benchmark flags]

#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <type_traits>

#include "bench_support.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"

namespace fieldline::bench {
namespace {

using Clock = std::chrono::steady_clock;

std::vector<BenchImage>& images() {
  static std::vector<BenchImage> all;
  return all;
}

std::vector<const BenchImage*> of_size(int width, int height) {
  std::vector<const BenchImage*> out;
  for (const BenchImage& image : images())
    if (image.width == width && image.height == height) out.push_back(&image);
  return out;
}

// Evicts the caches before a cold frame: writes one byte of every line of 64 MiB, far more than
// the last-level cache of any machine this runs on. One for every cold benchmark, so that their
// figures compare.
class CacheFlush {
 public:
  void operator()(std::size_t) {
    for (std::size_t b = 0; b < buffer_.size(); b += 64) ++buffer_[b];
    benchmark::DoNotOptimize(buffer_.data());
  }

 private:
  std::vector<std::uint8_t> buffer_ = std::vector<std::uint8_t>(64u << 20, 1);
};

// Times `frame(i)` once per iteration, cycling i over `count` inputs; adds median/p99 counters.
// `before(i)`, if given, runs untimed before each frame.
template <typename Frame, typename Before = void (*)(std::size_t)>
void run_frames(benchmark::State& state, std::size_t count, Frame frame, Before before = nullptr) {
  std::vector<double> times;
  times.reserve(1 << 16);
  std::size_t i = 0;
  for (auto _ : state) {
    if constexpr (!std::is_same_v<Before, void (*)(std::size_t)>) {
      state.PauseTiming();
      before(i);
      state.ResumeTiming();
    }
    const Clock::time_point start = Clock::now();
    frame(i);
    times.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
    if (++i == count) i = 0;
  }
  state.counters["median_us"] = percentile(times, 50);
  state.counters["p99_us"] = percentile(times, 99);
}

void BM_PaperFrame(benchmark::State& state) {
  const auto inputs = of_size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  PaperDetector detector;
  PaperResult result;
  double points = 0;
  run_frames(state, inputs.size(), [&](std::size_t i) {
    detector.detect(inputs[i]->grey.view(), result);
    points += static_cast<double>(result.points.size());
  });
  state.counters["kept_points"] = points / static_cast<double>(state.iterations());
}

void BM_PaperFrameColour(benchmark::State& state) {
  const auto inputs = of_size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  PaperDetector detector;
  PaperResult result;
  run_frames(state, inputs.size(), [&](std::size_t i) { detector.detect(inputs[i]->colour.view(), result); });
}

// Robust mode on the suite's colour frames, with the detector's per-stage medians; with
// `cold_cache`, the data caches are flushed before every frame (64 MB written, untimed), as when a
// camera frame has just arrived and other tasks ran in between.
void robust_frames(benchmark::State& state, bool cold_cache, bool warm_frame = false) {
  const auto inputs = of_size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  RobustDetector detector;
  RobustResult result;
  double candidates = 0;
  std::vector<double> scan, stripes, grouping;
  std::array<std::vector<double>, kRobustStageCount> by_stage;
  const auto frame = [&](std::size_t i) {
    detector.detect(inputs[i]->colour.view(), result);
    candidates += static_cast<double>(result.candidates.size());
    scan.push_back(result.timing.scan_us);
    stripes.push_back(result.timing.candidates_us);
    grouping.push_back(result.timing.grouping_us);
    for (std::size_t s = 0; s < kRobustStageCount; ++s) by_stage[s].push_back(result.timing.stage_us[s]);
  };
  if (cold_cache && warm_frame) {
    // The caches flushed, then every line of the frame read again: only the code and the
    // detector's own buffers are cold, which tells their share of a cold frame from the frame's.
    CacheFlush flush;
    unsigned sum = 0;
    run_frames(state, inputs.size(), frame, [&](std::size_t i) {
      flush(i);
      const ImageView view = inputs[i]->colour.view();
      const std::ptrdiff_t row_bytes = static_cast<std::ptrdiff_t>(view.width) * 3;
      for (int y = 0; y < view.height; ++y)
        for (std::ptrdiff_t b = 0; b < row_bytes; b += 64) sum += view.row(y)[b];
      benchmark::DoNotOptimize(sum);
    });
  } else if (cold_cache) {
    run_frames(state, inputs.size(), frame, CacheFlush());
  } else {
    run_frames(state, inputs.size(), frame);
  }
  state.counters["candidates"] = candidates / static_cast<double>(state.iterations());
  // The detector's own per-stage clock, medians.
  state.counters["scan_us"] = percentile(scan, 50);
  state.counters["stripes_us"] = percentile(stripes, 50);
  state.counters["grouping_us"] = percentile(grouping, 50);
  // And per RobustStage (stage_read_columns_us, ..., stage_features_us): where a stage's growth comes from.
  for (std::size_t s = 0; s < kRobustStageCount; ++s) {
    state.counters["stage_" + std::string(robust_stage_name(static_cast<RobustStage>(s))) + "_us"] =
        percentile(by_stage[s], 50);
  }
}

void BM_RobustFrameColour(benchmark::State& state) { robust_frames(state, false); }
void BM_RobustFrameColourColdCache(benchmark::State& state) { robust_frames(state, true); }
void BM_RobustFrameColourColdCodeWarmFrame(benchmark::State& state) { robust_frames(state, true, true); }

// The memory floor of a cold frame: one byte of every cache line of the colour frame read, rows
// bottom to top with the rows four ahead prefetched, as robust mode's column read does (it touches
// every line of a row: 64 columns of 3 bytes over 640 px). After the same CacheFlush as
// BM_RobustFrameColourColdCache, so `stage_read_columns_us` there compares with `median_us` here.
void BM_TouchFrameColdCache(benchmark::State& state) {
  const auto inputs = of_size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  unsigned sum = 0;
  run_frames(
      state, inputs.size(),
      [&](std::size_t i) {
        const ImageView view = inputs[i]->colour.view();
        const std::ptrdiff_t row_bytes = static_cast<std::ptrdiff_t>(view.width) * 3;
        for (int y = view.height - 1; y >= 0; --y) {
          if (y >= 4) {
            for (std::ptrdiff_t b = 0; b < row_bytes; b += 64) __builtin_prefetch(view.row(y - 4) + b);
          }
          for (std::ptrdiff_t b = 0; b < row_bytes; b += 64) sum += view.row(y)[b];
        }
        benchmark::DoNotOptimize(sum);
      },
      CacheFlush());
}

// Robust mode on the same frames as NAO robots deliver them: YUYV (converted before timing).
void BM_RobustFrameYuyv(benchmark::State& state) {
  const auto inputs = of_size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  std::vector<Image> frames(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) to_yuyv(inputs[i]->colour.view(), frames[i]);
  RobustDetector detector;
  RobustResult result;
  run_frames(state, frames.size(), [&](std::size_t i) { detector.detect(frames[i].view(), result); });
}

// The suite's rgb8 frames in another format, as cameras deliver them (converted before timing):
// rgba8/bgra8 with an alpha byte, uyvy8 as the yuyv8 conversion with each pair reordered.
Image in_format(const Image& rgb, PixelFormat format) {
  Image out;
  if (format == PixelFormat::yuyv8 || format == PixelFormat::uyvy8) {
    to_yuyv(rgb.view(), out);
    if (format == PixelFormat::uyvy8) {
      Image uyvy(out.width(), out.height(), PixelFormat::uyvy8);
      for (int y = 0; y < out.height(); ++y)
        for (int x = 0; x < 2 * out.width(); x += 4) {
          const std::uint8_t* in = out.row(y) + x;
          std::uint8_t* p = uyvy.row(y) + x;
          p[0] = in[1], p[1] = in[0], p[2] = in[3], p[3] = in[2];
        }
      return uyvy;
    }
    return out;
  }
  if (format == PixelFormat::rgb8) return rgb;
  const int bpp = bytes_per_pixel(format);
  const int red = format == PixelFormat::rgba8 || format == PixelFormat::rgb8 ? 0 : 2;
  out = Image(rgb.width(), rgb.height(), format, 255);
  for (int y = 0; y < rgb.height(); ++y)
    for (int x = 0; x < rgb.width(); ++x) {
      const std::uint8_t* in = rgb.row(y) + 3 * x;
      std::uint8_t* p = out.row(y) + bpp * x;
      p[red] = in[0], p[1] = in[1], p[2 - red] = in[2];
    }
  return out;
}

// Robust and paper mode on the suite's frames in `format` (rgb8 and yuyv8 beside the others, in
// the same run, so that their per-frame cost is compared like for like).
void frames_in_format(benchmark::State& state, PixelFormat format, bool robust) {
  const auto inputs = of_size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  std::vector<Image> frames;
  for (const BenchImage* input : inputs) frames.push_back(in_format(input->colour, format));
  if (robust) {
    RobustDetector detector;
    RobustResult result;
    run_frames(state, frames.size(), [&](std::size_t i) { detector.detect(frames[i].view(), result); });
  } else {
    PaperDetector detector;
    PaperResult result;
    run_frames(state, frames.size(), [&](std::size_t i) { detector.detect(frames[i].view(), result); });
  }
}
void BM_RobustFormat_rgb8(benchmark::State& state) { frames_in_format(state, PixelFormat::rgb8, true); }
void BM_RobustFormat_bgr8(benchmark::State& state) { frames_in_format(state, PixelFormat::bgr8, true); }
void BM_RobustFormat_rgba8(benchmark::State& state) { frames_in_format(state, PixelFormat::rgba8, true); }
void BM_RobustFormat_bgra8(benchmark::State& state) { frames_in_format(state, PixelFormat::bgra8, true); }
void BM_RobustFormat_yuyv8(benchmark::State& state) { frames_in_format(state, PixelFormat::yuyv8, true); }
void BM_RobustFormat_uyvy8(benchmark::State& state) { frames_in_format(state, PixelFormat::uyvy8, true); }
void BM_PaperFormat_rgb8(benchmark::State& state) { frames_in_format(state, PixelFormat::rgb8, false); }
void BM_PaperFormat_rgba8(benchmark::State& state) { frames_in_format(state, PixelFormat::rgba8, false); }
void BM_PaperFormat_bgra8(benchmark::State& state) { frames_in_format(state, PixelFormat::bgra8, false); }
void BM_PaperFormat_yuyv8(benchmark::State& state) { frames_in_format(state, PixelFormat::yuyv8, false); }
void BM_PaperFormat_uyvy8(benchmark::State& state) { frames_in_format(state, PixelFormat::uyvy8, false); }

// Robust mode's worst case: colour noise, every scan pixel an edge; bounded by its caps.
void BM_RobustUniformNoiseFrame(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  std::vector<Image> frames;
  std::mt19937 engine(54321);
  for (int f = 0; f < 4; ++f) {
    Image image(w, h, PixelFormat::rgb8);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < 3 * w; ++x) image.row(y)[x] = static_cast<std::uint8_t>(engine() & 0xFF);
    frames.push_back(std::move(image));
  }
  RobustDetector detector;
  RobustResult result;
  run_frames(state, frames.size(), [&](std::size_t i) { detector.detect(frames[i].view(), result); });
}

// The stages one by one, on the intermediate results of each input.
struct StageInputs {
  DetectionLines lines;
  RayOffsets offsets;
  std::vector<std::vector<ScanPoint>> transitions, points;
};

StageInputs stage_inputs(const std::vector<const BenchImage*>& inputs) {
  StageInputs s;
  const PaperParams params;
  make_detection_lines(inputs.front()->width, inputs.front()->height, params.detection_lines, s.lines);
  make_ray_offsets(s.lines, inputs.front()->grey.view(), s.offsets);
  SelectionGrid grid;
  for (const BenchImage* image : inputs) {
    std::vector<ScanPoint> transitions, points;
    find_transitions(image->grey.view(), s.lines, s.offsets, params.transitions, transitions);
    select_points(transitions, image->width, image->height, params.selection_grid, grid, points);
    sort_points(points);
    s.transitions.push_back(transitions);
    s.points.push_back(points);
  }
  return s;
}

void BM_Scan(benchmark::State& state) {
  const auto inputs = of_size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const StageInputs s = stage_inputs(inputs);
  std::vector<ScanPoint> out;
  out.reserve(s.lines.pixels.size());
  run_frames(state, inputs.size(), [&](std::size_t i) {
    find_transitions(inputs[i]->grey.view(), s.lines, s.offsets, TransitionParams{}, out);
    benchmark::DoNotOptimize(out.data());
  });
}

void BM_Select(benchmark::State& state) {
  const auto inputs = of_size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const StageInputs s = stage_inputs(inputs);
  SelectionGrid grid;
  std::vector<ScanPoint> kept;
  kept.reserve(1 << 16);
  run_frames(state, inputs.size(), [&](std::size_t i) {
    select_points(s.transitions[i], inputs[i]->width, inputs[i]->height, SelectionGridParams{}, grid, kept);
    sort_points(kept);
    benchmark::DoNotOptimize(kept.data());
  });
}

void BM_Collinear(benchmark::State& state) {
  const auto inputs = of_size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const StageInputs s = stage_inputs(inputs);
  CollinearitySearch search;
  std::vector<Segment> segments, scratch;
  segments.reserve(1 << 16);
  run_frames(state, inputs.size(), [&](std::size_t i) {
    search.run(s.points[i], segments);
    rank_segments(segments, scratch);
    benchmark::DoNotOptimize(segments.data());
  });
}

// Worst case: uniform noise fires on nearly every ray pixel and fills every cell the rays reach.
std::vector<Image> noise_frames(int width, int height) {
  std::vector<Image> frames;
  std::mt19937 engine(12345);
  for (int f = 0; f < 8; ++f) {
    Image image(width, height, PixelFormat::grey8);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) image.row(y)[x] = static_cast<std::uint8_t>(engine() & 0xFF);
    frames.push_back(std::move(image));
  }
  return frames;
}

void BM_UniformNoiseFrame(benchmark::State& state) {
  const auto frames = noise_frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  PaperDetector detector;
  PaperResult result;
  double points = 0;
  run_frames(state, frames.size(), [&](std::size_t i) {
    detector.detect(frames[i].view(), result);
    points += result.search_points;
  });
  state.counters["search_points"] = points / static_cast<double>(state.iterations());
}

// The collinearity search on the kept points of uniform-noise frames (the paper's 320x200 grid
// full where the rays reach), fast against the naive reference.
std::vector<std::vector<ScanPoint>> noise_points() {
  std::vector<std::vector<ScanPoint>> sets;
  PaperDetector detector;
  PaperResult result;
  for (const Image& frame : noise_frames(320, 200)) {
    detector.detect(frame.view(), result);
    sets.push_back(result.points);
  }
  return sets;
}

void BM_CollinearNoiseFast(benchmark::State& state) {
  const auto sets = noise_points();
  CollinearitySearch search;
  std::vector<Segment> segments;
  segments.reserve(1 << 16);
  run_frames(state, sets.size(), [&](std::size_t i) {
    search.run(sets[i], segments);
    benchmark::DoNotOptimize(segments.data());
  });
  state.counters["points"] = static_cast<double>(sets.front().size());
}

void BM_CollinearNoiseReference(benchmark::State& state) {
  const auto sets = noise_points();
  std::vector<Segment> segments;
  run_frames(state, sets.size(), [&](std::size_t i) {
    find_segments_reference(sets[i], CollinearityParams{}, segments);
    benchmark::DoNotOptimize(segments.data());
  });
}

// Issue 13's slowest corner: the kept points of 640x480 uniform-noise frames with every
// work-scaling paper parameter at its cap (trigger 0, cell 2, 1024 rays, 256 search points) and
// the paper's tolerance 5, where millions of nearly collinear triples go through rule (c).
PaperParams worst_case_params() {
  PaperParams params;
  params.transitions.trigger = 0;
  params.selection_grid.cell_size = 2;
  params.detection_lines.ray_count = 1024;
  params.collinearity.tolerance = 5;
  params.collinearity.max_search_points = kMaxSearchPoints;
  return params;
}

std::vector<std::vector<ScanPoint>> worst_case_points() {
  std::vector<std::vector<ScanPoint>> sets;
  PaperDetector detector(worst_case_params());
  PaperResult result;
  for (const Image& frame : noise_frames(640, 480)) {
    detector.detect(frame.view(), result);
    sets.push_back(result.points);
  }
  return sets;
}

void BM_CollinearWorstCase(benchmark::State& state) {
  const auto sets = worst_case_points();
  CollinearitySearch search(worst_case_params().collinearity);
  std::vector<Segment> segments;
  segments.reserve(1 << 16);
  double triples = 0;
  run_frames(state, sets.size(), [&](std::size_t i) {
    search.run(sets[i], segments);
    benchmark::DoNotOptimize(segments.data());
    triples += static_cast<double>(search.stats().collinear_triples);
  });
  state.counters["collinear_triples"] = triples / static_cast<double>(state.iterations());
  state.counters["segments"] = static_cast<double>(segments.size());
}

void BM_WorstCaseFrame(benchmark::State& state) {
  const auto frames = noise_frames(640, 480);
  PaperDetector detector(worst_case_params());
  PaperResult result;
  detector.detect(frames.front().view(), result);  // builds the per-layout tables
  run_frames(state, frames.size(), [&](std::size_t i) { detector.detect(frames[i].view(), result); });
}

// Growth with the number of points entering the search (random points, 320x200, 64 rays).
void BM_CollinearPoints(benchmark::State& state) {
  std::mt19937 engine(7);
  std::vector<ScanPoint> points;
  std::map<std::pair<int, int>, bool> used;
  while (static_cast<long>(points.size()) < state.range(0)) {
    const ScanPoint p{static_cast<int>(engine() % 320), static_cast<int>(engine() % 200),
                      static_cast<int>(engine() % 64)};
    if (used.emplace(std::pair{p.x, p.y}, true).second) points.push_back(p);
  }
  sort_points(points);
  CollinearityParams params;
  params.max_search_points = kMaxSearchPoints;
  CollinearitySearch search(params);
  std::vector<Segment> segments;
  segments.reserve(1 << 20);
  run_frames(state, 1, [&](std::size_t) {
    search.run(points, segments);
    benchmark::DoNotOptimize(segments.data());
  });
}

void sizes(benchmark::internal::Benchmark* b) {
  for (const auto& [w, h] : {std::pair{320, 200}, std::pair{640, 480}, std::pair{1280, 960}}) b->Args({w, h});
}

BENCHMARK(BM_PaperFrame)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperFrameColour)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RobustFrameColour)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RobustFrameColourColdCache)->Apply(sizes)->Unit(benchmark::kMicrosecond)->Iterations(600);
BENCHMARK(BM_RobustFrameColourColdCodeWarmFrame)->Apply(sizes)->Unit(benchmark::kMicrosecond)->Iterations(600);
BENCHMARK(BM_TouchFrameColdCache)->Apply(sizes)->Unit(benchmark::kMicrosecond)->Iterations(600);
BENCHMARK(BM_RobustFrameYuyv)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RobustFormat_rgb8)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RobustFormat_bgr8)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RobustFormat_rgba8)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RobustFormat_bgra8)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RobustFormat_yuyv8)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RobustFormat_uyvy8)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperFormat_rgb8)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperFormat_rgba8)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperFormat_bgra8)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperFormat_yuyv8)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperFormat_uyvy8)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RobustUniformNoiseFrame)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Scan)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Select)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Collinear)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_UniformNoiseFrame)->Apply(sizes)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CollinearNoiseFast)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CollinearNoiseReference)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CollinearWorstCase)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_WorstCaseFrame)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CollinearPoints)->RangeMultiplier(2)->Range(20, 320)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace fieldline::bench

int main(int argc, char** argv) {
  int scenes = 5;
  std::vector<char*> rest;
  for (int a = 0; a < argc; ++a) {
    if (std::strcmp(argv[a], "--scenes") == 0 && a + 1 < argc) {
      scenes = std::max(1, std::atoi(argv[++a]));
    } else {
      rest.push_back(argv[a]);
    }
  }
  int rest_count = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_count, rest.data());
  fieldline::bench::images() =
      fieldline::bench::suite_images(FIELDLINE_SUITE, scenes, {{320, 200}, {640, 480}, {1280, 960}});
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
