#include "localize_command.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include "batch.hpp"
#include "diagnostic.hpp"
#include "exit_codes.hpp"
#include "fieldline/config/camera_files.hpp"
#include "fieldline/config/detector_config.hpp"
#include "fieldline/config/result_json.hpp"
#include "fieldline/config/scene_files.hpp"
#include "fieldline/config/sequence_files.hpp"
#include "fieldline/config/truth_json.hpp"
#include "fieldline/io/field_view.hpp"
#include "fieldline/io/image_file.hpp"
#include "fieldline/localization/observations.hpp"
#include "fieldline/localization/tracker.hpp"

namespace fieldline::cli {

// The loaders and codecs the commands share with robot code (fieldline::config).
using namespace fieldline::config;

namespace {

using Clock = std::chrono::steady_clock;

double microseconds(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::micro>(to - from).count();
}

// Four significant digits: variances span 1e-8 (a fix) to 1e4 (an open direction).
double significant(double value) {
  if (value == 0 || !std::isfinite(value)) return value;
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", value);
  return std::strtod(text, nullptr);
}

nlohmann::json pose_json(const RobotPose& p) {
  return {{"x", round_to(p.x, 1e-4)}, {"y", round_to(p.y, 1e-4)}, {"theta", round_to(p.theta, 1e-5)}};
}

nlohmann::json covariance_json(const PoseCovariance& c) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : c) {
    nlohmann::json r = nlohmann::json::array();
    for (double v : row) r.push_back(significant(v));
    rows.push_back(r);
  }
  return rows;
}

nlohmann::json hypotheses_json(const std::vector<TrackedHypothesis>& hypotheses) {
  nlohmann::json list = nlohmann::json::array();
  for (const TrackedHypothesis& h : hypotheses) {
    list.push_back(
        {{"pose", pose_json(h.pose)}, {"weight", round_to(h.weight, 1e-4)}, {"quality", round_to(h.quality, 1e-4)}});
  }
  return list;
}

FieldSide side_from_name(const std::string& side) {
  if (side == "own") return FieldSide::own_half;
  if (side == "opponent") return FieldSide::opponent_half;
  return FieldSide::any;
}

bool on_carpet(const FieldModel& field, const RobotPose& pose) {
  return std::isfinite(pose.theta) && std::abs(pose.x) <= field.carpet_half_length &&
         std::abs(pose.y) <= field.carpet_half_width;
}

// The start of a track: a known pose with a modest uncertainty, or a global search.
struct Start {
  std::optional<RobotPose> pose;
};

PoseCovariance initial_covariance() {
  PoseCovariance c{};
  c[0][0] = c[1][1] = 0.2 * 0.2;
  c[2][2] = 0.1 * 0.1;
  return c;
}

class NdjsonOutput {
 public:
  NdjsonOutput(const std::string& path, std::ostream& out) : out_(&out) {
    if (path != "-") {
      file_ = std::make_unique<std::ofstream>(path, std::ios::trunc);
      if (!*file_) throw std::runtime_error(path + ": cannot write");
      out_ = file_.get();
    }
  }
  void write(const nlohmann::json& line) {
    *out_ << json_text(line) << "\n";
    out_->flush();
    if (!*out_) throw std::runtime_error("cannot write the output");
  }

 private:
  std::ostream* out_;
  std::unique_ptr<std::ofstream> file_;
};

