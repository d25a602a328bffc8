#include "detect_command.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

#include "batch.hpp"
#include "diagnostic.hpp"
#include "exit_codes.hpp"
#include "fieldline/config/camera_files.hpp"
#include "fieldline/config/detector_config.hpp"
#include "fieldline/config/result_json.hpp"
#include "fieldline/config/scene_files.hpp"
#include "fieldline/config/truth_json.hpp"
#include "fieldline/debug_figures.hpp"
#include "fieldline/io/image_file.hpp"
#ifdef FIELDLINE_HAS_VIDEO
#include "fieldline/video/video_reader.hpp"
#endif

namespace fieldline::cli {

// The loaders and codecs the commands share with robot code (fieldline::config).
using namespace fieldline::config;

namespace {

// The widest painted line of the leagues (MSL's 0.125 m); a narrower one only tightens nothing.
constexpr double kLineWidthMetres = 0.125;

// An output that cannot be written (kExitOutput).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Writes to a temporary name and renames, so that a failed write never leaves a partial file
// under the final name.
void write_file(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  const std::filesystem::path temporary = path.string() + ".partial";
  {
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    if (!file) throw OutputError(path.string() + ": cannot write: " + std::strerror(errno));
    file.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    if (!file.flush()) throw OutputError(path.string() + ": write failed");
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) throw OutputError(path.string() + ": cannot write: " + error.message());
}

void write_robust_figures(const std::filesystem::path& dir, const std::string& stem, const Image& image,
                          const RobustResult& result) {
  const ImageView view = image.view();
  write_file(dir / (stem + ".robust_candidates.png"),
             io::encode_png(draw_robust_candidates_figure(view, result).view()));
  write_file(dir / (stem + ".robust_segments.png"), io::encode_png(draw_robust_segments_figure(view, result).view()));
  write_file(dir / (stem + ".robust_features.png"), io::encode_png(draw_robust_features_figure(view, result).view()));
}

void write_figures(const std::filesystem::path& dir, const std::string& stem, const Image& image,
                   const PaperResult& result, const PaperParams& params) {
  const ImageView view = image.view();
  write_file(dir / (stem + ".fig3_detection_lines.png"),
             io::encode_png(draw_detection_lines_figure(view, result).view()));
  write_file(dir / (stem + ".fig4_transitions.png"), io::encode_png(draw_transitions_figure(view, result).view()));
  write_file(dir / (stem + ".fig5_selection_grid.png"),
             io::encode_png(draw_selection_grid_figure(view, result, params.selection_grid.cell_size).view()));
  write_file(dir / (stem + ".fig8_segments.png"), io::encode_png(draw_segments_figure(view, result).view()));
}

}  // namespace

void add_param_flags(CLI::App& command, ParamFlags& flags) {
  command.add_option("--config", flags.config_file, "YAML file whose keys mirror the params structs")
      ->check(CLI::ExistingFile);
  command.add_option("--mode", flags.mode, "robust (default) or paper (the paper's method, exactly)")
      ->check(CLI::IsMember({"robust", "paper"}));
  flags.ray_count_option =
      command.add_option("--rays", flags.ray_count, "paper mode: number of detection lines N (2..1024; 64)");
  command.add_option("--origin", flags.origin, "paper mode: ray origin: bottom, centre (full circle) or X,Y (bottom)");
  flags.trigger_option =
      command.add_option("--trigger", flags.trigger, "paper mode: transition when |A-B| > T (0..255; 50)");
  flags.cell_size_option =
      command.add_option("--cell", flags.cell_size, "paper mode: selection grid cell size in px (2..4096; 20)");
  flags.tolerance_option =
      command.add_option("--tolerance", flags.tolerance, "paper mode: collinear when |determinant| < D (0..1e9; 5)");
  flags.max_search_points_option = command.add_option("--max-search-points", flags.max_search_points,
                                                      "paper mode: cap on points in the triple search (1..256; 256)");
}

RobustDetector& RobustDetectors::for_size(int width, int height) {
  std::unique_ptr<RobustDetector>& detector = detectors_[{width, height}];
  if (!detector) {
    RobustParams params = params_;
    if (camera_ && width >= 2 && height >= 2) {
      params.stripes.max_width_by_row = expected_stripe_widths(camera_->resized(width, height), kLineWidthMetres);
    }
    detector = std::make_unique<RobustDetector>(params);
  }
  return *detector;
}

DetectorConfig effective_params(const ParamFlags& flags) {
  DetectorConfig config;
  if (!flags.config_file.empty()) apply_config_file(flags.config_file, config);
  if (!flags.mode.empty()) config.mode = mode_from_name(flags.mode);
  PaperParams& params = config.paper;
  const std::pair<CLI::Option*, const char*> paper_only[] = {{flags.ray_count_option, "--rays"},
                                                             {flags.trigger_option, "--trigger"},
                                                             {flags.cell_size_option, "--cell"},
                                                             {flags.tolerance_option, "--tolerance"},
                                                             {flags.max_search_points_option, "--max-search-points"}};
  if (config.mode == DetectorMode::robust) {
    for (const auto& [option, name] : paper_only) {
      if (option && option->count()) {
        throw ConfigError(std::string(name) +
                          " applies to --mode paper; robust mode is set in its config sections "
                          "(its trigger is adaptive: stripes.trigger_min/max)");
      }
    }
    if (!flags.origin.empty()) throw ConfigError("--origin applies to --mode paper");
    return config;
  }
  if (flags.ray_count_option && flags.ray_count_option->count()) params.detection_lines.ray_count = flags.ray_count;
  if (!flags.origin.empty()) {
    try {
      parse_origin(flags.origin, params.detection_lines);
    } catch (const ConfigError& error) {
      throw ConfigError(std::string("--origin: ") + error.what());
    }
  }
  if (flags.trigger_option && flags.trigger_option->count()) params.transitions.trigger = flags.trigger;
  if (flags.cell_size_option && flags.cell_size_option->count()) params.selection_grid.cell_size = flags.cell_size;
  if (flags.tolerance_option && flags.tolerance_option->count()) params.collinearity.tolerance = flags.tolerance;
  if (flags.max_search_points_option && flags.max_search_points_option->count()) {
    params.collinearity.max_search_points = flags.max_search_points;
  }
  try {
    validate(params);
  } catch (const std::invalid_argument& error) {
    throw ConfigError(std::string("command line: ") + error.what());
  }
  return config;
}

int run_config(const ParamFlags& flags, bool markdown, std::ostream& out, std::ostream& err) {
  try {
    const DetectorConfig config = effective_params(flags);
    out << (markdown ? params_markdown(config.mode) : params_to_yaml(config));
    return kExitOk;
  } catch (const ConfigError& error) {
    report(err) << error.what();
    return kExitUsage;
  }
}

namespace {

// A video frame's place, as the JSON lines give it (the CLI's copy of video::VideoFrame, so that
// detection code does not depend on whether video support is built).
struct VideoFrameInfo {
  long long index = 0;
  bool has_pts = false;
  double pts = 0;
};

// Video files by name: the containers FFmpeg reads that robots' and phones' cameras write. A file
// named so is a video even when FFmpeg cannot read it (then that is the error, not "unknown
// image format"); a raw MJPEG stream starts like a JPEG image and is told apart only by its name.
constexpr const char* kVideoExtensions[] = {".mp4",  ".m4v", ".mov",  ".mkv", ".webm", ".avi",  ".mjpeg",
                                            ".mjpg", ".mpg", ".mpeg", ".ts",  ".m2ts", ".h264", ".264",
                                            ".hevc", ".flv", ".wmv",  ".ogv", ".3gp",  ".y4m"};

std::string lower_extension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return extension;
}

// "--start 120" (a frame index) or "--start 4.5s" (seconds of presentation time).
struct StartAt {
  long long index = 0;
  double seconds = -1;  // < 0: by index
};

StartAt parse_start(const std::string& text) {
  StartAt start;
  if (text.empty()) return start;
  const bool seconds = text.back() == 's';
  const std::string number = seconds ? text.substr(0, text.size() - 1) : text;
  std::size_t used = 0;
  try {
    if (seconds) {
      start.seconds = std::stod(number, &used);
    } else {
      start.index = std::stoll(number, &used);
    }
  } catch (const std::exception&) {
    used = std::string::npos;
  }
  if (number.empty() || used != number.size() || start.index < 0 ||
      (seconds && !(start.seconds >= 0 && start.seconds <= 1e9))) {
    throw ConfigError("--start: expected a frame index (120) or seconds (4.5s), got '" + text + "'");
  }
  return start;
}

}  // namespace

