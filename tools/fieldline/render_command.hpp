#pragma once
// `fieldline render`: synthetic field images with ground truth.

#include <CLI/CLI.hpp>
#include <ostream>
#include <string>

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
  int sequence = 0;  ///< > 0: a trajectory of this many steps instead
};

void add_render_options(CLI::App& command, RenderCommandOptions& options);
int run_render(const RenderCommandOptions& options, std::ostream& out, std::ostream& err);

}  // namespace fieldline::cli