int localize_points(const LocalizeOptions& o, const std::optional<RobotPose>& initial, std::ostream& out,
                    std::ostream& err) {
  MraPoints points;
  FieldModel field;
  try {
    points = load_mra_points(o.points);
    field = !o.field.empty() ? load_field(o.field)
            : points.letters ? make_field(*points.letters, "mra model")
                             : field_preset("msl");
  } catch (const ConfigError& error) {
    report(err) << error.what();
    return kExitUsage;
  } catch (const std::invalid_argument& error) {
    report(err) << o.points << ": Params.model: " << error.what();
    return kExitUsage;
  }
  const auto start = Clock::now();
  const FieldDistanceMap map(field);
  const auto map_built = Clock::now();
  const PoseRefiner refiner(map);
  GlobalSearchParams global_params;
  global_params.side = side_from_name(o.side);
  GlobalLocalizer global(refiner, global_params);
  std::vector<GroundObservation> observations;
  observations_from_ground_points(points.robot_points, {}, observations);
  const auto frame_start = Clock::now();
  std::vector<PoseHypothesis> hypotheses;
  std::optional<RobotPose> from = initial ? initial : (o.global ? std::nullopt : points.guess);
  if (from && !on_carpet(field, *from)) {
    report(err) << o.points << ": the start pose is off the field";
    return kExitUsage;
  }
  GlobalSearchTimings global_timing;
  if (from) {
    const PoseEstimate e = refiner.refine(observations, *from);
    if (e.updated) hypotheses.push_back({e, 1.0});
  } else {
    global.search(observations, hypotheses, &global_timing);
  }
  const auto done = Clock::now();
  nlohmann::json line = {{"points", o.points}, {"observations", observations.size()}};
  if (hypotheses.empty()) {
    line["error"] = "too few points to localize (" + std::to_string(observations.size()) + ")";
  } else {
    const PoseEstimate& best = hypotheses.front().estimate;
    line["pose"] = pose_json(best.pose);
    line["mra_pose"] = {{"x", round_to(fieldline_to_mra(best.pose).x, 1e-4)},
                        {"y", round_to(fieldline_to_mra(best.pose).y, 1e-4)},
                        {"rz", round_to(fieldline_to_mra(best.pose).theta, 1e-5)}};
    line["covariance"] = covariance_json(best.covariance);
    line["quality"] = round_to(best.quality, 1e-4);
    line["inliers"] = best.inliers;
    nlohmann::json list = nlohmann::json::array();
    for (const PoseHypothesis& h : hypotheses) {
      list.push_back({{"pose", pose_json(h.estimate.pose)},
                      {"weight", round_to(h.weight, 1e-4)},
                      {"quality", round_to(h.estimate.quality, 1e-4)}});
    }
    line["hypotheses"] = list;
    line["start"] = from ? "initial" : "global";
  }
  line["timing_us"] = {{"distance_map", round_to(microseconds(start, map_built), 1)},
                       {"global", round_to(global_timing.total_us, 1)},
                       {"total", round_to(microseconds(frame_start, done), 1)}};
  try {
    NdjsonOutput output(o.json_path, out);
    output.write(line);
  } catch (const std::exception& error) {
    report(err) << error.what();
    return kExitOutput;
  }
  return hypotheses.empty() ? kExitInput : kExitOk;
}

// --debug-dir: PNG files written whole under a temporary name, then renamed.
void write_png(const std::filesystem::path& path, const Image& image) {
  const std::vector<std::uint8_t> png = io::encode_png(image.view());
  const std::filesystem::path temporary = path.string() + ".partial";
  {
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    if (!file.flush()) throw std::runtime_error(path.string() + ": cannot write");
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) throw std::runtime_error(path.string() + ": cannot write: " + error.message());
}

io::FieldViewFrame field_view_frame(const FieldModel& field, const TrackerUpdate& update,
                                    const std::vector<TrackedHypothesis>& hypotheses,
                                    const std::vector<GroundObservation>& observations,
                                    const std::optional<RobotPose>& truth) {
  io::FieldViewFrame frame;
  frame.field = &field;
  if (update.status != TrackerStatus::uninitialised && update.status != TrackerStatus::stale) {
    frame.estimate = update.pose;
    frame.covariance = update.covariance;
  }
  frame.truth = truth;
  for (const GroundObservation& o : observations) frame.observations.push_back(o.point);
  for (const TrackedHypothesis& h : hypotheses) frame.hypotheses.push_back({h.pose, h.weight});
  return frame;
}

}  // namespace

void add_localize_options(CLI::App& command, LocalizeOptions& o, ParamFlags& flags) {
  command.add_option("--sequence", o.sequence, "DIR/sequence.json from fieldline render --sequence");
  command.add_option("--points", o.points, "ground points in the robot frame (MRA test format), instead of images");
  command.add_option("--camera", o.camera, "pinhole camera YAML (default: the sequence's camera)");
  command.add_option("--field", o.field, "msl, msl18x12, spl, kidsize or a field YAML (default: the sequence's)");
  command.add_option("--initial", o.initial, "start pose X,Y,THETA (m, m, rad; field frame); default: --global");
  command.add_flag("--global", o.global, "start from nothing: a global search over the field");
  command.add_option("--side", o.side, "prior for the mirror image: any (report both), own (x <= 0), opponent")
      ->check(CLI::IsMember({"any", "own", "opponent"}));
  command.add_option("--json", o.json_path, "NDJSON output, one object per frame; - = stdout (default)");
  command.add_option("--debug-dir", o.debug_dir, "write a field view per frame and a trajectory plot here");
  command
      .add_option("-j,--jobs", o.jobs,
                  "--sequence: threads that read and detect frames ahead of the tracker, one detector each (0 = "
                  "every core, the default); the same output for any")
      ->check(CLI::Range(0, 256));
  add_param_flags(command, flags);
}

