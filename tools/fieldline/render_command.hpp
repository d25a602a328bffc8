#pragma once
// `fieldline render`: synthetic field images with ground truth.

#include <CLI/CLI.hpp>
#include <ostream>
#include <string>
#include <vector>

namespace fieldline::cli {

struct RenderCommandOptions {
  std::string field = "msl";
  std::string camera;
  std::string pose = "0,0,0";
  std::string size;  ///< empty = the camera file's size
  std::uint64_t seed = 1;
  std::string look = "clean";
  std::string out_dir;
  int count = 1;
  bool random_poses = false;
  bool colour = false;
  int supersampling = 2;         ///< rays per pixel along each axis (1..4)
  int sequence = 0;              ///< > 0: a trajectory of this many steps instead
  double fps = 30;               ///< --sequence: frames per second
  double max_speed = 1.5;        ///< --sequence: m/s
  std::vector<int> kidnap_at;    ///< --sequence: frames at which the robot is teleported
  bool kidnap_own_half = false;  ///< --sequence: kidnaps land in the own half (a penalty)
  int jobs = 0;                  ///< worker threads (0 = every core); the files are the same for any
  bool quiet = false;            ///< no progress line
  std::string randomised;        ///< a randomised suite file: render its scene of --seed instead
};

void add_render_options(CLI::App& command, RenderCommandOptions& options);
/// A sequence frame's file stem: step_0000 ... step_9999, with more digits when the last frame
/// needs them (step_00000 ... for 10001 to 100000 frames), so names sort in frame order.
std::string sequence_step_name(int frame, int frames);

int run_render(const RenderCommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace fieldline::cli
