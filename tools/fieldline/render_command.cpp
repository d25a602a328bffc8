#include "render_command.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>

#include "config.hpp"
#include "exit_codes.hpp"
#include "fieldline/io/image_file.hpp"
#include "fieldline/truth/suite.hpp"
#include "json_output.hpp"
#include "scene_config.hpp"

namespace fieldline::cli {

namespace {

constexpr double kPi = 3.14159265358979323846;

void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  const std::filesystem::path temporary = path.string() + ".partial";
  {
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!file.flush()) throw std::runtime_error(path.string() + ": cannot write");
  }
  std::filesystem::rename(temporary, path);
}

nlohmann::json scene_json(const Scene& scene, const GroundTruth& truth, const std::string& image, const std::string& field) {
  nlohmann::json json = truth_to_json(truth);
  json["image"] = image;
  json["field"] = field;
  json["look"] = look_name(scene.look);
  json["seed"] = scene.seed;
  json["camera"] = camera_to_json(scene.camera);
  nlohmann::json robots = nlohmann::json::array();
  for (const BoxObstacle& r : scene.robots) {
    robots.push_back({{"x", r.centre.x}, {"y", r.centre.y}, {"yaw", r.yaw}, {"half_length", r.half_length},
                      {"half_width", r.half_width}, {"height", r.height}});
  }
  json["robots"] = robots;
  json["ball"] = scene.ball ? nlohmann::json{{"x", scene.ball->centre.x}, {"y", scene.ball->centre.y},
                                             {"radius", scene.ball->radius}}
                            : nlohmann::json(nullptr);
  return json;
}

// Writes NAME.png and NAME.truth.json; returns the image path.
std::string write_scene(const std::filesystem::path& dir, const std::string& name, const Scene& scene,
                        const GroundTruth& truth, bool colour, const std::string& field) {
  fieldline::RenderOptions render;
  render.colour = colour;
  const Image image = render_scene(scene, render);
  const std::vector<std::uint8_t> png = io::encode_png(image.view());
  const std::filesystem::path image_path = dir / (name + ".png");
  write_bytes(image_path, std::string(png.begin(), png.end()));
  write_bytes(dir / (name + ".truth.json"), json_text(scene_json(scene, truth, image_path.filename().string(), field)) + "\n");
  return image_path.string();
}

}  // namespace

void add_render_options(CLI::App& command, RenderCommandOptions& o) {
  command.add_option("--field", o.field, "msl, msl18x12, spl, kidsize, or a field YAML file (msl)");
  command.add_option("--camera", o.camera, "pinhole camera YAML file")->required()->check(CLI::ExistingFile);
  command.add_option("--pose", o.pose, "robot pose X,Y,THETA in m, m, rad (0,0,0)");
  command.add_option("--size", o.size, "image size WxH; the camera is rescaled (the camera file's size)");
  command.add_option("--seed", o.seed, "seed for noise, objects and random poses (1)");
  command.add_option("--look", o.look, "clean, noisy, hard, dim or sun (clean)");
  command.add_option("--out", o.out_dir, "output folder")->required();
  command.add_option("--count", o.count, "number of images (1); each uses seed + index")->check(CLI::Range(1, 100000));
  command.add_flag("--random-poses", o.random_poses, "draw a pose per image with enough line in view");
  command.add_flag("--colour,--color", o.colour, "write RGB images (default: grey)");
  command.add_option("--sequence", o.sequence, "render a trajectory of N steps with true poses and noisy odometry")
      ->check(CLI::Range(2, 100000));
}

int run_render(const RenderCommandOptions& o, std::ostream& out, std::ostream& err) {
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
    err << "fieldline: " << error.what() << "\n";
    return kExitUsage;
  } catch (const std::invalid_argument& error) {
    err << "fieldline: --look: " << error.what() << "\n";
    return kExitUsage;
  }
  const std::filesystem::path dir = o.out_dir;
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error || !std::filesystem::is_directory(dir)) {
    err << "fieldline: " << o.out_dir << ": cannot create the output folder\n";
    return kExitOutput;
  }
  try {
    if (o.sequence > 0) {
      // A closed figure-of-eight over the field, heading along the motion; odometry is the true
      // motion in the previous pose's frame plus noise (2 % of the step + 5 mm, 0.01 rad + 2 %).
      SplitMix64 noise(o.seed ^ 0x0D0E7E7ULL);
      nlohmann::json steps = nlohmann::json::array();
      RobotPose previous;
      for (int i = 0; i < o.sequence; ++i) {
        const double t = 2 * kPi * i / o.sequence;
        RobotPose p{0.35 * field.length * std::sin(t), 0.3 * field.width * std::sin(2 * t), 0};
        p.theta = std::atan2(0.6 * field.width * std::cos(2 * t), 0.35 * field.length * std::cos(t));
        const Scene scene = make_scene(field, camera, p, look, o.seed + static_cast<std::uint64_t>(i));
        const std::string name = "step_" + std::to_string(10000 + i).substr(1);
        const std::string image = write_scene(dir, name, scene, ground_truth(scene), o.colour, o.field);
        nlohmann::json odometry = {{"dx", 0.0}, {"dy", 0.0}, {"dtheta", 0.0}};
        if (i > 0) {
          const FieldPoint motion = field_to_robot(previous, {p.x, p.y});
          double turn = p.theta - previous.theta;
          turn = std::atan2(std::sin(turn), std::cos(turn));
          const double step = std::hypot(motion.x, motion.y);
          odometry = {{"dx", motion.x + (0.02 * step + 0.005) * noise.normal()},
                      {"dy", motion.y + (0.02 * step + 0.005) * noise.normal()},
                      {"dtheta", turn + (0.01 + 0.02 * std::abs(turn)) * noise.normal()}};
        }
        steps.push_back({{"image", name + ".png"}, {"truth", name + ".truth.json"}, {"pose", pose_to_json(p)},
                         {"odometry", odometry}});
        out << json_text(nlohmann::json{{"image", image}}) << "\n";
        previous = p;
      }
      write_bytes(dir / "sequence.json", json_text(nlohmann::json{{"field", o.field}, {"steps", steps}}, 1) + "\n");
      return kExitOk;
    }
    for (int i = 0; i < o.count; ++i) {
      const std::uint64_t seed = o.seed + static_cast<std::uint64_t>(i);
      SuiteScene scene = o.random_poses ? random_scene(field, camera, look, seed, 100.0)
                                        : SuiteScene{make_scene(field, camera, pose, look, seed), {}};
      if (!o.random_poses) scene.truth = ground_truth(scene.scene);
      const std::string name = "render_" + std::to_string(10000 + i).substr(1);
      const std::string image = write_scene(dir, name, scene.scene, scene.truth, o.colour, o.field);
      out << json_text(nlohmann::json{{"image", image}, {"truth", (dir / (name + ".truth.json")).string()}}) << "\n";
    }
  } catch (const std::exception& e) {
    // write_bytes' messages already name the file inside the folder: the folder is not repeated.
    const std::string what = e.what();
    err << "fieldline: " << (what.rfind(o.out_dir, 0) == 0 ? what : o.out_dir + ": " + what) << "\n";
    return kExitOutput;
  }
  return kExitOk;
}

}  // namespace fieldline::cli
