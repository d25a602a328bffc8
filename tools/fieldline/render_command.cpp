#include "render_command.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "batch.hpp"
#include "diagnostic.hpp"
#include "exit_codes.hpp"
#include "fieldline/config/camera_files.hpp"
#include "fieldline/config/detector_config.hpp"
#include "fieldline/config/result_json.hpp"
#include "fieldline/config/scene_files.hpp"
#include "fieldline/config/sequence_files.hpp"
#include "fieldline/config/truth_json.hpp"
#include "fieldline/io/image_file.hpp"
#include "fieldline/truth/suite.hpp"
#include "fieldline/truth/trajectory.hpp"

namespace fieldline::cli {

// The loaders and codecs the commands share with robot code (fieldline::config).
using namespace fieldline::config;

namespace {

void write_bytes(const std::filesystem::path& path, std::string_view bytes) {
  const std::filesystem::path temporary = path.string() + ".partial";
  {
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!file.flush()) throw std::runtime_error(path.string() + ": cannot write");
  }
  std::filesystem::rename(temporary, path);
}

std::string_view as_bytes(const std::vector<std::uint8_t>& bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

// A scene rendered and encoded on a worker thread, written by the calling thread in order.
struct RenderedScene {
  std::string name;
  std::vector<std::uint8_t> png;  // from the PNG buffers, given back once written
  std::string truth_json;
};

using PngBuffers = BufferPool<std::vector<std::uint8_t>>;

RenderedScene render_to_files(const std::string& name, const Scene& scene, const GroundTruth& truth, bool colour,
                              int supersampling, const std::string& field, PngBuffers& png_buffers) {
  fieldline::RenderOptions render;
  render.colour = colour;
  render.supersampling = supersampling;
  const Image image = render_scene(scene, render);
  RenderedScene rendered{name, png_buffers.take(), json_text(scene_to_json(scene, truth, name + ".png", field)) + "\n"};
  io::encode_png(image.view(), rendered.png);
  return rendered;
}

// Writes NAME.png and NAME.truth.json, then gives the PNG buffer back; returns the image path.
std::string write_scene(const std::filesystem::path& dir, RenderedScene& rendered, PngBuffers& png_buffers) {
  const std::filesystem::path image_path = dir / (rendered.name + ".png");
  write_bytes(image_path, as_bytes(rendered.png));
  write_bytes(dir / (rendered.name + ".truth.json"), rendered.truth_json);
  png_buffers.give(std::move(rendered.png));
  return image_path.string();
}

// The library's defaults, with the command's flags.
TrajectoryParams trajectory_params(const RenderCommandOptions& o) {
  TrajectoryParams params;
  params.frame_rate = o.fps;
  params.max_speed = o.max_speed;
  params.kidnap_frames = o.kidnap_at;
  params.kidnap_to_own_half = o.kidnap_own_half;
  std::sort(params.kidnap_frames.begin(), params.kidnap_frames.end());
  return params;
}

// The flag behind a trajectory parameter's error message.
std::string trajectory_flag(const std::string& message) {
  if (message.rfind("frame_rate", 0) == 0) return "--fps";
  if (message.rfind("max_speed", 0) == 0) return "--max-speed";
  if (message.rfind("kidnap", 0) == 0) return "--kidnap-at";
  return "--sequence";
}

// A rendered trajectory: an image and a truth file per frame, and sequence.json with the true
// poses, the noisy odometry and the noise model. Frames are rendered on `threads` threads and
// written in order; an interruption leaves the frames written so far and no sequence.json (a
// sequence without its last frames is not the sequence that was asked for). Returns the frames written.
std::size_t write_sequence(const RenderCommandOptions& o, const std::filesystem::path& dir, const FieldModel& field,
                           const PinholeCamera& camera, Look look, const std::vector<TrajectoryStep>& trajectory,
                           std::ostream& out) {
  const TrajectoryParams params = trajectory_params(o);
  SequenceFile sequence;
  sequence.field = o.field;
  sequence.frame_rate = params.frame_rate;
  sequence.camera = camera;
  sequence.odometry_noise = params.odometry_noise;
  std::vector<std::string> truth_files;
  const int frames = static_cast<int>(trajectory.size());
  Progress progress("render", trajectory.size(), o.quiet);
  PngBuffers png_buffers;
  const std::size_t written = run_in_order(
      trajectory.size(), worker_count(o.jobs), [] { return 0; },
      [&](int&, std::size_t i) {
        const TrajectoryStep& step = trajectory[i];
        const Scene scene = make_scene(field, camera, step.pose, look, o.seed + static_cast<std::uint64_t>(step.frame));
        return render_to_files(sequence_step_name(step.frame, frames), scene, ground_truth(scene), o.colour,
                               o.supersampling, o.field, png_buffers);
      },
      [&](std::size_t i, RenderedScene rendered) {
        const TrajectoryStep& step = trajectory[i];
        const std::string image = write_scene(dir, rendered, png_buffers);
        sequence.steps.push_back(
            {step.frame, step.time, rendered.name + ".png", step.pose, step.odometry, step.kidnapped});
        if (step.kidnapped) sequence.kidnap_frames.push_back(step.frame);
        truth_files.push_back(rendered.name + ".truth.json");
        out << json_text(nlohmann::json{{"image", image}}) << "\n";
        progress.advance();
        return true;
      });
  if (written < trajectory.size()) return written;
  nlohmann::json json = sequence_to_json(sequence);
  // What made the sequence, for the record: the seed, the look and the motion limits.
  json["seed"] = o.seed;
  json["look"] = look_name(look);
  json["motion"] = {{"max_speed", params.max_speed},
                    {"max_acceleration", params.max_acceleration},
                    {"max_turn_rate", params.max_turn_rate},
                    {"max_angular_acceleration", params.max_angular_acceleration},
                    {"field_margin", params.field_margin},
                    {"kidnap_min_distance", params.kidnap_min_distance},
                    {"kidnap_to_own_half", params.kidnap_to_own_half}};
  for (std::size_t i = 0; i < truth_files.size(); ++i) json["steps"][i]["truth"] = truth_files[i];
  write_bytes(dir / "sequence.json", json_text(json, 1) + "\n");
  return written;
}

}  // namespace

std::string sequence_step_name(int frame, int frames) {
  const std::string number = std::to_string(frame);
  const std::size_t digits = std::max<std::size_t>({4, std::to_string(frames - 1).size(), number.size()});
  return "step_" + std::string(digits - number.size(), '0') + number;
}

void add_render_options(CLI::App& command, RenderCommandOptions& o) {
  command.add_option("--field", o.field, "msl, msl18x12, spl, kidsize, or a field YAML file (msl)");
  command.add_option("--camera", o.camera, "pinhole camera YAML file (required unless --randomised)")
      ->check(CLI::ExistingFile);
  command.add_option("--randomised", o.randomised,
                     "a randomised suite file (bench/randomised_suite.yaml): render its randomised scene of each "
                     "seed (--seed, --count) as eval --suite does, at --size or the suite's first size; the "
                     "truth file lists the drawn families");
  command.add_option("--pose", o.pose, "robot pose X,Y,THETA in m, m, rad (0,0,0)");
  command.add_option("--size", o.size, "image size WxH; the camera is rescaled (the camera file's size)");
  command.add_option("--seed", o.seed, "seed for noise, objects and random poses (1)");
  command.add_option("--look", o.look, "clean, noisy, hard, dim or sun (clean)");
  command.add_option("--out", o.out_dir, "output folder")->required();
  command.add_option("--count", o.count, "number of images (1); each uses seed + index")->check(CLI::Range(1, 100000));
  command.add_flag("--random-poses", o.random_poses, "draw a pose per image with enough line in view");
  command
      .add_option("--supersampling", o.supersampling,
                  "rays per pixel along each axis, 1..4 (2): 1 is 4x faster, edges not anti-aliased")
      ->check(CLI::Range(1, 4));
  command.add_flag("--colour,--color", o.colour, "write RGB images (default: grey)");
  command
      .add_option("-j,--jobs", o.jobs,
                  "worker threads (0 = every core, the default); the same files and output for any")
      ->check(CLI::Range(0, 256));
  command.add_flag("--quiet", o.quiet, "no progress line on stderr (none when stderr is not a terminal)");
  CLI::Option* sequence =
      command
          .add_option("--sequence", o.sequence,
                      "render N frames of a seeded random robot motion (speed, turn-rate and acceleration limits, "
                      "on the field): step_NNNN.png and .truth.json per frame, and sequence.json with true poses, "
                      "noisy odometry and its noise model")
          ->check(CLI::Range(2, 100000));
  command.add_option("--fps", o.fps, "--sequence: frames per second (30)")->needs(sequence);
  command.add_option("--max-speed", o.max_speed, "--sequence: the robot's top speed in m/s (1.5)")->needs(sequence);
  command
      .add_option("--kidnap-at", o.kidnap_at,
                  "--sequence: frames F1,F2,... at which the robot is picked up and put down at least 2 m away "
                  "(its odometry does not show the jump)")
      ->delimiter(',')
      ->needs(sequence);
  command
      .add_flag("--kidnap-own-half", o.kidnap_own_half,
                "--sequence: kidnaps put the robot down in its own half (x <= 0), as after a penalty")
      ->needs(sequence);
}

namespace {

// `render --randomised SUITE`: the suite's randomised scenes of seeds seed .. seed + count - 1.
int render_randomised(const RenderCommandOptions& o, std::ostream& out, std::ostream& err) {
  SuiteSpec suite;
  FieldModel field;
  std::pair<int, int> size;
  try {
    suite = load_suite(o.randomised);
    if (suite.splits.empty()) throw ConfigError(o.randomised + ": not a randomised suite (no splits)");
    field = load_field(suite.field);
    size = o.size.empty() ? suite.sizes.front() : parse_size(o.size);
  } catch (const ConfigError& error) {
    report(err) << error.what();
    return kExitUsage;
  }
  const std::filesystem::path dir = o.out_dir;
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error || !std::filesystem::is_directory(dir)) {
    report(err) << o.out_dir << ": cannot create the output folder";
    return kExitOutput;
  }
  try {
    std::vector<std::uint8_t> png;  // reused frame after frame
    for (int i = 0; i < o.count; ++i) {
      const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(i);
      const SceneVariation variation = draw_variation(suite.variation, seed);
      // As eval --suite: the pose is chosen at the suite's first size and kept at the others.
      const auto [w0, h0] = suite.sizes.front();
      SuiteScene scene = random_varied_scene(field, variation, w0, h0, seed, suite.min_visible_line_px);
      scene.scene.camera = variation_camera(*scene.scene.variation, size.first, size.second);
      scene.truth = ground_truth(scene.scene);
      const std::string name = "random_" + std::to_string(seed);
      fieldline::RenderOptions render;
      render.colour = o.colour;
      render.supersampling = o.supersampling;
      const Image image = render_scene(scene.scene, render);
      io::encode_png(image.view(), png);
      const std::filesystem::path image_path = dir / (name + ".png");
      write_bytes(image_path, as_bytes(png));
      nlohmann::json json = scene_to_json(scene.scene, scene.truth, image_path.filename().string(), suite.field);
      json["look"] = "randomised";
      json["suite"] = o.randomised;
      json["families"] = scene.scene.variation->applied_names(suite.variation);
      nlohmann::json drawn = nlohmann::json::object();
      const auto& families = variation_families();
      for (std::size_t f = 0; f < families.size(); ++f) {
        nlohmann::json values = {{"applied", scene.scene.variation->families[f].applied}};
        for (std::size_t p = 0; p < families[f].parameters.size(); ++p) {
          values[families[f].parameters[p].name] = scene.scene.variation->families[f].values[p];
        }
        drawn[families[f].name] = values;
      }
      json["variation"] = drawn;
      write_bytes(dir / (name + ".truth.json"), json_text(json) + "\n");
      out << json_text(
                 nlohmann::json{{"image", image_path.string()}, {"truth", (dir / (name + ".truth.json")).string()}})
          << "\n";
    }
  } catch (const std::exception& e) {
    const std::string what = e.what();
    report(err) << (what.rfind(o.out_dir, 0) == 0 ? what : o.out_dir + ": " + what);
    return kExitOutput;
  }
  return kExitOk;
}

}  // namespace

