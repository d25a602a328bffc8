#pragma once
// `fieldline eval`: scores detections against ground truth (a rendered scene's truth file, a
// per-pixel mask), runs a detector over a whole suite of rendered scenes, or scores a
// localizer's poses against a rendered sequence's true poses.

#include <CLI/CLI.hpp>
#include <ostream>
#include <string>

#include "detect_command.hpp"

namespace fieldline::cli {

struct EvalOptions {
  std::string truth;
  std::string mask;
  int line_value = 127;
  std::string detections;
  std::string suite;
  std::string command;  ///< detector command with {image}; empty = the built-in detector
  std::string format = "table";
  std::string keep_dir;
  bool camera_widths = false;  ///< robust mode: expected line widths from the suite's camera
  bool grey = false;           ///< --suite: each rendered scene converted to grey8 before detection
  int jobs = 0;                ///< --suite: worker threads (0 = every core); the table is the same for any
  bool quiet = false;          ///< no progress line
  std::string localization;    ///< NDJSON written by fieldline localize
  std::string sequence;        ///< the sequence.json the localization ran on
};

void add_eval_options(CLI::App& command, EvalOptions& options, ParamFlags& flags);
int run_eval(const EvalOptions& options, const ParamFlags& flags, std::ostream& out, std::ostream& err);

}  // namespace fieldline::cli