int run_localize(const LocalizeOptions& o, const ParamFlags& flags, std::ostream& out, std::ostream& err) {
  if (o.sequence.empty() == o.points.empty()) {
    report(err) << "localize needs exactly one of --sequence DIR/sequence.json or --points FILE.json";
    return kExitUsage;
  }
  if (!o.initial.empty() && o.global) {
    report(err) << "--initial and --global exclude each other";
    return kExitUsage;
  }
  std::optional<RobotPose> initial;
  try {
    if (!o.initial.empty()) initial = parse_pose(o.initial);
  } catch (const ConfigError& error) {
    report(err) << "--initial: " << error.what();
    return kExitUsage;
  }
  if (!o.points.empty()) return localize_points(o, initial, out, err);

  SequenceFile sequence;
  FieldModel field;
  std::optional<PinholeCamera> camera;
  DetectorConfig config;
  try {
    sequence = load_sequence_file(o.sequence);
    field = load_field(o.field.empty() ? sequence.field : o.field);
    camera = o.camera.empty() ? sequence.camera : std::optional<PinholeCamera>(load_pinhole_camera(o.camera));
    if (!camera) throw ConfigError(o.sequence + ": has no 'camera'; give --camera CAM.yaml");
    config = effective_params(flags);
  } catch (const ConfigError& error) {
    report(err) << error.what();
    return kExitUsage;
  }
  if (initial && !on_carpet(field, *initial)) {
    report(err) << "--initial: the pose " << o.initial << " is off the field's carpet";
    return kExitUsage;
  }
  std::unique_ptr<NdjsonOutput> output;
  try {
    output = std::make_unique<NdjsonOutput>(o.json_path, out);
  } catch (const std::exception& error) {
    report(err) << error.what();
    return kExitOutput;
  }

  const FieldDistanceMap map(field);
  const PoseRefiner refiner(map);
  TrackerParams tracker_params;
  tracker_params.global.side = side_from_name(o.side);
  if (sequence.odometry_noise) {
    // The sequence states its odometry's noise; the tracker assumes a little more (unmodelled
    // effects such as a kidnap's first frames should not make it overconfident).
    OdometryNoise n = *sequence.odometry_noise;
    n.translation_per_metre *= 1.5;
    n.rotation_per_radian *= 1.5;
    n.rotation_per_metre *= 1.5;
    n.translation_floor = std::max(n.translation_floor * 2, 0.002);
    n.rotation_floor = std::max(n.rotation_floor * 2, 0.002);
    tracker_params.odometry = n;
  }
  PoseTracker tracker(refiner, tracker_params);
  const double start_time = sequence.steps.front().time;
  if (initial) {
    tracker.reset(*initial, initial_covariance(), start_time);
  } else {
    tracker.reset_global(start_time);
  }
  int failures = 0;
  const bool debug = !o.debug_dir.empty();
  io::TrajectoryPlot plot;
  plot.field = &field;
  if (debug) {
    std::error_code error;
    std::filesystem::create_directories(o.debug_dir, error);
    if (error || !std::filesystem::is_directory(o.debug_dir)) {
      report(err) << o.debug_dir << ": cannot create the debug folder";
      return kExitOutput;
    }
  }
  // Every figure of the run, or none: a debug folder that cannot be written stops the run.
  auto write_figure = [&](const std::filesystem::path& path, const Image& image) {
    try {
      write_png(path, image);
      return true;
    } catch (const std::exception& error) {
      report(err) << error.what();
      return false;
    }
  };
  // Reading, detection and the ground points of each frame depend on that frame alone, so they
  // run ahead on worker threads (one detector each); the tracker, which is sequential by nature,
  // takes the frames in order on this thread. The output is the same for any -j.
  struct FrameReader {
    RobustDetectors robust;
    PaperDetector paper;
    RobustResult robust_result;
    PaperResult paper_result;
    std::vector<ImageSegment> segments;
    std::optional<PinholeCamera> sized_camera;
  };
  struct ReadFrame {
    std::vector<GroundObservation> observations;  // from observation_buffers, given back once tracked
    std::string error;                            // the image could not be read
    double detect_us = 0, observe_us = 0, read_us = 0;
  };
  const auto make_reader = [&] {
    return std::unique_ptr<FrameReader>(new FrameReader{
        RobustDetectors(config.robust, &*camera), PaperDetector(config.paper), {}, {}, {}, std::nullopt});
  };
  BufferPool<std::vector<GroundObservation>> observation_buffers;
  const auto read_frame = [&](std::unique_ptr<FrameReader>& reader, std::size_t i) {
    ReadFrame frame;
    frame.observations = observation_buffers.take();
    const auto start = Clock::now();
    try {
      const Image image = io::read_image(sequence.steps[i].image);
      const auto decoded = Clock::now();
      if (config.mode == DetectorMode::robust) {
        reader->robust.for_size(image.width(), image.height()).detect(image.view(), reader->robust_result);
        image_segments(reader->robust_result.segments, reader->segments);
      } else {
        reader->paper.detect(image.view(), reader->paper_result);
        image_segments(reader->paper_result.segments, reader->segments);
      }
      const auto detected = Clock::now();
      frame.detect_us = microseconds(decoded, detected);
      std::optional<PinholeCamera>& sized = reader->sized_camera;
      if (!sized || sized->width() != image.width() || sized->height() != image.height()) {
        sized = camera->resized(image.width(), image.height());
      }
      observations_from_segments(reader->segments, *sized, ObservationParams{}, frame.observations);
      frame.observe_us = microseconds(detected, Clock::now());
    } catch (const io::ImageFileError& error) {
      frame.error = error.what();
    }
    frame.read_us = microseconds(start, Clock::now());
    return frame;
  };
  install_interrupt_handlers();
  int stop_code = kExitOk;
  // A line that cannot be written stops the run (the frames after it would be lost anyway).
  const auto write_line = [&](const nlohmann::json& line) {
    try {
      output->write(line);
      return true;
    } catch (const std::exception& error) {
      report(err) << error.what();
      stop_code = kExitOutput;
      return false;
    }
  };
  const auto track_frame = [&](std::size_t i, const ReadFrame& frame) {
    const SequenceStep& step = sequence.steps[i];
    const auto frame_start = Clock::now();
    if (i > 0) tracker.add_odometry(step.time, step.odometry);
    nlohmann::json line = {{"frame", step.frame}, {"image", step.image}, {"time", round_to(step.time, 1e-6)}};
    if (!frame.error.empty()) {
      ++failures;
      report(err) << step.image << ": " << frame.error;
      line["error"] = frame.error;
      tracker.add_observations(step.time, {});  // the motion still happened
      if (!write_line(line)) return false;
      if (debug && step.pose) {
        plot.truth.push_back(*step.pose);
        plot.estimate.push_back(std::nullopt);
      }
      return true;
    }
    const TrackerUpdate update = tracker.add_observations(step.time, frame.observations);
    line["status"] = tracker_status_name(update.status);
    if (update.status == TrackerStatus::uninitialised || update.status == TrackerStatus::stale) {
      line["pose"] = nullptr;
    } else {
      line["pose"] = pose_json(update.pose);
      line["covariance"] = covariance_json(update.covariance);
      line["quality"] = round_to(update.quality, 1e-4);
    }
    line["hypotheses"] = hypotheses_json(tracker.hypotheses());
    line["observations"] = update.observations;
    line["global_search"] = update.global_search;
    // "total" is this frame's own work (reading, detection, ground points, the tracker), not
    // the wall time between frames, which read-ahead shortens.
    line["timing_us"] = {{"detect", round_to(frame.detect_us, 0.1)},
                         {"observations", round_to(frame.observe_us, 0.1)},
                         {"predict", round_to(update.timing.predict_us, 0.1)},
                         {"update", round_to(update.timing.update_us, 0.1)},
                         {"global", round_to(update.timing.global_us, 0.1)},
                         {"localization", round_to(update.timing.total_us, 0.1)},
                         {"total", round_to(frame.read_us + microseconds(frame_start, Clock::now()), 0.1)}};
    if (!write_line(line)) return false;
    if (debug) {
      const std::string stem = std::filesystem::path(step.image).stem().string();
      if (!write_figure(std::filesystem::path(o.debug_dir) / (stem + ".field_view.png"),
                        io::draw_field_view(
                            field_view_frame(field, update, tracker.hypotheses(), frame.observations, step.pose)))) {
        stop_code = kExitOutput;
        return false;
      }
      if (step.pose) {
        plot.truth.push_back(*step.pose);
        plot.estimate.push_back(line["pose"].is_null() ? std::nullopt : std::optional<RobotPose>(update.pose));
      }
    }
    return true;
  };
  const std::size_t emitted = run_in_order(sequence.steps.size(), worker_count(o.jobs), make_reader, read_frame,
                                           [&](std::size_t i, ReadFrame frame) {
                                             const bool go_on = track_frame(i, frame);
                                             observation_buffers.give(std::move(frame.observations));
                                             return go_on;
                                           });
  if (stop_code != kExitOk) return stop_code;
  if (emitted < sequence.steps.size() && interrupted()) {
    report(err) << "interrupted after " << emitted << " of " << sequence.steps.size()
                << " frames; the output holds those (no trajectory plot)";
    return kExitInterrupted;
  }
  if (debug && plot.truth.size() == sequence.steps.size()) {
    for (int k : sequence.kidnap_frames) plot.kidnap_frames.push_back(k);
    if (!write_figure(std::filesystem::path(o.debug_dir) / "trajectory.png", io::draw_trajectory_plot(plot))) {
      return kExitOutput;
    }
  }
  return failures > 0 ? kExitInput : kExitOk;
}

}  // namespace fieldline::cli
