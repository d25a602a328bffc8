#include "bench_support.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <thread>

#include "fieldline/config/camera_files.hpp"
#include "fieldline/config/scene_files.hpp"
#include "fieldline/config/truth_json.hpp"
#include "fieldline/truth/suite.hpp"

namespace fieldline::bench {

std::vector<BenchImage> suite_images(const std::string& suite_path, int scenes_per_look,
                                     std::vector<std::pair<int, int>> sizes) {
  const config::SuiteSpec suite = config::load_suite(suite_path);
  const FieldModel field = config::load_field(suite.field);
  const PinholeCamera base = config::load_pinhole_camera(suite.camera);
  if (sizes.empty()) sizes = suite.sizes;
  struct Job {
    Look look;
    int index;
  };
  std::vector<Job> jobs;
  for (Look look : suite.looks)
    for (int i = 0; i < scenes_per_look; ++i) jobs.push_back({look, i});
  std::vector<std::vector<BenchImage>> rendered(jobs.size());
  const auto work = [&](std::size_t first, std::size_t step) {
    for (std::size_t j = first; j < jobs.size(); j += step) {
      const Job& job = jobs[j];
      const std::uint64_t seed = suite_scene_seed(suite.seed, static_cast<int>(job.look), job.index);
      // As in `fieldline eval --suite`: the pose is chosen at the suite's first size.
      const auto [w0, h0] = suite.sizes.front();
      const SuiteScene chosen = random_scene(field, base.resized(w0, h0), job.look, seed, suite.min_visible_line_px);
      for (const auto& [w, h] : sizes) {
        Scene scene = chosen.scene;
        scene.camera = base.resized(w, h);
        BenchImage image;
        image.look = job.look;
        image.width = w;
        image.height = h;
        image.truth = ground_truth(scene);
        image.colour = render_scene(scene);
        to_grey(image.colour.view(), image.grey);
        rendered[j].push_back(std::move(image));
      }
    }
  };
  const std::size_t threads = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(work, t, threads);
  work(0, threads);
  for (std::thread& thread : pool) thread.join();
  std::vector<BenchImage> images;
  for (std::size_t s = 0; s < sizes.size(); ++s)
    for (auto& per_job : rendered) images.push_back(std::move(per_job[s]));
  return images;
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return std::nan("");
  std::sort(values.begin(), values.end());
  const std::size_t rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(values.size())));
  return values[std::min(values.size() - 1, rank == 0 ? 0 : rank - 1)];
}

std::string machine_description() {
  std::string model = "unknown CPU";
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  }
  return model + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores, " +
#if defined(__clang__)
         "clang " __clang_version__;
#elif defined(__GNUC__)
         "g++ " __VERSION__;
#else
         "unknown compiler";
#endif
}

}  // namespace fieldline::bench
