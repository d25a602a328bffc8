#pragma once
// `fieldline detect` and `fieldline config`, separated from main() so that tests can drive them.

#include <ostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <map>
#include <memory>

#include "fieldline/geometry/camera.hpp"

#include "fieldline/config/detector_config.hpp"
#include "fieldline/paper_detector.hpp"

namespace fieldline::cli {

/// Parameter flags shared by `detect` and `config`; unset flags leave the file's values.
struct ParamFlags {
  std::string config_file;
  std::string mode;  ///< empty: the file's, else robust
  int ray_count = 0;
  std::string origin;
  int trigger = 0;
  int cell_size = 0;
  double tolerance = 0;
  int max_search_points = 0;
  CLI::Option* ray_count_option = nullptr;
  CLI::Option* trigger_option = nullptr;
  CLI::Option* cell_size_option = nullptr;
  CLI::Option* tolerance_option = nullptr;
  CLI::Option* max_search_points_option = nullptr;
};

void add_param_flags(CLI::App& command, ParamFlags& flags);

/// defaults < config file < flags, validated. Throws ConfigError naming the source; the paper
/// mode's flags (--rays, --trigger, ...) in robust mode are an error, not silently ignored.
config::DetectorConfig effective_params(const ParamFlags& flags);

struct DetectOptions {
  std::vector<std::string> images;
  std::string json_path = "-";  ///< "-" = stdout
  std::string debug_dir;        ///< empty = no figures
  std::string camera;           ///< robust mode: a pinhole camera file for the expected line widths
  int jobs = 0;                 ///< worker threads; 0 = every core
  bool quiet = false;           ///< no progress line
  // Video inputs only (a usage error when no input is a video):
  int every = 1;             ///< every Nth frame of those from `start` on
  std::string start;         ///< the first frame: an index ("120") or a time in seconds ("4.5s"); empty = 0
  long long max_frames = 0;  ///< at most this many frames of each video (0 = all); `--frames`
  bool video_flags_given = false;
};

/// Whether `path` is read as a video: a video file name extension (.mp4, .mkv, .avi, .mjpeg, ...),
/// else a container FFmpeg recognises in the first bytes of a file that is not an image.
bool is_video_input(const std::string& path);

/// Runs detection over every image (folders and numbered patterns expanded), on `jobs` threads with
/// the output in input order; returns the exit code. JSON goes to `out` (or the file),
/// one line per image; one-line diagnostics go to `err`.
int run_detect(const DetectOptions& options, const ParamFlags& flags, std::ostream& out, std::ostream& err);

/// Robust detectors per image size, each with the expected stripe widths of `camera` (rescaled to
/// that size) when a camera is given: a camera model sets how wide a line may be in each row.
class RobustDetectors {
 public:
  RobustDetectors(const RobustParams& params, const PinholeCamera* camera) : params_(params), camera_(camera) {}
  RobustDetector& for_size(int width, int height);

 private:
  RobustParams params_;
  const PinholeCamera* camera_;
  std::map<std::pair<int, int>, std::unique_ptr<RobustDetector>> detectors_;
};

/// One thread's detectors of both modes, with the results they reuse frame after frame (the
/// commands that run on several threads give each thread one).
struct DetectorSet {
  DetectorSet(const PaperParams& paper_params, const RobustParams& robust_params, const PinholeCamera* camera)
      : paper(paper_params), robust(robust_params, camera) {}
  PaperDetector paper;
  PaperResult paper_result;
  RobustDetectors robust;
  RobustResult robust_result;
};

/// Prints the effective configuration as YAML; returns the exit code.
/// `fieldline config`: the effective configuration as commented YAML, or with `markdown` the mode's
/// parameter table (defaults, ranges, meanings) as the README shows it.
int run_config(const ParamFlags& flags, bool markdown, std::ostream& out, std::ostream& err);

}  // namespace fieldline::cli
