#include "eval_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <tuple>
#include <utility>

#include <unistd.h>

#include "batch.hpp"
#include "diagnostic.hpp"
#include "exit_codes.hpp"
#include "fieldline/config/camera_files.hpp"
#include "fieldline/config/config_error.hpp"
#include "fieldline/config/detector_config.hpp"
#include "fieldline/config/result_json.hpp"
#include "fieldline/config/scene_files.hpp"
#include "fieldline/config/sequence_files.hpp"
#include "fieldline/config/truth_json.hpp"
#include "fieldline/io/image_file.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/truth/feature_scoring.hpp"
#include "fieldline/truth/localization_scoring.hpp"
#include "fieldline/truth/suite.hpp"
#include "table.hpp"

namespace fieldline::cli {

// The loaders and codecs the commands share with robot code (fieldline::config).
using namespace fieldline::config;

namespace {

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw ConfigError(path + ": cannot open");
  std::vector<nlohmann::json> objects;
  std::string line;
  std::ostringstream all;
  all << file.rdbuf();
  try {
    // One JSON value, or JSON Lines holding exactly one object.
    std::istringstream lines(all.str());
    while (std::getline(lines, line)) {
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      objects.push_back(nlohmann::json::parse(line));
    }
  } catch (const nlohmann::json::exception&) {
    try {
      return nlohmann::json::parse(all.str());
    } catch (const nlohmann::json::exception& error) {
      throw ConfigError(path + ": malformed JSON: " + error.what());
    }
  }
  if (objects.size() != 1) {
    throw ConfigError(path + ": expected one JSON object, found " + std::to_string(objects.size()));
  }
  return objects.front();
}

std::string quote_for_shell(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// Runs the user's detector command on one image; returns its first output line as JSON.
nlohmann::json run_detector_command(const std::string& command_template, const std::string& image) {
  std::string command = command_template;
  const std::size_t at = command.find("{image}");
  if (at == std::string::npos) {
    command += " " + quote_for_shell(image);
  } else {
    command.replace(at, 7, quote_for_shell(image));
  }
  FILE* pipe = ::popen((command + " 2>/dev/null").c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot start the detector command");
  std::string output;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
  const int status = ::pclose(pipe);
  if (status != 0) throw std::runtime_error("the detector command failed on " + image);
  const std::string first = output.substr(0, output.find('\n'));
  try {
    return nlohmann::json::parse(first);
  } catch (const nlohmann::json::exception&) {
    throw std::runtime_error("the detector command printed no JSON for " + image);
  }
}

// What the detector found on one rendered image.
struct Detection {
  std::vector<DetectedSegment> segments;
  FieldFeatures features;  // none from the paper's method
};

// The detector's segments and field features on one rendered image: the built-in detector, or
// the user's command on the image written to `image_dir/name`.
Detection detect_scene(const EvalOptions& options, const DetectorConfig& config, DetectorSet& worker,
                       const Image& image, const std::filesystem::path& image_dir, const std::string& name) {
  Detection found;
  if (!options.command.empty()) {
    const std::filesystem::path path = image_dir / name;
    const auto png = io::encode_png(image.view());
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    const nlohmann::json result = run_detector_command(options.command, path.string());
    found.segments = segments_from_json(result, name);
    found.features = features_from_json(result, name);
    return found;
  }
  if (config.mode == DetectorMode::paper) {
    worker.paper.detect(image.view(), worker.paper_result);
    for (const Segment& seg : worker.paper_result.segments) {
      found.segments.push_back({double(seg.start.x), double(seg.start.y), double(seg.end.x), double(seg.end.y)});
    }
  } else {
    worker.robust.for_size(image.width(), image.height()).detect(image.view(), worker.robust_result);
    for (const RobustSegment& seg : worker.robust_result.segments) {
      found.segments.push_back({seg.start.x, seg.start.y, seg.end.x, seg.end.y});
    }
    found.features = worker.robust_result.features;
  }
  return found;
}

// ---- What both suite runners share: the image folder, the detector's name, the printing. ----

// Where the suite's rendered images go for --cmd: --keep-dir, or a temporary folder removed when
// the run ends (it is made for the built-in detector too, as the runners always did).
class SuiteImageDir {
 public:
  SuiteImageDir() = default;
  SuiteImageDir(const SuiteImageDir&) = delete;
  SuiteImageDir& operator=(const SuiteImageDir&) = delete;
  ~SuiteImageDir() {
    std::error_code ignored;
    if (temporary_) std::filesystem::remove_all(path_, ignored);
  }
  // False, after a one-line error, when the folder cannot be made (e.g. --keep-dir names a file:
  // an output error, not an exception).
  bool create(const std::string& keep_dir, std::ostream& err) {
    path_ = keep_dir.empty()
                ? std::filesystem::temp_directory_path() / ("fieldline-suite-" + std::to_string(::getpid()))
                : std::filesystem::path(keep_dir);
    std::error_code dir_error;
    std::filesystem::create_directories(path_, dir_error);
    if (dir_error || !std::filesystem::is_directory(path_)) {
      report(err) << path_.string() << ": cannot create the image folder"
                  << (dir_error ? ": " + dir_error.message() : std::string());
      return false;
    }
    temporary_ = keep_dir.empty();
    return true;
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  bool temporary_ = false;
};

std::string detector_name(const EvalOptions& options, const DetectorConfig& config) {
  const std::string name = !options.command.empty()
                               ? options.command
                               : std::string("fieldline ") + mode_name(config.mode) + " mode (built in)";
  return options.grey ? name + ", on grey input" : name;
}

// The scene as the detector gets it: rendered (in colour if the suite says so) and, with --grey,
// converted to grey8 by to_grey (BT.601 luma), which is what a grey camera's frame looks like.
Image render_for_detector(const Scene& scene, bool colour, const EvalOptions& options) {
  fieldline::RenderOptions render;
  render.colour = colour;
  Image image = render_scene(scene, render);
  if (!options.grey || image.format() == PixelFormat::grey8) return image;
  Image grey;
  to_grey(image.view(), grey);
  return grey;
}

nlohmann::json rounded_or_null(double value, double unit) {
  return std::isfinite(value) ? nlohmann::json(round_to(value, unit)) : nlohmann::json(nullptr);
}

// Field features (fieldline/truth/feature_scoring.hpp): intersections matched by type within
// 2.5 % of the image width, ellipses (centre circle, corner arcs) by centre and axes. Their
// columns follow a row's own in the markdown table, the CSV and the JSON.
const std::vector<std::string> kFeatureColumns = {
    "true intersections", "found", "precision", "recall", "error (px)",        "wrong type",
    "true ellipses",      "found", "precision", "recall", "centre error (px)", "axis error (px)"};
const std::vector<std::string> kFeatureCsvColumns = {
    "true_intersections",  "detected_intersections", "intersection_precision",
    "intersection_recall", "intersection_error_px",  "wrong_type",
    "true_ellipses",       "detected_ellipses",      "ellipse_precision",
    "ellipse_recall",      "centre_error_px",        "axis_error_px"};

std::vector<std::string> feature_cells(const FeatureScore& f) {
  return {std::to_string(f.true_intersections), std::to_string(f.detected_intersections),
          fixed(f.intersection_precision(), 3), fixed(f.intersection_recall(), 3),
          fixed(f.intersection_error(), 1),     std::to_string(f.wrong_type),
          std::to_string(f.true_ellipses),      std::to_string(f.detected_ellipses),
          fixed(f.ellipse_precision(), 3),      fixed(f.ellipse_recall(), 3),
          fixed(f.centre_error(), 1),           fixed(f.axis_error(), 1)};
}

std::vector<std::string> feature_csv_cells(const FeatureScore& f) {
  return {std::to_string(f.true_intersections),
          std::to_string(f.detected_intersections),
          csv_number(f.intersection_precision(), 1e-4),
          csv_number(f.intersection_recall(), 1e-4),
          csv_number(f.intersection_error(), 0.01),
          std::to_string(f.wrong_type),
          std::to_string(f.true_ellipses),
          std::to_string(f.detected_ellipses),
          csv_number(f.ellipse_precision(), 1e-4),
          csv_number(f.ellipse_recall(), 1e-4),
          csv_number(f.centre_error(), 0.01),
          csv_number(f.axis_error(), 0.01)};
}

nlohmann::json feature_json(const FeatureScore& f) {
  return {{"true_intersections", f.true_intersections},
          {"detected_intersections", f.detected_intersections},
          {"intersection_precision", rounded_or_null(f.intersection_precision(), 1e-4)},
          {"intersection_recall", rounded_or_null(f.intersection_recall(), 1e-4)},
          {"intersection_error_px", rounded_or_null(f.intersection_error(), 0.01)},
          {"wrong_type", f.wrong_type},
          {"true_ellipses", f.true_ellipses},
          {"detected_ellipses", f.detected_ellipses},
          {"ellipse_precision", rounded_or_null(f.ellipse_precision(), 1e-4)},
          {"ellipse_recall", rounded_or_null(f.ellipse_recall(), 1e-4)},
          {"centre_error_px", rounded_or_null(f.centre_error(), 0.01)},
          {"axis_error_px", rounded_or_null(f.axis_error(), 0.01)}};
}

template <typename T>
std::vector<T> joined(std::vector<T> first, const std::vector<T>& second) {
  first.insert(first.end(), second.begin(), second.end());
  return first;
}

// A suite's results in the forms eval prints: the markdown tables of the lines and of the field
// features, the CSV and the JSON rows. Rows are named by their keys (look and size; split, size
// and group): `columns` name them in the markdown tables, `csv_columns` in the CSV and the JSON.
class SuiteTables {
 public:
  SuiteTables(std::string suite, std::string detector, const std::vector<std::string>& columns,
              const std::vector<std::string>& csv_columns)
      : suite_(std::move(suite)),
        detector_(std::move(detector)),
        csv_keys_(csv_columns),
        lines_{joined(columns, {"scenes", "precision", "recall", "F1", "endpoint error (px)", "fragmentation"}), {}},
        features_{joined(joined(columns, {"scenes"}), kFeatureColumns), {}},
        csv_{joined(joined(joined({"suite", "detector"}, csv_columns),
                           {"scenes", "precision", "recall", "f1", "endpoint_error_px", "fragmentation"}),
                    kFeatureCsvColumns),
             {}} {}

  void add(const std::vector<std::string>& keys, int scenes, const Score& score, const FeatureScore& features) {
    const std::vector<std::string> named = joined(keys, {std::to_string(scenes)});
    lines_.rows.push_back(joined(named, {fixed(score.precision(), 3), fixed(score.recall(), 3), fixed(score.f1(), 3),
                                         fixed(score.endpoint_error(), 1), fixed(score.fragmentation(), 2)}));
    features_.rows.push_back(joined(named, feature_cells(features)));
    csv_.rows.push_back(joined(
        joined(joined({suite_, detector_}, named),
               {csv_number(score.precision(), 1e-4), csv_number(score.recall(), 1e-4), csv_number(score.f1(), 1e-4),
                csv_number(score.endpoint_error(), 0.01), csv_number(score.fragmentation(), 1e-4)}),
        feature_csv_cells(features)));
    nlohmann::json entry = score_to_json(score);
    entry["features"] = feature_json(features);
    for (std::size_t k = 0; k < keys.size(); ++k) entry[csv_keys_[k]] = keys[k];
    entry["scenes"] = scenes;
    json_rows_.push_back(entry);
  }

  // As --format asks: one JSON object, the CSV, or the markdown tables (the lines', then the field
  // features') under the suite's and the detector's names.
  void print(const std::string& format, std::ostream& out) const {
    if (format == "json") {
      out << json_text(nlohmann::json{{"suite", suite_}, {"detector", detector_}, {"rows", json_rows_}}) << "\n";
    } else if (format == "csv") {
      write_csv(csv_, out);
    } else {
      // One line whatever the names hold (JSON and CSV quote them themselves).
      out << "suite " << config::without_control_characters(suite_)
          << ", detector: " << config::without_control_characters(detector_) << "\n\n";
      write_markdown(lines_, out);
      out << "\nField features:\n\n";
      write_markdown(features_, out);
    }
  }

 private:
  std::string suite_, detector_;
  std::vector<std::string> csv_keys_;
  Table lines_, features_, csv_;
  nlohmann::json json_rows_ = nlohmann::json::array();
};

// ---- eval --suite with splits: presets and randomised scenes, per split, family and size. --

// Rows for the extremes of what every randomised scene draws (camera, line width), in the
// order they are printed.
const std::vector<std::string>& camera_group_names() {
  static const std::vector<std::string> names = {
      "camera height < 0.5 m", "camera height > 1.0 m", "camera pitch > 35 deg", "camera pitch < 15 deg",
      "camera hfov > 100 deg", "camera hfov < 65 deg",  "line width > 10 cm",    "line width < 6.5 cm"};
  return names;
}

std::vector<std::string> camera_groups(const SceneVariation& v) {
  const double height = v.value("camera", "height_m"), pitch = v.value("camera", "pitch_deg");
  const double fov = v.value("camera", "hfov_deg"), width = v.value("line_width", "width_m");
  const bool in[] = {height<0.5, height> 1.0, pitch > 35, pitch<15, fov> 100, fov<65, width> 0.10, width < 0.065};
  std::vector<std::string> groups;
  for (std::size_t i = 0; i < camera_group_names().size(); ++i) {
    if (in[i]) groups.push_back(camera_group_names()[i]);
  }
  return groups;
}

// One scene to render and score at every size: a preset look's scene or a randomised one.
struct SplitTask {
  std::size_t split = 0;
  int look = -1;  // index into suite.looks for a preset, -1 for a randomised scene
  int index = 0;  // preset: scene number in the split; randomised: offset from the split's first seed
  std::uint64_t seed = 0;
};

int run_split_suite(const EvalOptions& options, const SuiteSpec& suite, const FieldModel& field,
                    const PinholeCamera& base, const DetectorConfig& config, std::ostream& out, std::ostream& err) {
  SuiteImageDir image_dir;
  if (!image_dir.create(options.keep_dir, err)) return kExitOutput;
  const std::string detector = detector_name(options, config);
  std::vector<SplitTask> tasks;
  for (std::size_t sp = 0; sp < suite.splits.size(); ++sp) {
    const SuiteSplit& split = suite.splits[sp];
    for (std::size_t l = 0; l < suite.looks.size(); ++l) {
      for (int i = 0; i < suite.scenes_per_look; ++i) {
        tasks.push_back(
            {sp, static_cast<int>(l), i, suite_scene_seed(split.first_seed, static_cast<int>(suite.looks[l]), i)});
      }
    }
    for (std::uint64_t seed = split.first_seed; seed <= split.last_seed; ++seed) {
      tasks.push_back({sp, -1, static_cast<int>(seed - split.first_seed), seed});
    }
  }
  struct SceneScores {
    std::vector<std::optional<Score>> by_size;  // none: the detector failed on it
    std::vector<FeatureScore> features_by_size;
    std::vector<std::string> groups;  // the rows the scene counts in (besides "overall")
    std::string messages;
  };
  const auto make_worker = [&] {
    return std::make_unique<DetectorSet>(config.paper, config.robust, options.camera_widths ? &base : nullptr);
  };
  const auto score_scene = [&](std::unique_ptr<DetectorSet>& worker, std::size_t t) {
    const SplitTask task = tasks[t];
    SceneScores scores;
    // Plain ints, not a structured binding: clang-14 refuses to capture those in a lambda.
    const int w0 = suite.sizes.front().first, h0 = suite.sizes.front().second;
    std::string kind = "random";
    const auto choose = [&]() -> SuiteScene {
      if (task.look >= 0) {
        const Look look = suite.looks[static_cast<std::size_t>(task.look)];
        kind = look_name(look);
        scores.groups = {"preset " + kind, "presets (all)"};
        return random_scene(field, base.resized(w0, h0), look, task.seed, suite.min_visible_line_px);
      }
      const SceneVariation variation = draw_variation(suite.variation, task.seed);
      SuiteScene drawn = random_varied_scene(field, variation, w0, h0, task.seed, suite.min_visible_line_px);
      scores.groups = {"randomised (all)"};
      for (const std::string& name : drawn.scene.variation->applied_names(suite.variation)) {
        scores.groups.push_back("family " + name);
      }
      // The camera and the line width are drawn for every scene: rows for their extremes.
      for (const std::string& name : camera_groups(*drawn.scene.variation)) scores.groups.push_back(name);
      return drawn;
    };
    const SuiteScene chosen = choose();
    for (std::size_t s = 0; s < suite.sizes.size(); ++s) {
      const auto [w, h] = suite.sizes[s];
      Scene scene = chosen.scene;
      scene.camera = task.look >= 0 ? base.resized(w, h) : variation_camera(*scene.variation, w, h);
      const GroundTruth truth = s == 0 ? chosen.truth : ground_truth(scene);
      const Image image = render_for_detector(scene, suite.colour, options);
      const std::string name = suite.splits[task.split].name + "_" + kind + "_" + std::to_string(w) + "x" +
                               std::to_string(h) + "_" + std::to_string(task.seed) + ".png";
      try {
        const Detection found = detect_scene(options, config, *worker, image, image_dir.path(), name);
        const Score score = score_segments(truth, found.segments);
        scores.features_by_size.push_back(score_features(truth, found.features));
        scores.by_size.emplace_back(score);
      } catch (const std::exception& error) {
        scores.messages += diagnostic_line(options.suite + ": " + name + ": " + error.what());
        scores.by_size.emplace_back();
        scores.features_by_size.emplace_back();
      }
    }
    return scores;
  };
  struct Row {
    Score score;
    FeatureScore features;
    int scenes = 0;
  };
  std::map<std::tuple<std::size_t, std::size_t, std::string>, Row> rows;  // (split, size, group)
  std::vector<std::string> group_order;
  int failures = 0;
  install_interrupt_handlers();
  std::size_t done = 0;
  {
    Progress progress("eval " + suite.name + ": " + detector, tasks.size(), options.quiet);
    done = run_in_order(tasks.size(), worker_count(options.jobs), make_worker, score_scene,
                        [&](std::size_t t, SceneScores scores) {
                          progress.advance();
                          err << scores.messages;
                          std::vector<std::string> groups = scores.groups;
                          groups.push_back("overall");
                          for (std::size_t s = 0; s < scores.by_size.size(); ++s) {
                            if (!scores.by_size[s]) {
                              ++failures;
                              continue;
                            }
                            for (const std::string& group : groups) {
                              Row& row = rows[{tasks[t].split, s, group}];
                              row.score += *scores.by_size[s];
                              row.features += scores.features_by_size[s];
                              ++row.scenes;
                            }
                          }
                          return true;
                        });
  }
  if (done < tasks.size() && interrupted()) {
    report(err) << "interrupted after " << done << " of " << tasks.size() << " scenes; no table (it would be partial)";
    return kExitInterrupted;
  }
  // Rows in a fixed order: presets, randomised, families (table order), overall.
  std::vector<std::string> order;
  for (Look look : suite.looks) order.push_back(std::string("preset ") + look_name(look));
  order.push_back("presets (all)");
  order.push_back("randomised (all)");
  for (const VariationFamilyInfo& family : variation_families()) {
    order.push_back(std::string("family ") + family.name);
    if (std::string(family.name) == "robots") order.push_back("family white_robots");
  }
  order.insert(order.end(), camera_group_names().begin(), camera_group_names().end());
  order.push_back("overall");
  SuiteTables tables(suite.name, detector, {"split", "size", "scenes of"}, {"split", "size", "group"});
  for (std::size_t sp = 0; sp < suite.splits.size(); ++sp) {
    for (std::size_t s = 0; s < suite.sizes.size(); ++s) {
      const std::string size = std::to_string(suite.sizes[s].first) + "x" + std::to_string(suite.sizes[s].second);
      for (const std::string& group : order) {
        const auto found = rows.find({sp, s, group});
        if (found == rows.end()) continue;
        const Row& row = found->second;
        tables.add({suite.splits[sp].name, size, group}, row.scenes, row.score, row.features);
      }
    }
  }
  tables.print(options.format, out);
  return failures > 0 ? kExitInput : kExitOk;
}

int run_suite(const EvalOptions& options, const ParamFlags& flags, std::ostream& out, std::ostream& err) {
  SuiteSpec suite;
  FieldModel field;
  DetectorConfig config;
  try {
    suite = load_suite(options.suite);
    field = load_field(suite.field);
    config = effective_params(flags);
  } catch (const ConfigError& error) {
    report(err) << error.what();
    return kExitUsage;
  }
  PinholeCamera base(PinholeIntrinsics{}, CameraMount{});
  try {
    base = load_pinhole_camera(suite.camera);
  } catch (const ConfigError& error) {
    report(err) << error.what();
    return kExitUsage;
  }
  if (!suite.splits.empty()) return run_split_suite(options, suite, field, base, config, out, err);
  SuiteImageDir image_dir;
  if (!image_dir.create(options.keep_dir, err)) return kExitOutput;
  const std::string detector = detector_name(options, config);
  struct Row {
    Score score;
    FeatureScore features;
    int scenes = 0;
  };
  std::map<std::pair<int, int>, Row> rows;  // (size index, look index)
  int failures = 0;
  // One scene (a look and an index) at every size per task; one DetectorSet per thread.
  struct SceneScores {
    std::vector<std::optional<Score>> by_size;  // none: the detector failed on it
    std::vector<FeatureScore> features_by_size;
    std::string messages;
  };
  const std::size_t scenes = suite.looks.size() * static_cast<std::size_t>(suite.scenes_per_look);
  const auto make_worker = [&] {
    return std::make_unique<DetectorSet>(config.paper, config.robust, options.camera_widths ? &base : nullptr);
  };
  const auto score_scene = [&](std::unique_ptr<DetectorSet>& worker, std::size_t task) {
    SceneScores scores;
    const std::size_t l = task / static_cast<std::size_t>(suite.scenes_per_look);
    const int i = static_cast<int>(task % static_cast<std::size_t>(suite.scenes_per_look));
    const Look look = suite.looks[l];
    const std::uint64_t seed = suite_scene_seed(suite.seed, static_cast<int>(look), i);
    // The pose is chosen at the first size and kept for the others, so sizes compare like for like.
    const auto [w0, h0] = suite.sizes.front();
    const SuiteScene chosen = random_scene(field, base.resized(w0, h0), look, seed, suite.min_visible_line_px);
    for (std::size_t s = 0; s < suite.sizes.size(); ++s) {
      const auto [w, h] = suite.sizes[s];
      Scene scene = chosen.scene;
      scene.camera = base.resized(w, h);
      const GroundTruth truth = s == 0 ? chosen.truth : ground_truth(scene);
      const Image image = render_for_detector(scene, suite.colour, options);
      const std::string name = std::string(look_name(look)) + "_" + std::to_string(w) + "x" + std::to_string(h) + "_" +
                               std::to_string(1000 + i).substr(1) + ".png";
      Detection found;
      try {
        found = detect_scene(options, config, *worker, image, image_dir.path(), name);
      } catch (const std::exception& error) {
        scores.messages += diagnostic_line(options.suite + ": " + look_name(look) + " scene " + std::to_string(i) +
                                           ": " + error.what());
        scores.by_size.emplace_back();
        scores.features_by_size.emplace_back();
        continue;
      }
      scores.by_size.emplace_back(score_segments(truth, found.segments));
      scores.features_by_size.push_back(score_features(truth, found.features));
    }
    return scores;
  };
  install_interrupt_handlers();
  // Scores are added in scene order whatever the thread count, so the table is the same for any -j.
  std::size_t done = 0;
  {
    Progress progress("eval " + suite.name + ": " + detector, scenes, options.quiet);
    done = run_in_order(scenes, worker_count(options.jobs), make_worker, score_scene,
                        [&](std::size_t task, SceneScores scores) {
                          progress.advance();
                          err << scores.messages;
                          const int l = static_cast<int>(task / static_cast<std::size_t>(suite.scenes_per_look));
                          for (std::size_t s = 0; s < scores.by_size.size(); ++s) {
                            if (!scores.by_size[s]) {
                              ++failures;
                              continue;
                            }
                            Row& row = rows[{static_cast<int>(s), l}];
                            row.score += *scores.by_size[s];
                            row.features += scores.features_by_size[s];
                            ++row.scenes;
                          }
                          return true;
                        });
  }
  if (done < scenes && interrupted()) {
    report(err) << "interrupted after " << done << " of " << scenes << " scenes; no table (it would be partial)";
    return kExitInterrupted;
  }

  // No times here: each frame runs cold, right after its scene was rendered. Speed is measured by
  // the benchmarks (bench/), in interleaved runs.
  SuiteTables tables(suite.name, detector, {"look", "size"}, {"look", "size"});
  for (std::size_t s = 0; s < suite.sizes.size(); ++s) {
    for (std::size_t l = 0; l < suite.looks.size(); ++l) {
      const Row& row = rows[{static_cast<int>(s), static_cast<int>(l)}];
      const std::string size = std::to_string(suite.sizes[s].first) + "x" + std::to_string(suite.sizes[s].second);
      tables.add({look_name(suite.looks[l]), size}, row.scenes, row.score, row.features);
    }
  }
  tables.print(options.format, out);
  return failures > 0 ? kExitInput : kExitOk;
}

// ---- eval --localization: a localizer's NDJSON against a sequence's true poses. ----------

// The true poses of a sequence, by frame (every step must have one), and its kidnaps.
struct SequenceTruth {
  std::vector<RobotPose> poses;
  std::vector<std::string> images;  // by frame, as resolved by load_sequence_file
  std::vector<int> kidnap_frames;
};

SequenceTruth load_sequence_truth(const std::string& path) {
  const SequenceFile file = load_sequence_file(path);
  SequenceTruth sequence;
  for (const SequenceStep& step : file.steps) {
    if (!step.pose) throw ConfigError(path + ": step " + std::to_string(step.frame) + ": needs a 'pose'");
    sequence.poses.push_back(*step.pose);
    sequence.images.push_back(step.image);
  }
  sequence.kidnap_frames = file.kidnap_frames;
  return sequence;
}

// The estimates of a `fieldline localize` NDJSON file, by frame: a line with "error" (or a frame
// without a line) has none. Lines are matched to frames by "frame", or else by "image" (as written
// in the sequence, or its file name).
std::vector<std::optional<RobotPose>> load_localization_results(const std::string& path,
                                                                const SequenceTruth& sequence) {
  std::ifstream file(path);
  if (!file) throw ConfigError(path + ": cannot open");
  std::map<std::string, int> by_image;
  for (std::size_t i = 0; i < sequence.images.size(); ++i) {
    if (sequence.images[i].empty()) continue;
    by_image.emplace(sequence.images[i], static_cast<int>(i));
    by_image.emplace(std::filesystem::path(sequence.images[i]).filename().string(), static_cast<int>(i));
  }
  const int frames = static_cast<int>(sequence.poses.size());
  std::vector<std::optional<RobotPose>> estimates(sequence.poses.size());
  std::vector<int> seen_on_line(sequence.poses.size(), 0);
  std::string text;
  for (int number = 1; std::getline(file, text); ++number) {
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = path + ":" + std::to_string(number);
    nlohmann::json line;
    try {
      line = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& error) {
      throw ConfigError(where + ": not JSON: " + error.what());
    }
    if (!line.is_object()) throw ConfigError(where + ": expected a JSON object");
    int frame = -1;
    if (line.contains("frame")) {
      if (!line["frame"].is_number_integer()) throw ConfigError(where + ": 'frame' must be an integer");
      const long long value = line["frame"].get<long long>();
      if (value < 0 || value >= frames) {
        throw ConfigError(where + ": frame " + std::to_string(value) + " is outside the sequence's frames 0 to " +
                          std::to_string(frames - 1));
      }
      frame = static_cast<int>(value);
    } else if (line.contains("image")) {
      if (!line["image"].is_string()) throw ConfigError(where + ": 'image' must be a string");
      const std::string image = line["image"].get<std::string>();
      auto found = by_image.find(image);
      if (found == by_image.end()) found = by_image.find(std::filesystem::path(image).filename().string());
      if (found == by_image.end()) throw ConfigError(where + ": image '" + image + "' is not in the sequence");
      frame = found->second;
    } else {
      throw ConfigError(where + ": needs a 'frame' or an 'image'");
    }
    int& first = seen_on_line[static_cast<std::size_t>(frame)];
    if (first != 0) {
      throw ConfigError(where + ": frame " + std::to_string(frame) + " again (first on line " + std::to_string(first) +
                        ")");
    }
    first = number;
    if (line.contains("error")) {
      if (!line["error"].is_string()) throw ConfigError(where + ": 'error' must be a string");
      continue;
    }
    if (!line.contains("pose")) throw ConfigError(where + ": needs a 'pose' (or an 'error')");
    if (line["pose"].is_null()) continue;  // the localizer had no pose yet
    estimates[static_cast<std::size_t>(frame)] = pose_from_json(line["pose"], where);
  }
  if (file.bad()) throw ConfigError(path + ": cannot read");
  return estimates;
}

// Errors to 0.1 mm and 0.001 degree, shares to 4 digits.
nlohmann::json finite_or_null(double value) {
  return std::isfinite(value) ? nlohmann::json(round_to(value, 1e-4)) : nlohmann::json(nullptr);
}

int run_localization(const EvalOptions& options, std::ostream& out, std::ostream& err) {
  if (options.localization.empty() || options.sequence.empty()) {
    report(err) << "eval --localization needs both --localization RESULT.ndjson and --sequence DIR/sequence.json";
    return kExitUsage;
  }
  LocalizationScoreParams params;
  LocalizationScore score;
  try {
    const SequenceTruth sequence = load_sequence_truth(options.sequence);
    const auto estimates = load_localization_results(options.localization, sequence);
    score = score_localization(sequence.poses, estimates, sequence.kidnap_frames, params);
  } catch (const ConfigError& error) {
    report(err) << error.what();
    return kExitUsage;
  }
  if (options.format == "json") {
    nlohmann::json kidnaps = nlohmann::json::array();
    for (const KidnapRecovery& k : score.kidnaps) {
      kidnaps.push_back({{"frame", k.frame},
                         {"recovered", k.frames_to_recover.has_value()},
                         {"frames_to_recover",
                          k.frames_to_recover ? nlohmann::json(*k.frames_to_recover) : nlohmann::json(nullptr)}});
    }
    const nlohmann::json worst = score.worst
                                     ? nlohmann::json{{"frame", score.worst->frame},
                                                      {"position_error_m", finite_or_null(score.worst->position_error)},
                                                      {"heading_error_deg", finite_or_null(score.worst->heading_error)}}
                                     : nlohmann::json(nullptr);
    out << nlohmann::json{{"result", options.localization},
                          {"sequence", options.sequence},
                          {"frames", score.frames},
                          {"estimated", score.estimated},
                          {"without_estimate", score.without_estimate},
                          {"position_error_m",
                           {{"median", finite_or_null(score.median_position_error)},
                            {"p95", finite_or_null(score.p95_position_error)}}},
                          {"heading_error_deg",
                           {{"median", finite_or_null(score.median_heading_error)},
                            {"p95", finite_or_null(score.p95_heading_error)}}},
                          {"worst", worst},
                          {"off_threshold_m", params.off_threshold},
                          {"off_frames", score.off_frames},
                          {"off_share", finite_or_null(score.off_share)},
                          {"recovery_hold_frames", params.recovery_hold},
                          {"kidnaps", kidnaps},
                          {"tracking",
                           {{"frames", score.tracked_frames},
                            {"position_error_m",
                             {{"median", finite_or_null(score.tracked_median_position_error)},
                              {"p95", finite_or_null(score.tracked_p95_position_error)}}},
                            {"heading_error_deg",
                             {{"median", finite_or_null(score.tracked_median_heading_error)},
                              {"p95", finite_or_null(score.tracked_p95_heading_error)}}}}}}
               .dump()
        << "\n";
    return kExitOk;
  }
  if (options.format == "csv") {
    // One row: the summary. The kidnaps' own rows are in the table and JSON forms.
    int recovered = 0;
    for (const KidnapRecovery& k : score.kidnaps) recovered += k.frames_to_recover.has_value();
    Table table{
        {"result", "sequence", "frames", "estimated", "without_estimate", "median_position_error_m",
         "p95_position_error_m", "median_heading_error_deg", "p95_heading_error_deg", "off_share", "kidnaps",
         "kidnaps_recovered", "tracked_median_position_error_m", "tracked_p95_position_error_m"},
        {{options.localization, options.sequence, std::to_string(score.frames), std::to_string(score.estimated),
          std::to_string(score.without_estimate), csv_number(score.median_position_error, 1e-4),
          csv_number(score.p95_position_error, 1e-4), csv_number(score.median_heading_error, 1e-4),
          csv_number(score.p95_heading_error, 1e-4), csv_number(score.off_share, 1e-4),
          std::to_string(score.kidnaps.size()), std::to_string(recovered),
          csv_number(score.tracked_median_position_error, 1e-4), csv_number(score.tracked_p95_position_error, 1e-4)}}};
    write_csv(table, out);
    return kExitOk;
  }
  const std::string threshold = fixed(params.off_threshold, 1);
  out << "localization: " << options.localization << " against " << options.sequence << "\n\n";
  out << "| frames | estimated | without estimate | median position error (m) | p95 position error (m) | "
         "median heading error (deg) | p95 heading error (deg) | off > "
      << threshold << " m or without estimate |\n";
  out << "|---|---|---|---|---|---|---|---|\n";
  out << "| " << score.frames << " | " << score.estimated << " | " << score.without_estimate << " | "
      << fixed(score.median_position_error, 3) << " | " << fixed(score.p95_position_error, 3) << " | "
      << fixed(score.median_heading_error, 2) << " | " << fixed(score.p95_heading_error, 2) << " | "
      << fixed(100 * score.off_share, 1) << " % (" << score.off_frames << ") |\n\n";
  if (score.worst) {
    out << "worst frame: " << score.worst->frame << " (position error " << fixed(score.worst->position_error, 3)
        << " m, heading error " << fixed(score.worst->heading_error, 2) << " deg)\n";
  } else {
    out << "worst frame: - (no estimates)\n";
  }
  if (score.kidnaps.empty()) {
    out << "kidnaps: none\n";
    return kExitOk;
  }
  out << "tracking, without the frames from each kidnap to its recovery (" << score.tracked_frames
      << " frames): position error median " << fixed(score.tracked_median_position_error, 3) << " m, p95 "
      << fixed(score.tracked_p95_position_error, 3) << " m; heading error median "
      << fixed(score.tracked_median_heading_error, 2) << " deg, p95 " << fixed(score.tracked_p95_heading_error, 2)
      << " deg\n";
  out << "\n| kidnap frame | frames to recover (within " << threshold << " m for " << params.recovery_hold
      << " frames) |\n|---|---|\n";
  for (const KidnapRecovery& k : score.kidnaps) {
    out << "| " << k.frame << " | " << (k.frames_to_recover ? std::to_string(*k.frames_to_recover) : "not recovered")
        << " |\n";
  }
  return kExitOk;
}

}  // namespace

void add_eval_options(CLI::App& command, EvalOptions& o, ParamFlags& flags) {
  command.add_option("--truth", o.truth, "ground-truth JSON written by fieldline render");
  command.add_option("--mask", o.mask, "per-pixel label mask (TORSO-21 format: 0 outside, line value, field)");
  command.add_option("--line-value", o.line_value, "mask value of line pixels (127)")->check(CLI::Range(0, 255));
  command.add_option("--detections", o.detections, "JSON written by fieldline detect (one image)");
  command.add_option("--suite", o.suite, "suite YAML (bench/standard_suite.yaml): render, detect and score");
  command.add_option("--cmd", o.command,
                     "detector command for --suite, {image} replaced by the image path; prints detect's JSON "
                     "(default: the built-in detector, robust mode unless --mode paper, with the parameter flags)");
  command.add_option("--localization", o.localization,
                     "NDJSON written by fieldline localize, scored against --sequence: median and 95th-percentile "
                     "position and heading error, the worst frame, the share of frames more than 0.3 m off (frames "
                     "without an estimate count as off), and per kidnap the frames from the kidnap until the "
                     "estimate is within 0.3 m and stays there for 10 consecutive frames");
  command.add_option("--sequence", o.sequence,
                     "sequence.json written by fieldline render --sequence (with --localization)");
  command
      .add_option("--format", o.format,
                  "output: table (markdown, the detector named above it), csv (a header row, one row per look "
                  "and size; for --localization the summary row) or json (--truth/--mask always print JSON, or "
                  "csv when asked)")
      ->check(CLI::IsMember({"table", "json", "csv"}));
  command.add_option("--keep-dir", o.keep_dir, "keep the suite's rendered images here (with --cmd)");
  command
      .add_option("-j,--jobs", o.jobs,
                  "--suite: worker threads, one detector each (0 = every core, the default); the same table for any")
      ->check(CLI::Range(0, 256));
  command.add_flag("--quiet", o.quiet, "--suite: no progress line on stderr (none when stderr is not a terminal)");
  command.add_flag("--grey", o.grey,
                   "--suite: convert each rendered scene to grey (BT.601 luma) before the detector sees it");
  command.add_flag("--camera-widths", o.camera_widths,
                   "robust mode: take the expected line widths from the suite's camera model");
  add_param_flags(command, flags);
}

int run_eval(const EvalOptions& o, const ParamFlags& flags, std::ostream& out, std::ostream& err) {
  // A flag that only a suite reads is a mistake elsewhere, not something to ignore silently.
  for (const auto& [given, flag] : {std::pair{o.grey, "--grey"},
                                    {o.camera_widths, "--camera-widths"},
                                    {!o.keep_dir.empty(), "--keep-dir"},
                                    {!o.command.empty(), "--cmd"}}) {
    if (given && o.suite.empty()) {
      report(err) << flag << " is for eval --suite only";
      return kExitUsage;
    }
  }
  if (!o.localization.empty() || !o.sequence.empty()) {
    if (!o.truth.empty() || !o.mask.empty() || !o.suite.empty()) {
      report(err) << "eval needs exactly one of --truth, --mask, --suite or --localization";
      return kExitUsage;
    }
    return run_localization(o, out, err);
  }
  const int modes = !o.truth.empty() + !o.mask.empty() + !o.suite.empty();
  if (modes != 1) {
    report(err) << "eval needs exactly one of --truth, --mask or --suite";
    return kExitUsage;
  }
  if (!o.suite.empty()) return run_suite(o, flags, out, err);
  if (o.detections.empty()) {
    report(err) << "eval --truth/--mask needs --detections";
    return kExitUsage;
  }
  try {
    const std::vector<DetectedSegment> segments = segments_from_json(read_json_file(o.detections), o.detections);
    Score score;
    if (!o.truth.empty()) {
      score = score_segments(truth_from_json(read_json_file(o.truth), o.truth), segments);
    } else {
      Image mask;
      try {
        mask = io::read_image(o.mask);
      } catch (const io::ImageFileError& error) {
        report(err) << o.mask << ": " << error.what();
        return kExitInput;
      }
      Image grey;
      to_grey(mask.view(), grey);
      try {
        score = score_against_mask(mask_truth(grey.view(), o.line_value), segments);
      } catch (const std::invalid_argument& error) {
        report(err) << o.mask << ": " << error.what();
        return kExitInput;
      }
    }
    if (o.format == "csv") {
      write_csv({{"detections", "precision", "recall", "f1", "endpoint_error_px", "fragmentation", "segments"},
                 {{o.detections, csv_number(score.precision(), 1e-4), csv_number(score.recall(), 1e-4),
                   csv_number(score.f1(), 1e-4), csv_number(score.endpoint_error(), 0.01),
                   csv_number(score.fragmentation(), 1e-4), std::to_string(score.segments)}}},
                out);
    } else {
      out << json_text(score_to_json(score)) << "\n";
    }
    return kExitOk;
  } catch (const ConfigError& error) {
    report(err) << error.what();
    return kExitInput;
  }
}

}  // namespace fieldline::cli
