#pragma once
// `fieldline localize`: the robot's pose, frame after frame, from a sequence of images (detect,
// project through the camera, track), or from ground points in the MRA format.

#include <ostream>
#include <string>

#include <CLI/CLI.hpp>

#include "detect_command.hpp"

namespace fieldline::cli {

struct LocalizeOptions {
  std::string sequence;  ///< DIR/sequence.json
  std::string points;    ///< an MRA points file
  std::string camera;    ///< pinhole camera YAML; default: the sequence's own "camera"
  std::string field;     ///< preset or YAML; default: the sequence's (or the points file's model, else msl)
  std::string initial;   ///< "X,Y,THETA"; empty: global localization
  bool global = false;
  std::string side = "any";  ///< any | own | opponent: the prior that decides the mirror image
  std::string json_path = "-";
  std::string debug_dir;
  int jobs = 0;  ///< --sequence: read-ahead threads (0 = every core); the output is the same for any
};

void add_localize_options(CLI::App& command, LocalizeOptions& options, ParamFlags& flags);

/// Returns the exit code: 0, 2 (bad flags, sequence, points, field or camera; a pose off the
/// field), 3 (an image failed: its frame gets an "error" line and the others still run), 5.
int run_localize(const LocalizeOptions& options, const ParamFlags& flags, std::ostream& out, std::ostream& err);

}  // namespace fieldline::cli
