// Time to render one scene (render_scene, the image only; the pose search and the truth not
// included): randomised scenes of a suite's tuning split, and the five looks, at 640x480 and
// 320x200. Single-threaded; medians and 90th percentiles over the scenes.
//
//   build/bench/fieldline_bench_render [--suite bench/randomised_suite.yaml] [--scenes 40]

#include <chrono>
#include <cstring>
#include <iomanip>
#include <iostream>

#include "bench_support.hpp"
#include "fieldline/config/camera_files.hpp"
#include "fieldline/config/scene_files.hpp"
#include "fieldline/truth/suite.hpp"

int main(int argc, char** argv) {
  using namespace fieldline;
  std::string suite_path = FIELDLINE_RANDOMISED_SUITE;
  int scenes = 40;
  for (int a = 1; a < argc; ++a) {
    if (std::strcmp(argv[a], "--suite") == 0 && a + 1 < argc) {
      suite_path = argv[++a];
    } else if (std::strcmp(argv[a], "--scenes") == 0 && a + 1 < argc) {
      scenes = std::max(1, std::atoi(argv[++a]));
    } else {
      std::cerr << "usage: fieldline_bench_render [--suite FILE] [--scenes N]\n";
      return 2;
    }
  }
  const config::SuiteSpec suite = config::load_suite(suite_path);
  const FieldModel field = config::load_field(suite.field);
  const PinholeCamera base = config::load_pinhole_camera(suite.camera);
  const auto time_ms = [](const Scene& scene) {
    const auto start = std::chrono::steady_clock::now();
    const Image image = render_scene(scene);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return image.width() > 0 ? ms : -1;
  };
  std::cout << "| scenes | size | scenes rendered | median (ms) | p90 (ms) |\n|---|---|---|---|---|\n";
  for (const auto& [w, h] : {std::pair{640, 480}, std::pair{320, 200}}) {
    std::vector<double> randomised, presets;
    for (int i = 0; i < scenes; ++i) {
      const std::uint64_t seed = suite.splits.front().first_seed + static_cast<std::uint64_t>(i);
      const SuiteScene s =
          random_varied_scene(field, draw_variation(suite.variation, seed), w, h, seed, suite.min_visible_line_px);
      randomised.push_back(time_ms(s.scene));
      const Look look = all_looks()[static_cast<std::size_t>(i) % all_looks().size()];
      presets.push_back(time_ms(random_scene(field, base.resized(w, h), look, seed, suite.min_visible_line_px).scene));
    }
    for (const auto& [name, times] : {std::pair{"randomised", randomised}, std::pair{"the five looks", presets}}) {
      std::cout << "| " << name << " | " << w << "x" << h << " | " << times.size() << " | " << std::fixed
                << std::setprecision(1) << bench::percentile(times, 50) << " | " << bench::percentile(times, 90)
                << " |\n";
    }
  }
  return 0;
}