bool is_video_input(const std::string& path) {
  const std::string extension = lower_extension(path);
  for (const char* known : kVideoExtensions) {
    if (extension == known) return true;
  }
  // Only a regular file is opened to look at its first bytes: opening a FIFO would wait for a
  // writer. Anything else goes to the image reader, which refuses it.
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) return false;
  std::ifstream file(path, std::ios::binary);
  std::uint8_t head[4096];
  file.read(reinterpret_cast<char*>(head), sizeof head);
  const auto size = static_cast<std::size_t>(file.gcount());
  if (size == 0 || io::sniff_format(head, size) != io::FileFormat::unknown) return false;
#ifdef FIELDLINE_HAS_VIDEO
  return video::looks_like_video(head, size);
#else
  return false;
#endif
}

int run_detect(const DetectOptions& options, const ParamFlags& flags, std::ostream& out, std::ostream& err) {
  DetectorConfig config;
  StartAt start;
  try {
    config = effective_params(flags);
    start = parse_start(options.start);
  } catch (const ConfigError& error) {
    report(err) << error.what();
    return kExitUsage;
  }
  const PaperParams& params = config.paper;
  // The JSON reports the rejections by reason and the debug figures draw them.
  config.robust.stripes.record_rejected = true;

  const std::filesystem::path debug_dir = options.debug_dir;
  if (!options.debug_dir.empty()) {
    std::error_code error;
    std::filesystem::create_directories(debug_dir, error);
    if (error || !std::filesystem::is_directory(debug_dir)) {
      report(err) << options.debug_dir << ": cannot create the debug folder"
                  << (error ? ": " + error.message() : std::string());
      return kExitOutput;
    }
  }

  std::ofstream json_file;
  std::ostream* json = &out;
  if (options.json_path != "-") {
    const std::filesystem::path parent = std::filesystem::path(options.json_path).parent_path();
    std::error_code ignored;  // a failure shows when the file is opened
    if (!parent.empty()) std::filesystem::create_directories(parent, ignored);
    json_file.open(options.json_path, std::ios::trunc);
    if (!json_file) {
      report(err) << options.json_path << ": cannot write the JSON output: " << std::strerror(errno);
      return kExitOutput;
    }
    json = &json_file;
  }
  std::optional<PinholeCamera> camera;
  if (!options.camera.empty()) {
    if (config.mode == DetectorMode::paper) {
      report(err) << "--camera applies to robust mode";
      return kExitUsage;
    }
    try {
      camera = load_pinhole_camera(options.camera);
    } catch (const ConfigError& error) {
      report(err) << error.what();
      return kExitUsage;
    }
  }
  install_interrupt_handlers();  // before the folders are read: a Ctrl-C from here on is a clean stop
  ExpandedInputs inputs;
  try {
    inputs = expand_inputs(options.images);
  } catch (const ConfigError& error) {
    report(err) << error.what();
    return kExitUsage;
  }
  for (const std::string& note : inputs.notes) report(err) << note;
  const std::vector<std::string>& files = inputs.files;
  std::vector<bool> is_video(files.size());
  std::size_t video_count = 0;
  for (std::size_t i = 0; i < files.size(); ++i) video_count += (is_video[i] = is_video_input(files[i]));
  if (options.video_flags_given && video_count == 0) {
    report(err) << "--every, --start and --frames apply to video inputs, and none of the inputs is a video";
    return kExitUsage;
  }
  const bool paper = config.mode == DetectorMode::paper;
  // Figure names are fixed in input order, so that they do not depend on which thread runs first.
  std::vector<std::string> stems(files.size());
  if (!options.debug_dir.empty()) {
    std::map<std::string, int> stems_used;
    for (std::size_t i = 0; i < files.size(); ++i) {
      stems[i] = std::filesystem::path(files[i]).stem().string();
      if (const int seen = stems_used[stems[i]]++; seen > 0) stems[i] += "-" + std::to_string(seen + 1);
    }
  }
  struct Outcome {
    std::string line;      // the JSON object, whole, or empty
    std::string messages;  // one-line diagnostics
    int code = kExitOk;
  };
  const auto make_worker = [&] {
    return std::make_unique<DetectorSet>(params, config.robust, camera ? &*camera : nullptr);
  };
  // Detection on one image or video frame (`frame` null for an image file).
  const auto detect_frame = [&](DetectorSet& worker, const Image& image, const std::string& path,
                                const std::string& stem, const VideoFrameInfo* frame) {
    Outcome outcome;
    try {
      if (paper && params.detection_lines.origin == RayOrigin::pixel && image.width() >= 2 && image.height() >= 2) {
        // A pixel origin outside the image is the parameter's fault, not the image's.
        try {
          ray_origin(image.width(), image.height(), params.detection_lines);
        } catch (const std::invalid_argument& error) {
          outcome.messages = diagnostic_line(path + ": --origin/detection_lines.origin does not fit: " + error.what());
          outcome.code = kExitUsage;
          return outcome;
        }
      }
      // Serialised whole before writing: a failure cannot leave half an object behind.
      nlohmann::json object;
      if (paper) {
        worker.paper.detect(image.view(), worker.paper_result);
        object = result_to_json(path, config, worker.paper_result);
      } else {
        worker.robust.for_size(image.width(), image.height()).detect(image.view(), worker.robust_result);
        object = result_to_json(path, config, worker.robust_result);
      }
      if (frame) {
        object["frame"] = frame->index;
        object["pts"] = frame->has_pts ? nlohmann::json(frame->pts) : nlohmann::json(nullptr);
      }
      outcome.line = json_text(object);
      if (!options.debug_dir.empty()) {
        if (paper) {
          write_figures(debug_dir, stem, image, worker.paper_result, params);
        } else {
          write_robust_figures(debug_dir, stem, image, worker.robust_result);
        }
      }
    } catch (const std::invalid_argument& error) {
      outcome.messages = diagnostic_line(path + ": " + error.what());
      outcome.code = kExitInput;
    } catch (const OutputError& error) {
      outcome.messages = diagnostic_line(error.what());
      outcome.code = kExitOutput;
    } catch (const std::exception& error) {
      outcome.messages = diagnostic_line(path + ": internal error: " + error.what());
      outcome.code = kExitInternal;
    }
    return outcome;
  };
  int exit_code = kExitOk;
  const auto note_failure = [&exit_code](int code) {
    // The most serious failure wins: internal > output > usage (a parameter that does not fit an
    // image) > input.
    const auto rank = [](int c) {
      return c == kExitInternal ? 4 : c == kExitOutput ? 3 : c == kExitUsage ? 2 : c == kExitInput ? 1 : 0;
    };
    if (rank(code) > rank(exit_code)) exit_code = code;
  };
  Progress progress("detect", files.size() - video_count, options.quiet);
  bool output_failed = false;
  const auto write_outcome = [&](const Outcome& outcome) {
    progress.advance();
    err << outcome.messages;
    note_failure(outcome.code);
    if (outcome.line.empty()) return true;
    *json << outcome.line << "\n";
    json->flush();
    if (*json) return true;
    report(err) << options.json_path << ": cannot write the JSON output";
    note_failure(kExitOutput);
    output_failed = true;
    return false;
  };
  const int threads = worker_count(options.jobs);
  std::size_t results = 0;  // images and frames whose outcome was written
  // Images run in batches of consecutive image inputs, each video on its own, in input order.
  for (std::size_t first = 0; first < files.size() && !output_failed && !interrupted();) {
    if (!is_video[first]) {
      std::size_t end = first;
      while (end < files.size() && !is_video[end]) ++end;
      const auto detect_one = [&](std::unique_ptr<DetectorSet>& worker, std::size_t offset) {
        const std::size_t index = first + offset;
        try {
          const Image image = io::read_image(files[index]);
          return detect_frame(*worker, image, files[index], stems[index], nullptr);
        } catch (const io::ImageFileError& error) {
          Outcome outcome;
          outcome.messages = diagnostic_line(files[index] + ": " + error.what());
          outcome.code = kExitInput;
          return outcome;
        }
      };
      results += run_in_order(end - first, threads, make_worker, detect_one,
                              [&](std::size_t, Outcome outcome) { return write_outcome(outcome); });
      first = end;
      continue;
    }
    const std::string& path = files[first];
    const std::string& stem = stems[first];
    ++first;
#ifndef FIELDLINE_HAS_VIDEO
    report(err) << path << ": a video file, and this fieldline was built without video support "
                << "(FFmpeg's libraries; see the README's Video input)";
    note_failure(kExitInput);
#else
    std::optional<video::VideoReader> reader;
    try {
      video::ReaderOptions reader_options;
      // Paper mode reads grey. Robust mode's colour tests read YUV 4:2:2 as directly as RGB, and
      // packing the decoder's 4:2:0 planes into it is far cheaper than a conversion to RGB; a video
      // of odd width, which 4:2:2 cannot hold, is read as RGB.
      reader_options.format = paper ? PixelFormat::grey8 : PixelFormat::yuyv8;
      reader_options.odd_width_as_rgb8 = true;
      reader.emplace(path, reader_options);
    } catch (const video::VideoError& error) {
      report(err) << path << ": " << error.what();
      note_failure(kExitInput);
      continue;
    }
    const video::VideoInfo& info = reader->info();
    long long expected = info.frame_count > 0 ? info.frame_count : std::llround(info.duration * info.fps);
    expected = std::max(0LL, expected - (start.seconds >= 0 ? std::llround(start.seconds * info.fps) : start.index));
    expected = (expected + options.every - 1) / options.every;
    if (options.max_frames > 0) expected = std::min(expected, options.max_frames);
    progress.extend(static_cast<std::size_t>(expected));

    // Decoding on this thread, one frame ahead of what it hands out; detection on the workers.
    struct Frame {
      Image image;
      VideoFrameInfo info;
    };
    std::string damage;
    long long taken = 0, decoded = 0, first_taken = -1;
    const auto next_frame = [&](Frame& item) {
      if (options.max_frames > 0 && taken >= options.max_frames) return false;
      try {
        for (;;) {
          const long long index = decoded;
          // Frames known by their index to be dropped are decoded (the codec needs them) but not converted.
          const bool by_index = start.seconds < 0;
          const bool wanted =
              first_taken >= 0 ? (index - first_taken) % options.every == 0 : !by_index || index >= start.index;
          video::VideoFrame frame;
          if (!(wanted ? reader->read(item.image, frame) : reader->skip(frame))) return false;
          ++decoded;
          if (!wanted) continue;
          if (first_taken < 0) {
            if (!by_index && !(frame.has_pts && frame.pts >= start.seconds - 1e-9)) continue;
            first_taken = frame.index;
          }
          item.info = {frame.index, frame.has_pts, frame.pts};
          ++taken;
          return true;
        }
      } catch (const video::VideoError& error) {
        damage = error.what();
        return false;
      }
    };
    const auto detect_video_frame = [&](std::unique_ptr<DetectorSet>& worker, Frame& item) {
      const std::string frame_stem =
          options.debug_dir.empty() ? std::string() : stem + "_f" + std::to_string(item.info.index);
      return detect_frame(*worker, item.image, path, frame_stem, &item.info);
    };
    results += run_stream_in_order<Frame>(threads, next_frame, make_worker, detect_video_frame,
                                          [&](Outcome outcome) { return write_outcome(outcome); });
    if (!damage.empty() && !interrupted() && !output_failed) {
      report(err) << path << ": " << damage;
      note_failure(kExitInput);
    }
#endif
  }
  if (interrupted() && (video_count > 0 || results < files.size())) {
    if (video_count == 0) {
      report(err) << "interrupted after " << results << " of " << files.size() << " images; the output holds those";
    } else {
      report(err) << "interrupted after " << results << " images and video frames; the output holds those";
    }
    return kExitInterrupted;
  }
  return exit_code;
}

}  // namespace fieldline::cli