int run_render(const RenderCommandOptions& o, std::ostream& out, std::ostream& err) {
  if (!o.randomised.empty()) return render_randomised(o, out, err);
  if (o.camera.empty()) {
    report(err) << "render needs --camera (or --randomised SUITE)";
    return kExitUsage;
  }
  FieldModel field;
  PinholeCamera camera(PinholeIntrinsics{}, CameraMount{});
  RobotPose pose;
  Look look = Look::clean;
  try {
    field = load_field(o.field);
    camera = load_pinhole_camera(o.camera);
    if (!o.size.empty()) {
      const auto [w, h] = parse_size(o.size);
      camera = camera.resized(w, h);
    }
    check_render_size(camera, o.size.empty() ? o.camera : "--size");
    pose = parse_pose(o.pose);
    look = look_from_name(o.look);
  } catch (const ConfigError& error) {
    report(err) << error.what();
    return kExitUsage;
  } catch (const std::invalid_argument& error) {
    report(err) << "--look: " << error.what();
    return kExitUsage;
  }
  std::vector<TrajectoryStep> trajectory;
  if (o.sequence > 0) {
    try {
      trajectory = make_trajectory(field, trajectory_params(o), o.sequence, o.seed);
    } catch (const std::invalid_argument& e) {
      report(err) << trajectory_flag(e.what()) << ": " << e.what();
      return kExitUsage;
    }
  }
  const std::filesystem::path dir = o.out_dir;
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error || !std::filesystem::is_directory(dir)) {
    report(err) << o.out_dir << ": cannot create the output folder";
    return kExitOutput;
  }
  install_interrupt_handlers();
  const std::size_t wanted = o.sequence > 0 ? static_cast<std::size_t>(o.sequence) : static_cast<std::size_t>(o.count);
  std::size_t written = 0;
  try {
    if (o.sequence > 0) {
      written = write_sequence(o, dir, field, camera, look, trajectory, out);
    } else {
      // Scenes depend only on seed + index, so any thread count writes the same files.
      Progress progress("render", wanted, o.quiet);
      PngBuffers png_buffers;
      written = run_in_order(
          wanted, worker_count(o.jobs), [] { return 0; },
          [&](int&, std::size_t i) {
            const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(i);
            SuiteScene scene = o.random_poses ? random_scene(field, camera, look, seed, 100.0)
                                              : SuiteScene{make_scene(field, camera, pose, look, seed), {}};
            if (!o.random_poses) scene.truth = ground_truth(scene.scene);
            const std::string name = "render_" + std::to_string(10000 + i).substr(1);
            return render_to_files(name, scene.scene, scene.truth, o.colour, o.supersampling, o.field, png_buffers);
          },
          [&](std::size_t, RenderedScene rendered) {
            const std::string image = write_scene(dir, rendered, png_buffers);
            out << json_text(
                       nlohmann::json{{"image", image}, {"truth", (dir / (rendered.name + ".truth.json")).string()}})
                << "\n";
            progress.advance();
            return true;
          });
    }
  } catch (const std::exception& e) {
    // write_bytes' messages already name the file inside the folder: the folder is not repeated.
    const std::string what = e.what();
    report(err) << (what.rfind(o.out_dir, 0) == 0 ? what : o.out_dir + ": " + what);
    return kExitOutput;
  }
  if (written < wanted) {
    report(err) << "interrupted after " << written << " of " << wanted << " images; those are complete"
                << (o.sequence > 0 ? ", and no sequence.json was written" : "");
    return kExitInterrupted;
  }
  return kExitOk;
}

}  // namespace fieldline::cli
