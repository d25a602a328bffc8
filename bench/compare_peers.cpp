// fieldline's paper mode side by side with OpenCV's line detectors on the standard suite: the same
// grey images, interleaved (the order of detectors rotates from image to image), single-threaded,
// several hundred runs each. Speed: median and 99th percentile per image and the ratio to fieldline;
// accuracy: precision, recall and F1 from the ground-truth scorer, per look and size. Writes a
// Markdown report (docs/BENCHMARKS.md) and prints it.
//
//   build/bench/fieldline_compare_peers [--rounds 4] [--scenes 25] [--out docs/BENCHMARKS.md]

#include <algorithm>
#include <chrono>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc.hpp>

#include "bench_support.hpp"
#include "fieldline/config/camera_files.hpp"
#include "fieldline/config/detector_config.hpp"
#include "fieldline/config/scene_files.hpp"
#include "fieldline/io/image_file.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"
#include "fieldline/truth/scoring.hpp"
#include "fieldline/truth/suite.hpp"

namespace fieldline::bench {
namespace {
// The heading of the last section the speed and accuracy report writes (what follows it in an
// existing report is kept).
constexpr const char* kLastSection = "## Worst case: uniform noise";

using Clock = std::chrono::steady_clock;

struct Peer {
  std::string name;
  std::string parameters;
  bool colour = false;  // gets the RGB image (robust mode uses colour); the others get grey
  std::function<void(const cv::Mat& grey, std::vector<DetectedSegment>& segments)> detect;
};

// `robust_result`: robust mode's last result (its per-stage timing).
std::vector<Peer> make_peers(const RobustParams& robust_params, std::shared_ptr<RobustResult>& robust_result) {
  std::vector<Peer> peers;
  auto detector = std::make_shared<PaperDetector>();
  auto result = std::make_shared<PaperResult>();
  peers.push_back({"fieldline paper mode", "the paper's: 64 rays, trigger 50, cell 20, tolerance 5", false,
                   [detector, result](const cv::Mat& grey, std::vector<DetectedSegment>& out) {
                     detector->detect(
                         ImageView::grey8(grey.data, grey.cols, grey.rows, static_cast<std::ptrdiff_t>(grey.step)),
                         *result);
                     out.clear();
                     for (const Segment& s : result->segments)
                       out.push_back({double(s.start.x), double(s.start.y), double(s.end.x), double(s.end.y)});
                   }});
  auto robust = std::make_shared<RobustDetector>(robust_params);
  robust_result = std::make_shared<RobustResult>();
  peers.push_back({"fieldline robust mode", "its defaults (RobustParams{}) unless --robust-config is given, RGB input",
                   true, [robust, robust_result](const cv::Mat& image, std::vector<DetectedSegment>& out) {
                     robust->detect(ImageView::from(image.data, image.cols, image.rows,
                                                    image.channels() == 3 ? PixelFormat::rgb8 : PixelFormat::grey8,
                                                    static_cast<std::ptrdiff_t>(image.step)),
                                    *robust_result);
                     out.clear();
                     for (const RobustSegment& s : robust_result->segments)
                       out.push_back({s.start.x, s.start.y, s.end.x, s.end.y});
                   }});
  peers.push_back({"OpenCV Canny + HoughLinesP",
                   "Canny(50, 150, aperture 3); HoughLinesP(rho 1 px, theta 1 deg, threshold 40, "
                   "minLineLength 4 % of the width, maxLineGap 5 px)",
                   false, [](const cv::Mat& grey, std::vector<DetectedSegment>& out) {
                     thread_local cv::Mat edges;
                     thread_local std::vector<cv::Vec4i> lines;
                     cv::Canny(grey, edges, 50, 150, 3);
                     cv::HoughLinesP(edges, lines, 1, CV_PI / 180, 40, 0.04 * grey.cols, 5);
                     out.clear();
                     for (const auto& l : lines)
                       out.push_back({double(l[0]), double(l[1]), double(l[2]), double(l[3])});
                   }});
  auto lsd = std::shared_ptr<cv::LineSegmentDetector>(cv::createLineSegmentDetector(cv::LSD_REFINE_STD));
  peers.push_back({"OpenCV LSD",
                   "createLineSegmentDetector(LSD_REFINE_STD), OpenCV's defaults (scale 0.8, "
                   "sigma 0.6, quant 2, ang_th 22.5, log_eps 0, density 0.7)",
                   false, [lsd](const cv::Mat& grey, std::vector<DetectedSegment>& out) {
                     thread_local std::vector<cv::Vec4f> lines;
                     lsd->detect(grey, lines);
                     out.clear();
                     for (const auto& l : lines) out.push_back({l[0], l[1], l[2], l[3]});
                   }});
  auto fld = cv::ximgproc::createFastLineDetector(10, 1.41421356f, 50, 50, 3, false);
  peers.push_back({"OpenCV ximgproc FLD",
                   "createFastLineDetector(length 10, distance 1.414, canny 50/50, "
                   "aperture 3, no merge): OpenCV's defaults",
                   false, [fld](const cv::Mat& grey, std::vector<DetectedSegment>& out) {
                     thread_local std::vector<cv::Vec4f> lines;
                     fld->detect(grey, lines);
                     out.clear();
                     for (const auto& l : lines) out.push_back({l[0], l[1], l[2], l[3]});
                   }});
  auto ed = cv::ximgproc::createEdgeDrawing();
  peers.push_back({"OpenCV ximgproc EdgeDrawing",
                   "createEdgeDrawing() with its defaults (Prewitt, gradient "
                   "threshold 20, anchor threshold 0, min path 10, line fit error 1)",
                   false, [ed](const cv::Mat& grey, std::vector<DetectedSegment>& out) {
                     thread_local std::vector<cv::Vec4f> lines;
                     ed->detectEdges(grey);
                     ed->detectLines(lines);
                     out.clear();
                     for (const auto& l : lines) out.push_back({l[0], l[1], l[2], l[3]});
                   }});
  return peers;
}

std::string fixed(double value, int digits) {
  if (!std::isfinite(value)) return "-";
  std::ostringstream text;
  text << std::fixed << std::setprecision(digits) << value;
  return text.str();
}

std::string size_name(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// `--randomised SUITE`: accuracy only (no timing), every peer on every scene of a randomised
// suite (bench/randomised_suite.yaml), the scenes drawn exactly as `fieldline eval --suite`
// draws them; per split and size: each preset look, all presets, all randomised scenes.
int run_randomised(const std::string& suite_path, std::vector<Peer>& peers, const std::string& out_path) {
  using namespace fieldline;
  config::SuiteSpec suite;
  FieldModel field;
  PinholeCamera base(PinholeIntrinsics{}, CameraMount{});
  try {
    suite = config::load_suite(suite_path);
    if (suite.splits.empty()) throw config::ConfigError(suite_path + ": not a randomised suite (no splits)");
    field = config::load_field(suite.field);
    base = config::load_pinhole_camera(suite.camera);
  } catch (const config::ConfigError& error) {
    std::cerr << "fieldline_compare_peers: " << error.what() << "\n";
    return 2;
  }
  struct Task {
    std::size_t split;
    int look;  // -1: randomised
    std::uint64_t seed;
  };
  std::vector<Task> tasks;
  for (std::size_t sp = 0; sp < suite.splits.size(); ++sp) {
    for (std::size_t l = 0; l < suite.looks.size(); ++l)
      for (int i = 0; i < suite.scenes_per_look; ++i)
        tasks.push_back({sp, static_cast<int>(l),
                         suite_scene_seed(suite.splits[sp].first_seed, static_cast<int>(suite.looks[l]), i)});
    for (std::uint64_t seed = suite.splits[sp].first_seed; seed <= suite.splits[sp].last_seed; ++seed)
      tasks.push_back({sp, -1, seed});
  }
  struct Rendered {
    std::vector<std::string> groups;
    std::vector<Image> colour, grey;
    std::vector<GroundTruth> truth;
  };
  const auto render_task = [&](const Task& task) {
    Rendered r;
    const int w0 = suite.sizes.front().first, h0 = suite.sizes.front().second;
    SuiteScene chosen =
        task.look >= 0 ? random_scene(field, base.resized(w0, h0), suite.looks[static_cast<std::size_t>(task.look)],
                                      task.seed, suite.min_visible_line_px)
                       : random_varied_scene(field, draw_variation(suite.variation, task.seed), w0, h0, task.seed,
                                             suite.min_visible_line_px);
    if (task.look >= 0) {
      r.groups = {std::string("preset ") + look_name(suite.looks[static_cast<std::size_t>(task.look)]),
                  "presets (all)"};
    } else {
      r.groups = {"randomised (all)"};
    }
    r.groups.push_back("overall");
    for (std::size_t s = 0; s < suite.sizes.size(); ++s) {
      Scene scene = chosen.scene;
      const auto size = suite.sizes[s];
      scene.camera = task.look >= 0 ? base.resized(size.first, size.second)
                                    : variation_camera(*scene.variation, size.first, size.second);
      r.truth.push_back(s == 0 ? chosen.truth : ground_truth(scene));
      r.colour.push_back(render_scene(scene));
      Image grey;
      to_grey(r.colour.back().view(), grey);
      r.grey.push_back(std::move(grey));
    }
    return r;
  };
  std::map<std::tuple<std::size_t, std::size_t, std::string, std::size_t>, Score> scores;  // split, size, group, peer
  std::map<std::tuple<std::size_t, std::size_t, std::string>, int> counts;
  std::vector<DetectedSegment> segments;
  const std::size_t batch = 16;
  for (std::size_t first = 0; first < tasks.size(); first += batch) {
    const std::size_t n = std::min(batch, tasks.size() - first);
    std::vector<Rendered> rendered(n);
    std::vector<std::thread> threads;
    const unsigned workers = std::max(1u, std::min(2u, std::thread::hardware_concurrency()));
    for (unsigned w = 0; w < workers; ++w) {
      threads.emplace_back([&, w] {
        for (std::size_t i = w; i < n; i += workers) rendered[i] = render_task(tasks[first + i]);
      });
    }
    for (std::thread& t : threads) t.join();
    for (std::size_t i = 0; i < n; ++i) {
      const Rendered& r = rendered[i];
      for (std::size_t s = 0; s < r.truth.size(); ++s) {
        const cv::Mat grey(r.grey[s].height(), r.grey[s].width(), CV_8UC1, const_cast<std::uint8_t*>(r.grey[s].data()),
                           static_cast<std::size_t>(r.grey[s].stride()));
        const cv::Mat colour(r.colour[s].height(), r.colour[s].width(), CV_8UC3,
                             const_cast<std::uint8_t*>(r.colour[s].data()),
                             static_cast<std::size_t>(r.colour[s].stride()));
        for (const std::string& group : r.groups) ++counts[{tasks[first + i].split, s, group}];
        for (std::size_t p = 0; p < peers.size(); ++p) {
          peers[p].detect(peers[p].colour ? colour : grey, segments);
          const Score score = score_segments(r.truth[s], segments);
          for (const std::string& group : r.groups) scores[{tasks[first + i].split, s, group, p}] += score;
        }
      }
    }
    std::cerr << "\r" << std::min(tasks.size(), first + n) << " / " << tasks.size() << " scenes" << std::flush;
  }
  std::cerr << "\n";
  std::vector<std::string> order;
  for (Look look : suite.looks) order.push_back(std::string("preset ") + look_name(look));
  order.insert(order.end(), {"presets (all)", "randomised (all)", "overall"});
  std::ostringstream report;
  report << "Produced by `build/bench/fieldline_compare_peers --randomised " << suite_path << "`: F1 per split, size "
         << "and scenes, every peer on the same images "
         << "(robust mode RGB, the others grey).\n\n";
  for (std::size_t sp = 0; sp < suite.splits.size(); ++sp) {
    for (std::size_t s = 0; s < suite.sizes.size(); ++s) {
      report << "### " << suite.splits[sp].name << ", " << size_name(suite.sizes[s].first, suite.sizes[s].second)
             << " (precision / recall / F1)\n\n| scenes of | scenes |";
      for (const Peer& peer : peers) report << " " << peer.name << " |";
      report << "\n|---|---|";
      for (std::size_t p = 0; p < peers.size(); ++p) report << "---|";
      report << "\n";
      for (const std::string& group : order) {
        report << "| " << group << " | " << counts[{sp, s, group}] << " |";
        for (std::size_t p = 0; p < peers.size(); ++p) {
          const Score& score = scores[{sp, s, group, p}];
          report << " " << fixed(score.precision(), 2) << " / " << fixed(score.recall(), 2) << " / "
                 << fixed(score.f1(), 2) << " |";
        }
        report << "\n";
      }
      report << "\n";
    }
  }
  std::cout << report.str();
  if (!out_path.empty()) std::ofstream(out_path) << report.str();
  return 0;
}

}  // namespace
}  // namespace fieldline::bench

int main(int argc, char** argv) {
  using namespace fieldline;
  using namespace fieldline::bench;
  int rounds = 4, scenes = 25;
  std::string out_path = "docs/BENCHMARKS.md", only, robust_config, randomised;
  bool out_given = false;
  for (int a = 1; a < argc; ++a) {
    if (std::strcmp(argv[a], "--rounds") == 0 && a + 1 < argc) {
      rounds = std::max(1, std::atoi(argv[++a]));
    } else if (std::strcmp(argv[a], "--scenes") == 0 && a + 1 < argc) {
      scenes = std::max(1, std::atoi(argv[++a]));
    } else if (std::strcmp(argv[a], "--out") == 0 && a + 1 < argc) {
      out_path = argv[++a];
      out_given = true;
    } else if (std::strcmp(argv[a], "--randomised") == 0 && a + 1 < argc) {
      randomised = argv[++a];  // a randomised suite: accuracy per split, no timing
    } else if (std::strcmp(argv[a], "--robust-config") == 0 && a + 1 < argc) {
      robust_config = argv[++a];  // a fieldline YAML config; its robust sections set robust mode
    } else if (std::strcmp(argv[a], "--only") == 0 && a + 1 < argc) {
      only = argv[++a];  // keep only detectors whose name starts with this (for quick checks)
    } else {
      std::cerr << "usage: fieldline_compare_peers [--rounds N] [--scenes N] [--out FILE] [--only NAME_PREFIX]"
                   " [--robust-config FILE.yaml] [--randomised SUITE.yaml]\n";
      return 2;
    }
  }
  cv::setNumThreads(1);
  if (!randomised.empty()) {
    config::DetectorConfig randomised_config;
    if (!robust_config.empty()) config::apply_config_file(robust_config, randomised_config);
    std::shared_ptr<RobustResult> result;
    std::vector<Peer> all = make_peers(randomised_config.robust, result);
    if (!only.empty()) {
      all.erase(std::remove_if(all.begin(), all.end(), [&](const Peer& p) { return p.name.rfind(only, 0) != 0; }),
                all.end());
    }
    return run_randomised(randomised, all, out_given ? out_path : std::string());
  }
  std::cerr << "rendering the standard suite (" << scenes << " scenes per look)...\n";
  const std::vector<BenchImage> images = suite_images(FIELDLINE_SUITE, scenes);
  config::DetectorConfig config;
  if (!robust_config.empty()) {
    try {
      config::apply_config_file(robust_config, config);
    } catch (const config::ConfigError& error) {
      std::cerr << "fieldline_compare_peers: " << error.what() << "\n";
      return 2;
    }
  }
  std::shared_ptr<RobustResult> robust_result;
  std::vector<Peer> peers = make_peers(config.robust, robust_result);
  if (!only.empty()) {
    peers.erase(std::remove_if(peers.begin(), peers.end(), [&](const Peer& p) { return p.name.rfind(only, 0) != 0; }),
                peers.end());
  }
  const std::size_t p_count = peers.size();

  std::map<std::pair<std::string, std::size_t>, std::vector<double>> times;     // (size, peer)
  std::map<std::tuple<std::string, std::string, std::size_t>, Score> scores;    // (size, look, peer)
  std::map<std::string, std::vector<double>> scan_us, select_us, collinear_us;  // fieldline stages per size
  std::map<std::string, std::vector<double>> robust_scan_us, robust_stripes_us, robust_grouping_us;
  std::vector<std::string> size_order;
  std::vector<DetectedSegment> segments;
  PaperDetector stage_detector;
  PaperResult stage_result;
  for (int round = 0; round < rounds; ++round) {
    for (std::size_t i = 0; i < images.size(); ++i) {
      const BenchImage& image = images[i];
      const std::string size = size_name(image.width, image.height);
      if (std::find(size_order.begin(), size_order.end(), size) == size_order.end()) size_order.push_back(size);
      const cv::Mat grey(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.grey.data()),
                         static_cast<std::size_t>(image.grey.stride()));
      const cv::Mat colour(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.colour.data()),
                           static_cast<std::size_t>(image.colour.stride()));
      for (std::size_t step = 0; step < p_count; ++step) {
        const std::size_t p = (step + i + static_cast<std::size_t>(round)) % p_count;  // rotate the order
        const Clock::time_point start = Clock::now();
        peers[p].detect(peers[p].colour ? colour : grey, segments);
        times[{size, p}].push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
        if (peers[p].colour) {
          robust_scan_us[size].push_back(robust_result->timing.scan_us);
          robust_stripes_us[size].push_back(robust_result->timing.candidates_us);
          robust_grouping_us[size].push_back(robust_result->timing.grouping_us);
        }
        if (round == 0) scores[{size, look_name(image.look), p}] += score_segments(image.truth, segments);
      }
      stage_detector.detect(image.grey.view(), stage_result);
      scan_us[size].push_back(stage_result.timing.scan_us);
      select_us[size].push_back(stage_result.timing.select_us);
      collinear_us[size].push_back(stage_result.timing.collinear_us);
    }
  }

  // The real TORSO-21 images (data/samples), scored against their per-pixel line masks.
  std::ostringstream torso;
  torso << "| image |";
  for (const Peer& peer : peers) torso << " " << peer.name << " |";
  torso << "\n|---|";
  for (std::size_t p = 0; p < p_count; ++p) torso << "---|";
  torso << "\n";
  for (int index = 1; index <= 2; ++index) {
    const std::string base = std::string(FIELDLINE_SAMPLES) + "/torso21_" + std::to_string(index);
    const Image rgb = io::read_image(base + ".png");
    Image grey_image, mask;
    to_grey(rgb.view(), grey_image);
    to_grey(io::read_image(base + "_mask.png").view(), mask);
    const MaskTruth truth = mask_truth(mask.view(), 127);
    const cv::Mat grey(grey_image.height(), grey_image.width(), CV_8UC1, const_cast<std::uint8_t*>(grey_image.data()),
                       static_cast<std::size_t>(grey_image.stride()));
    const cv::Mat colour(rgb.height(), rgb.width(), CV_8UC3, const_cast<std::uint8_t*>(rgb.data()),
                         static_cast<std::size_t>(rgb.stride()));
    torso << "| torso21_" << index << " (" << size_name(rgb.width(), rgb.height()) << ") |";
    for (Peer& peer : peers) {
      peer.detect(peer.colour ? colour : grey, segments);
      const Score s = score_against_mask(truth, segments);
      torso << " " << fixed(s.precision(), 2) << " / " << fixed(s.recall(), 2) << " / " << fixed(s.f1(), 2) << " |";
    }
    torso << "\n";
  }

  // Worst case: uniform noise, and the collinearity search against the naive reference on it.
  std::mt19937 engine(12345);
  std::ostringstream worst;
  worst << "| size | median (us) | p99 (us) | points searched |\n|---|---|---|---|\n";
  std::vector<std::vector<ScanPoint>> noise_points;
  for (const auto& [w, h] : {std::pair{320, 200}, std::pair{640, 480}, std::pair{1280, 960}}) {
    std::vector<Image> frames;
    for (int f = 0; f < 8; ++f) {
      Image frame(w, h, PixelFormat::grey8);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) frame.row(y)[x] = static_cast<std::uint8_t>(engine() & 0xFF);
      frames.push_back(std::move(frame));
    }
    PaperDetector detector;
    PaperResult result;
    std::vector<double> noise_times;
    for (int run = 0; run < 200; ++run) {
      const Clock::time_point start = Clock::now();
      detector.detect(frames[static_cast<std::size_t>(run) % frames.size()].view(), result);
      noise_times.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
      if (w == 320 && run < 8) noise_points.push_back(result.points);
    }
    worst << "| " << size_name(w, h) << " | " << fixed(percentile(noise_times, 50), 0) << " | "
          << fixed(percentile(noise_times, 99), 0) << " | " << result.search_points << " |\n";
  }
  std::vector<double> fast_times, reference_times;
  CollinearitySearch search;
  std::vector<Segment> fast, reference;
  bool identical = true;
  for (int run = 0; run < 400; ++run) {
    const auto& points = noise_points[static_cast<std::size_t>(run) % noise_points.size()];
    Clock::time_point start = Clock::now();
    search.run(points, fast);
    fast_times.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
    start = Clock::now();
    find_segments_reference(points, CollinearityParams{}, reference);
    reference_times.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
    identical = identical && fast == reference;
  }

  std::ostringstream report;
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
  report << "# Benchmarks\n\n"
         << "Produced by `build/bench/fieldline_compare_peers --rounds " << rounds << " --scenes " << scenes
         << "` (after `bash scripts/setup.sh` with `FIELDLINE_WITH_OPENCV=1`), " << date << ".\n\n"
         << "- Machine: " << machine_description() << "; OpenCV " << CV_VERSION << ", `cv::setNumThreads(1)`.\n"
         << "- Images: the standard suite (`bench/standard_suite.yaml`): " << scenes
         << " rendered scenes per look (clean, noisy, hard, dim, sun) at each size, grey, the same for every "
            "detector except robust mode, which reads the RGB image (its colour tests need it); "
            "colour-to-grey conversion is not timed.\n"
         << "- Timing: every detector runs on every image " << rounds
         << " times, interleaved (the order of detectors rotates from image to image), single-threaded; "
            "medians and 99th percentiles per image. This is a shared, noisy machine: compare the ratios, "
            "which are measured in the same run, rather than absolute times.\n"
         << "- Accuracy: each detector's segments on each image, scored by `score_segments` (precision: "
            "detected length within half-width + 3 px of a painted line or the field limits; recall: "
            "visible line length at least 2 px wide covered within that distance and 15 degrees), summed "
            "over the scenes of a look.\n\n## Peers and their parameters\n\n";
  for (const Peer& peer : peers) report << "- **" << peer.name << "**: " << peer.parameters << "\n";
  report << "\nThe OpenCV parameters are OpenCV's defaults (LSD, FLD, EdgeDrawing) or the usual ones for "
            "HoughLinesP on 8-bit images (Canny 50/150, a vote threshold of 40, segments of at least 4 % "
            "of the width); none was tuned against this suite, and neither was fieldline's paper mode.\n";
  for (const std::string& size : size_order) {
    const double reference_median = percentile(times[{size, 0}], 50);
    report << "\n## " << size << ": speed\n\n| detector | runs | median (us) | p99 (us) | median / fieldline's |\n"
           << "|---|---|---|---|---|\n";
    for (std::size_t p = 0; p < p_count; ++p) {
      const auto& t = times[{size, p}];
      report << "| " << peers[p].name << " | " << t.size() << " | " << fixed(percentile(t, 50), 1) << " | "
             << fixed(percentile(t, 99), 1) << " | " << fixed(percentile(t, 50) / reference_median, 1) << "x |\n";
    }
    report << "\nfieldline's stages (always-on timing, same images): scan median "
           << fixed(percentile(scan_us[size], 50), 1) << " us (p99 " << fixed(percentile(scan_us[size], 99), 1)
           << "), select " << fixed(percentile(select_us[size], 50), 1) << " us (p99 "
           << fixed(percentile(select_us[size], 99), 1) << "), collinear "
           << fixed(percentile(collinear_us[size], 50), 1) << " us (p99 "
           << fixed(percentile(collinear_us[size], 99), 1) << ").\n";
    if (!robust_scan_us[size].empty()) {
      report << "Robust mode's stages (its own clock, in the run above): scan median "
             << fixed(percentile(robust_scan_us[size], 50), 1) << " us, stripes "
             << fixed(percentile(robust_stripes_us[size], 50), 1) << " us, grouping "
             << fixed(percentile(robust_grouping_us[size], 50), 1) << " us.\n";
    }
    report << "\n## " << size << ": accuracy (precision / recall / F1)\n\n| look |";
    for (const Peer& peer : peers) report << " " << peer.name << " |";
    report << "\n|---|";
    for (std::size_t p = 0; p < p_count; ++p) report << "---|";
    report << "\n";
    for (fieldline::Look look : all_looks()) {
      report << "| " << look_name(look) << " |";
      for (std::size_t p = 0; p < p_count; ++p) {
        const Score& s = scores[{size, look_name(look), p}];
        report << " " << fixed(s.precision(), 2) << " / " << fixed(s.recall(), 2) << " / " << fixed(s.f1(), 2) << " |";
      }
      report << "\n";
    }
  }
  report << "\n## Real images: TORSO-21 (precision / recall / F1)\n\nThe two bundled TORSO-21 images "
            "(`data/samples`, MIT), scored against their per-pixel line masks by `score_against_mask` (as "
            "`fieldline eval --mask` does); the same parameters as above, robust mode on RGB, the others on grey.\n\n"
         << torso.str();
  report << "\n"
         << kLastSection
         << "\n\nEvery ray pixel is a transition and every cell the rays reach "
            "keeps a point; `collinearity.max_search_points` (default 256) caps the cubic search, so no frame "
            "can take unbounded time. 200 runs over 8 noise frames per size.\n\n"
         << worst.str() << "\nCollinearity search on the kept points of the 320x200 noise frames (400 runs): fast "
         << fixed(percentile(fast_times, 50), 1) << " us median, naive reference "
         << fixed(percentile(reference_times, 50), 1)
         << " us: " << fixed(percentile(reference_times, 50) / percentile(fast_times, 50), 1) << "x faster, results "
         << (identical ? "identical" : "DIFFERENT (a bug)") << ".\n";

  // The sections after the report's own (the randomised suite, ARM64 instruction counts,
  // localization: written by other commands or by hand) are kept: the report replaces the file up
  // to the first heading after its last section.
  std::string kept;
  {
    std::ifstream existing(out_path);
    std::stringstream text;
    text << existing.rdbuf();
    const std::string old = text.str();
    const std::size_t last = old.find(std::string("\n") + kLastSection);
    std::size_t first = last == std::string::npos ? std::string::npos : old.find("\n## ", last + 1);
    // A report without kLastSection (older, or the heading renamed): the sections known to be others'.
    if (last == std::string::npos) {
      for (const char* heading : {"\n## Randomised suite", "\n## ARM64", "\n## Localization"})
        first = std::min(first, old.find(heading));
    }
    if (first != std::string::npos) kept = old.substr(first);
  }
  std::ofstream file(out_path);
  if (!file) {
    std::cerr << "fieldline_compare_peers: " << out_path << ": cannot write\n";
    return 5;
  }
  file << report.str() << kept;
  std::cout << report.str();
  return identical ? 0 : 1;
}
