// The fieldline command: parses flags and hands over to the commands; all printing is here
// and in the command functions, never in the library.

#include <iostream>

#include <CLI/CLI.hpp>

#include "detect_command.hpp"
#include "diagnostic.hpp"
#include "eval_command.hpp"
#include "exit_codes.hpp"
#include "fieldline/version.hpp"
#include "localize_command.hpp"
#include "render_command.hpp"

int main(int argc, char** argv) {
  using namespace fieldline::cli;
  CLI::App app{
      "fieldline: finds the lines of a soccer field in camera images (Ribeiro & Lopes' method) and\n"
      "the robot's pose on the field from them.\n"
      "Exit codes: 0 ok, 2 usage or config error, 3 an input image or video failed, 4 internal error,\n"
      "5 an output could not be written, 130 interrupted (Ctrl-C, SIGTERM).",
      "fieldline"};
  app.set_version_flag("--version", std::string("fieldline ") + fieldline::kVersion);
  app.require_subcommand(1);

  ParamFlags detect_flags;
  DetectOptions detect_options;
  CLI::App* detect = app.add_subcommand(
      "detect", "detect field-line segments in images (robust mode; --mode paper for the paper's method)");
  detect
      ->add_option(
          "images", detect_options.images,
          "image files (PGM/PPM, PNG, JPEG), video files (MP4, MKV, AVI, MJPEG, ...: one JSON line per frame), "
          "folders (their images in name order) or numbered patterns (frames/%05d.png)")
      ->required();
  add_param_flags(*detect, detect_flags);
  detect->add_option("--json", detect_options.json_path, "write JSON here, one object per line; - = stdout (default)");
  detect
      ->add_option("--camera", detect_options.camera,
                   "robust mode: pinhole camera YAML; sets the expected line width per image row")
      ->check(CLI::ExistingFile);
  detect
      ->add_option("-j,--jobs", detect_options.jobs,
                   "worker threads, one detector each; output in input order (0 = every core, the default)")
      ->check(CLI::Range(0, 256));
  detect->add_flag("--quiet", detect_options.quiet,
                   "no progress line on stderr (there is none when stderr is not a terminal)");
  detect->add_option("--debug-dir", detect_options.debug_dir,
                     "write figures as PNG here (paper mode: the paper's Fig. 3, 4, 5, 8; robust mode: candidates with "
                     "rejection reasons, segments)");

  CLI::Option* every_option =
      detect
          ->add_option("--every", detect_options.every,
                       "video inputs: every Nth frame from --start on (1 = every frame; the others are decoded, "
                       "not detected)")
          ->check(CLI::Range(1, 1000000));
  CLI::Option* start_option = detect->add_option(
      "--start", detect_options.start,
      "video inputs: the first frame, by index (120) or presentation time in seconds (4.5s); the frames before "
      "are decoded, not detected");
  CLI::Option* frames_option =
      detect->add_option("--frames", detect_options.max_frames, "video inputs: at most N frames of each video")
          ->check(CLI::Range(1LL, 1000000000LL));

  ParamFlags config_flags;
  bool config_markdown = false;
  CLI::App* config = app.add_subcommand(
      "config", "print the effective configuration as YAML, each value commented with its range, unit and meaning");
  add_param_flags(*config, config_flags);
  config->add_flag("--markdown", config_markdown,
                   "print the mode's parameter table instead (defaults, ranges, meanings; the README's tables)");

  RenderCommandOptions render_options;
  CLI::App* render = app.add_subcommand("render", "render synthetic field images with ground truth");
  add_render_options(*render, render_options);

  ParamFlags eval_flags;
  EvalOptions eval_options;
  CLI::App* eval = app.add_subcommand("eval", "score detections against ground truth, or run a whole suite");
  add_eval_options(*eval, eval_options, eval_flags);

  ParamFlags localize_flags;
  LocalizeOptions localize_options;
  CLI::App* localize = app.add_subcommand(
      "localize", "the robot's pose on the field, frame after frame, from a sequence's images or ground points");
  add_localize_options(*localize, localize_options, localize_flags);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    report(std::cerr) << e.what() << " (see fieldline --help)";
    return kExitUsage;
  }

  try {
    detect_options.video_flags_given = every_option->count() + start_option->count() + frames_option->count() > 0;
    if (*detect) return run_detect(detect_options, detect_flags, std::cout, std::cerr);
    if (*config) return run_config(config_flags, config_markdown, std::cout, std::cerr);
    if (*render) return run_render(render_options, std::cout, std::cerr);
    if (*eval) return run_eval(eval_options, eval_flags, std::cout, std::cerr);
    if (*localize) return run_localize(localize_options, localize_flags, std::cout, std::cerr);
  } catch (const std::exception& e) {
    report(std::cerr) << "internal error: " << e.what();
    return kExitInternal;
  }
  return kExitInternal;
}
