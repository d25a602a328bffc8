// The fieldline command, run as a user runs it: exit codes, stdout JSON, one-line stderr.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_test_support.hpp"
#include "fieldline/io/image_file.hpp"
#include "render_command.hpp"
#include "support/synthetic.hpp"

namespace fieldline {
namespace {

namespace fs = std::filesystem;
using test::camera_file;
using test::CliRun;
using test::count_lines;
using test::slurp;

class Cli : public test::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    const Image rectangle = test::rectangle_image(320, 200, 60, 40, 259, 159, 40, 200);
    write_bytes("good.png", io::encode_png(rectangle.view()));
    write_bytes("good.pgm", io::encode_pnm(rectangle.view()));
    write_bytes("good.jpg", io::encode_jpeg(rectangle.view(), 95));
  }
  void write_truncated(const std::string& name, const std::vector<std::uint8_t>& bytes, std::size_t keep) const {
    write_bytes(name, std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(keep)));
  }
  // bench/randomised_quick.yaml's distribution, made small: one scene per look of `looks`, 160x100,
  // the test's camera, seeds 1000..1000 + last and 5000..5000 + last; written to `name`.
  void write_small_randomised_suite(const std::string& name, const std::string& looks, int last) const {
    std::string text = slurp(std::string(FIELDLINE_DATA_DIR) + "/../bench/randomised_quick.yaml");
    const auto replace = [&](const std::string& from, const std::string& to) {
      ASSERT_NE(text.find(from), std::string::npos) << from;
      text.replace(text.find(from), from.size(), to);
    };
    replace("camera: ../data/cameras/msl_front.yaml", "camera: " + camera_file());
    replace("scenes_per_look: 2", "scenes_per_look: 1");
    replace("looks: [clean, noisy, hard, dim, sun]", "looks: [" + looks + "]");
    replace("sizes: [320x200]", "sizes: [160x100]");
    replace("tuning: [1000, 1011]", "tuning: [1000, " + std::to_string(1000 + last) + "]");
    replace("held_out: [5000, 5011]", "held_out: [5000, " + std::to_string(5000 + last) + "]");
    write_text(name, text);
  }
};

TEST_F(Cli, JsonShapeForOneImage) {
  const CliRun r = run("detect --mode paper " + path("good.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty());
  ASSERT_EQ(count_lines(r.out), 1);
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json["image"], path("good.png"));
  EXPECT_EQ(json["width"], 320);
  EXPECT_EQ(json["height"], 200);
  EXPECT_EQ(json["mode"], "paper");
  EXPECT_EQ(json["params"]["transitions"]["trigger"], 50);
  EXPECT_EQ(json["params"]["detection_lines"]["ray_count"], 64);
  EXPECT_EQ(json["params"]["selection_grid"]["cell_size"], 20);
  EXPECT_EQ(json["params"]["collinearity"]["tolerance"], 5.0);
  ASSERT_FALSE(json["points"].empty());
  for (const auto& p : json["points"]) {
    EXPECT_TRUE(p.contains("x") && p.contains("y") && p.contains("ray"));
  }
  ASSERT_FALSE(json["segments"].empty());
  const auto& top = json["segments"][0];
  EXPECT_EQ(top["start"].size(), 2u);
  EXPECT_EQ(top["end"].size(), 2u);
  EXPECT_GE(top["count"].get<int>(), json["segments"].back()["count"].get<int>());
  EXPECT_GT(json["transitions"].get<int>(), 0);
  for (const char* stage : {"scan", "select", "collinear", "total"}) EXPECT_TRUE(json["timing_us"].contains(stage));
}

TEST_F(Cli, RobustModeIsTheDefaultAndItsJsonShape) {
  const CliRun r = run("detect " + path("good.png"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json["mode"], "robust");
  EXPECT_EQ(json["params"]["grouping"]["min_support"], 4);
  EXPECT_TRUE(json["trigger"].is_number_integer());
  EXPECT_TRUE(json["field_boundary"].is_array());
  EXPECT_TRUE(json["rejected"].is_object());
  for (const char* stage : {"scan", "candidates", "grouping", "total"}) EXPECT_TRUE(json["timing_us"].contains(stage));
  // The rectangle's outline is a step, not a stripe: a grey rectangle holds no painted line.
  EXPECT_TRUE(json["segments"].empty());
  // A white line on green: one segment with its width, support and confidence.
  Image line(200, 120, PixelFormat::rgb8);
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 200; ++x) {
      std::uint8_t* p = line.row(y) + 3 * x;
      const bool white = y >= 58 && y <= 62;
      p[0] = white ? 230 : 40, p[1] = white ? 230 : 130, p[2] = white ? 230 : 45;
    }
  write_bytes("line.png", io::encode_png(line.view()));
  const auto segments = nlohmann::json::parse(run("detect " + path("line.png")).out)["segments"];
  ASSERT_EQ(segments.size(), 1u);
  EXPECT_NEAR(segments[0]["start"][1].get<double>(), 60, 0.5);
  EXPECT_NEAR(segments[0]["width"].get<double>(), 5, 1.5);
  EXPECT_GT(segments[0]["support"].get<int>(), 10);
  EXPECT_GT(segments[0]["confidence"].get<double>(), 0.5);
  EXPECT_LE(segments[0]["confidence"].get<double>(), 1.0);
}

TEST_F(Cli, FormatsAgreeAndSeveralImagesGiveOneLineEach) {
  const CliRun r = run("detect " + path("good.png") + " " + path("good.pgm") + " " + path("good.jpg"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(count_lines(r.out), 3);
  std::istringstream lines(r.out);
  std::string png_line, pgm_line, jpg_line;
  std::getline(lines, png_line);
  std::getline(lines, pgm_line);
  std::getline(lines, jpg_line);
  const auto png = nlohmann::json::parse(png_line), pgm = nlohmann::json::parse(pgm_line);
  EXPECT_EQ(png["segments"], pgm["segments"]);
  EXPECT_EQ(nlohmann::json::parse(jpg_line)["width"], 320);
}

TEST_F(Cli, GoodImagesStillProduceResultsBesideBadOnes) {
  write_text("broken.png", "\x89PNG\r\n\x1a\n cut short");
  const CliRun r =
      run("detect --mode paper " + path("missing.png") + " " + path("good.png") + " " + path("broken.png"));
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(count_lines(r.out), 1);
  EXPECT_EQ(nlohmann::json::parse(r.out)["image"], path("good.png"));
  EXPECT_EQ(count_lines(r.err), 2) << r.err;
  EXPECT_NE(r.err.find(path("missing.png") + ": no such file"), std::string::npos);
  EXPECT_NE(r.err.find(path("broken.png") + ": "), std::string::npos);
}

TEST_F(Cli, EveryBadImageIsAOneLineInputError) {
  const Image small = test::noise_image(32, 32, 5);
  const auto png = io::encode_png(small.view());
  const auto jpeg = io::encode_jpeg(small.view());
  const auto pgm = io::encode_pnm(small.view());
  write_text("empty.png", "");
  write_text("unknown.img", "GIF89a and then some");
  write_truncated("cut.png", png, png.size() / 2);
  write_truncated("cut.jpg", jpeg, jpeg.size() / 2);
  write_truncated("cut.pgm", pgm, pgm.size() - 10);
  write_text("maxval0.pgm", "P5 2 2 0\nabcd");
  write_text("liar.pgm", "P5 100 100 255\nonly a few bytes");
  write_text("zero.pgm", "P5 0 10 255\n");
  write_text("huge.pgm", "P5 100000 10 255\n");
  expect_one_line_error("detect " + path("missing.png"), 3, "no such file");
  // A folder is its images (test_cli_batch.cpp); one without any is a usage error.
  std::filesystem::create_directories(dir_ / "empty");
  expect_one_line_error("detect " + path("empty"), 2, "empty: no images");
  expect_one_line_error("detect " + path("empty.png"), 3, "empty.png: file is empty");
  expect_one_line_error("detect " + path("unknown.img"), 3, "unknown image format");
  expect_one_line_error("detect " + path("cut.png"), 3, "cut.png: truncated PNG: the file ends inside a chunk");
  expect_one_line_error("detect " + path("cut.jpg"), 3, "cut.jpg: malformed or truncated JPEG");
  expect_one_line_error("detect " + path("cut.pgm"), 3, "cut.pgm: truncated PNM");
  expect_one_line_error("detect " + path("maxval0.pgm"), 3, "maxval 0");
  expect_one_line_error("detect " + path("liar.pgm"), 3, "truncated PNM: header says 100x100");
  expect_one_line_error("detect " + path("zero.pgm"), 3, "zero width or height");
  expect_one_line_error("detect " + path("huge.pgm"), 3, "exceeds the cap");
}

TEST_F(Cli, EveryParameterOutOfRangeFromFlagsIsAUsageError) {
  const std::string image = " --mode paper " + path("good.png");
  expect_one_line_error("detect --rays 1" + image, 2, "detection_lines.ray_count");
  expect_one_line_error("detect --rays -5" + image, 2, "detection_lines.ray_count");
  expect_one_line_error("detect --rays 5000" + image, 2, "detection_lines.ray_count");
  expect_one_line_error("detect --trigger 256" + image, 2, "transitions.trigger");
  expect_one_line_error("detect --trigger -1" + image, 2, "transitions.trigger");
  expect_one_line_error("detect --cell 0" + image, 2, "selection_grid.cell_size");
  expect_one_line_error("detect --cell -20" + image, 2, "selection_grid.cell_size");
  expect_one_line_error("detect --tolerance -1" + image, 2, "collinearity.tolerance");
  expect_one_line_error("detect --tolerance nan" + image, 2, "collinearity.tolerance");
  expect_one_line_error("detect --tolerance inf" + image, 2, "collinearity.tolerance");
  expect_one_line_error("detect --max-search-points -1" + image, 2, "collinearity.max_search_points");
  expect_one_line_error("detect --origin middle" + image, 2, "--origin");
  expect_one_line_error("detect --origin -3,5" + image, 2, "detection_lines.origin");
  expect_one_line_error("detect --rays abc" + image, 2, "--rays");
  expect_one_line_error("detect --no-such-flag" + image, 2, "no-such-flag");
  expect_one_line_error("detect", 2, "images");
  expect_one_line_error("", 2, "subcommand");
  expect_one_line_error("detect --mode fancy " + path("good.png"), 2, "--mode");
  // The paper's flags do not silently do nothing in robust mode.
  expect_one_line_error("detect --trigger 40 " + path("good.png"), 2, "--trigger applies to --mode paper");
  expect_one_line_error("detect --origin centre " + path("good.png"), 2, "--origin applies to --mode paper");
  // An origin outside this image is a parameter error (exit 2), though only the image shows it.
  expect_one_line_error("detect --origin 400,10" + image, 2, "lies outside the 320x200 image");
}

TEST_F(Cli, EveryParameterOutOfRangeFromYamlIsAUsageError) {
  const std::string image = " --mode paper " + path("good.png");
  const auto yaml_error = [&](const std::string& yaml, const std::string& what) {
    write_text("config.yaml", yaml);
    expect_one_line_error("detect --config " + path("config.yaml") + image, 2, what);
  };
  yaml_error("detection_lines: {ray_count: 1}", "config.yaml: detection_lines.ray_count must be in 2..1024, got 1");
  yaml_error("detection_lines: {ray_count: -64}", "detection_lines.ray_count");
  yaml_error("detection_lines: {ray_count: 2.5}", "detection_lines.ray_count: expected an integer, got '2.5'");
  yaml_error("detection_lines: {origin: sideways}", "detection_lines.origin");
  yaml_error("transitions: {trigger: 300}", "transitions.trigger must be in 0..255, got 300");
  yaml_error("transitions: {trigger: -2}", "transitions.trigger");
  yaml_error("selection_grid: {cell_size: 0}", "selection_grid.cell_size");
  yaml_error("collinearity: {tolerance: .nan}", "collinearity.tolerance");
  yaml_error("collinearity: {tolerance: -0.5}", "collinearity.tolerance");
  yaml_error("collinearity: {tolerance: five}", "collinearity.tolerance: expected a number, got 'five'");
  yaml_error("collinearity: {max_search_points: -3}", "collinearity.max_search_points");
  yaml_error("transitions: {trigger: 50, triger: 3}", "config.yaml: transitions.triger: unknown key");
  yaml_error("detection_line: {ray_count: 64}", "detection_line: unknown key");
  yaml_error("transitions: 50", "transitions: expected a mapping");
  yaml_error("transitions: {trigger: [1, 2]}", "transitions.trigger: expected a single value");
  yaml_error("transitions: {trigger: 50\nselection_grid: [", "malformed YAML");
  yaml_error("mode: fancy", "mode: mode must be robust or paper, got 'fancy'");
  yaml_error("grouping: {min_support: 1}", "grouping.min_support must be in 2..10000, got 1");
  yaml_error("stripes: {trigger_min: 300}", "stripes.trigger_min must be in 1..255");
  yaml_error("stripes: {noise_factor: .nan}", "stripes.noise_factor");
  yaml_error("stripes: {signal: blue}", "stripes.signal: expected luma or min_channel, got 'blue'");
  yaml_error("stripes: {box_radius_max: 20}", "stripes.box_radius_max must be in 0..8, got 20\n");
  yaml_error("scan: {pattern: spiral}", "scan.pattern: expected grid or radial, got 'spiral'");
  yaml_error("scan: {column_spacing: -4}", "scan.column_spacing");
  yaml_error("boundary: {enabled: maybe}", "boundary.enabled: expected true or false");
  yaml_error("grouping: {min_supprt: 3}", "grouping.min_supprt: unknown key");
  expect_one_line_error("detect --config " + path("none.yaml") + image, 2, "none.yaml");
}

TEST_F(Cli, ConfigPrecedenceDefaultsThenFileThenFlags) {
  write_text("config.yaml", "transitions:\n  trigger: 30\nselection_grid:\n  cell_size: 10\n");
  const CliRun robust = run("config");
  ASSERT_EQ(robust.exit_code, 0) << robust.err;
  EXPECT_NE(robust.out.find("mode: robust"), std::string::npos) << robust.out;
  EXPECT_NE(robust.out.find("min_support: 4"), std::string::npos) << robust.out;
  // Each value with its range, unit and meaning from the parameter table, in the table's order.
  EXPECT_NE(
      robust.out.find("  run_fraction: 0.25  # (0, 1] of the height: a non-carpet run this long ends the carpet\n"),
      std::string::npos)
      << robust.out;
  EXPECT_LT(robust.out.find("scan:"), robust.out.find("stripes:"));
  EXPECT_LT(robust.out.find("stripes:"), robust.out.find("boundary:"));
  EXPECT_LT(robust.out.find("boundary:"), robust.out.find("grouping:"));
  EXPECT_NE(robust.out.find("signal: min_channel"), std::string::npos) << robust.out;
  write_text("robust.yaml", robust.out);
  EXPECT_EQ(run("config --config " + path("robust.yaml")).out, robust.out);
  write_text("config.yaml", "mode: paper\ntransitions:\n  trigger: 30\nselection_grid:\n  cell_size: 10\n");
  const CliRun defaults = run("config --mode paper");
  ASSERT_EQ(defaults.exit_code, 0) << defaults.err;
  EXPECT_NE(defaults.out.find("trigger: 50"), std::string::npos) << defaults.out;
  EXPECT_NE(defaults.out.find("ray_count: 64"), std::string::npos);
  const CliRun file = run("config --config " + path("config.yaml"));
  EXPECT_NE(file.out.find("trigger: 30"), std::string::npos) << file.out;
  EXPECT_NE(file.out.find("cell_size: 10"), std::string::npos);
  const CliRun flags = run("config --config " + path("config.yaml") + " --trigger 70 --origin centre");
  EXPECT_NE(flags.out.find("trigger: 70"), std::string::npos) << flags.out;
  EXPECT_NE(flags.out.find("cell_size: 10"), std::string::npos);
  EXPECT_NE(flags.out.find("origin: centre"), std::string::npos);
  // The printed config is itself a valid config that reproduces the same result.
  write_text("printed.yaml", flags.out);
  const CliRun again = run("config --config " + path("printed.yaml"));
  EXPECT_EQ(again.out, flags.out);
  // detect reports what it used.
  const CliRun detect = run("detect --config " + path("config.yaml") + " --rays 33 " + path("good.png"));
  const auto json = nlohmann::json::parse(detect.out);
  EXPECT_EQ(json["params"]["transitions"]["trigger"], 30);
  EXPECT_EQ(json["params"]["detection_lines"]["ray_count"], 33);
  const CliRun pixel = run("config --mode paper --origin 10,20");
  EXPECT_NE(pixel.out.find("origin: [10, 20]"), std::string::npos) << pixel.out;
}

TEST_F(Cli, JsonFileAndDebugFigures) {
  const CliRun r = run("detect --mode paper " + path("good.png") + " " + path("good.pgm") + " --json " +
                       path("out.json") + " --debug-dir " + path("figures"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(count_lines(slurp(dir_ / "out.json")), 2);
  // good.png and good.pgm share the stem "good": the second gets "good-2".
  for (const char* stem : {"good", "good-2"}) {
    for (const char* figure : {"fig3_detection_lines", "fig4_transitions", "fig5_selection_grid", "fig8_segments"}) {
      const fs::path png = dir_ / "figures" / (std::string(stem) + "." + figure + ".png");
      ASSERT_TRUE(fs::exists(png)) << png;
      const Image image = io::read_image(png.string());
      EXPECT_EQ(image.width(), 320);
      EXPECT_EQ(image.format(), PixelFormat::rgb8);
    }
  }
  const CliRun robust =
      run("detect " + path("good.png") + " --json " + path("robust.json") + " --debug-dir " + path("robust"));
  ASSERT_EQ(robust.exit_code, 0) << robust.err;
  for (const char* figure : {"robust_candidates", "robust_segments"}) {
    EXPECT_TRUE(fs::exists(dir_ / "robust" / (std::string("good.") + figure + ".png"))) << figure;
  }
}

TEST_F(Cli, UnwritableOutputsAreOutputErrors) {
  write_text("file", "x");
  expect_one_line_error("detect " + path("good.png") + " --json " + path("file") + "/out.json", 5, "cannot write");
  expect_one_line_error("detect " + path("good.png") + " --debug-dir " + path("file") + "/figs", 5, "debug folder");
}

TEST_F(Cli, HelpAndVersion) {
  for (const char* arguments : {"--help", "detect --help", "config --help"}) {
    const CliRun r = run(arguments);
    EXPECT_EQ(r.exit_code, 0) << arguments;
    EXPECT_NE(r.out.find("--"), std::string::npos) << arguments;
  }
  EXPECT_NE(run("detect --help").out.find("--trigger"), std::string::npos);
  const CliRun version = run("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_NE(version.out.find("fieldline 0."), std::string::npos) << version.out;
}

TEST_F(Cli, BundledSampleRuns) {
  const CliRun r = run(std::string("detect ") + FIELDLINE_DATA_DIR + "/samples/torso21_1.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json["width"], 800);
  EXPECT_FALSE(json["segments"].empty());
}

TEST_F(Cli, RenderWritesImagesWithTruthThatEvalReads) {
  const CliRun render =
      run("render --camera " + camera_file() +
          " --pose -3,0.5,0.2 --size 320x200 --look noisy --seed 4 --count 2 --out " + path("scenes"));
  ASSERT_EQ(render.exit_code, 0) << render.err;
  EXPECT_EQ(count_lines(render.out), 2);
  const auto truth = nlohmann::json::parse(slurp(dir_ / "scenes" / "render_0000.truth.json"));
  EXPECT_EQ(truth["width"], 320);
  EXPECT_EQ(truth["look"], "noisy");
  EXPECT_EQ(truth["camera"]["type"], "pinhole");
  EXPECT_FALSE(truth["lines"].empty());
  EXPECT_FALSE(truth["limits"].empty());
  EXPECT_EQ(truth["lines"][0]["samples"][0].size(), 3u);
  const Image image = io::read_image((dir_ / "scenes" / "render_0000.png").string());
  EXPECT_EQ(image.width(), 320);
  EXPECT_EQ(image.format(), PixelFormat::grey8);

  const CliRun detect = run("detect " + path("scenes/render_0000.png") + " --json " + path("det.json"));
  ASSERT_EQ(detect.exit_code, 0) << detect.err;
  const CliRun eval =
      run("eval --truth " + path("scenes/render_0000.truth.json") + " --detections " + path("det.json"));
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  const auto score = nlohmann::json::parse(eval.out);
  for (const char* key : {"precision", "recall", "f1", "endpoint_error_px", "fragmentation"})
    EXPECT_TRUE(score.contains(key));
  EXPECT_GT(score["truth_length_px"].get<double>(), 0);
}

TEST_F(Cli, RobustModeTakesACameraForTheExpectedWidths) {
  const CliRun r = run("render --camera " + camera_file() +
                       " --pose -3,0.5,0.2 --size 320x200 --look clean --colour --out " + path("s"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const CliRun with = run("detect --camera " + camera_file() + " " + path("s/render_0000.png"));
  ASSERT_EQ(with.exit_code, 0) << with.err;
  const CliRun without = run("detect " + path("s/render_0000.png"));
  ASSERT_EQ(without.exit_code, 0) << without.err;
  const auto a = nlohmann::json::parse(with.out), b = nlohmann::json::parse(without.out);
  EXPECT_FALSE(a["segments"].empty());
  // The camera's widths are not the linear rule's: other stripes are too wide, other segments form.
  EXPECT_NE(a["rejected"]["too_wide"], b["rejected"]["too_wide"]);
  EXPECT_NE(a["segments"], b["segments"]);
  expect_one_line_error("detect --mode paper --camera " + camera_file() + " " + path("s/render_0000.png"), 2,
                        "--camera applies to robust mode");
}

TEST_F(Cli, RenderSequenceIsARobotTrajectoryWithOdometryAndKidnaps) {
  const CliRun r =
      run("render --camera " + camera_file() +
          " --size 80x60 --sequence 12 --fps 10 --max-speed 1.0 --kidnap-at 6 --seed 3 --out " + path("seq"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count_lines(r.out), 12);
  const auto sequence = nlohmann::json::parse(slurp(dir_ / "seq" / "sequence.json"));
  EXPECT_EQ(sequence["field"], "msl");
  EXPECT_EQ(sequence["frame_rate"], 10.0);
  EXPECT_EQ(sequence["camera"]["type"], "pinhole");
  EXPECT_EQ(sequence["camera"]["width"], 80);
  EXPECT_EQ(sequence["kidnap_frames"], nlohmann::json::array({6}));
  const auto& noise = sequence["odometry_noise"];
  EXPECT_TRUE(noise["model"].is_string());
  for (const char* key :
       {"translation_per_metre", "translation_floor", "rotation_per_radian", "rotation_floor", "rotation_per_metre"}) {
    EXPECT_TRUE(noise[key].is_number()) << key;
  }
  const auto& steps = sequence["steps"];
  ASSERT_EQ(steps.size(), 12u);
  EXPECT_EQ(steps[0]["odometry"], (nlohmann::json{{"dx", 0.0}, {"dy", 0.0}, {"dtheta", 0.0}}));
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const auto& step = steps[i];
    EXPECT_EQ(step["frame"], static_cast<int>(i));
    EXPECT_NEAR(step["time"].get<double>(), 0.1 * static_cast<double>(i), 1e-12);
    const std::string name = "step_" + std::to_string(10000 + i).substr(1);
    EXPECT_EQ(step["image"], name + ".png");
    EXPECT_EQ(step["truth"], name + ".truth.json");
    EXPECT_TRUE(fs::exists(dir_ / "seq" / step["image"].get<std::string>()));
    EXPECT_TRUE(fs::exists(dir_ / "seq" / step["truth"].get<std::string>()));
    EXPECT_EQ(step["kidnapped"], i == 6);
    if (i == 0) continue;
    const auto &a = steps[i - 1]["pose"], &b = step["pose"];
    const double jump =
        std::hypot(b["x"].get<double>() - a["x"].get<double>(), b["y"].get<double>() - a["y"].get<double>());
    const auto& odometry = step["odometry"];
    const double measured = std::hypot(odometry["dx"].get<double>(), odometry["dy"].get<double>());
    // At most 1 m/s over 0.1 s, except the kidnap, which the odometry does not show.
    if (i == 6) {
      EXPECT_GE(jump, 2.0);
    } else {
      EXPECT_LE(jump, 0.1 + 1e-9) << i;
    }
    EXPECT_LE(measured, 0.1 + 0.02) << i;
  }
  EXPECT_TRUE(fs::exists(dir_ / "seq" / "step_0011.png"));
  const auto truth = nlohmann::json::parse(slurp(dir_ / "seq" / "step_0006.truth.json"));
  EXPECT_EQ(truth["pose"], steps[6]["pose"]);
  // The same seed renders the same trajectory.
  ASSERT_EQ(run("render --camera " + camera_file() +
                " --size 80x60 --sequence 12 --fps 10 --max-speed 1.0 --kidnap-at 6 "
                "--seed 3 --out " +
                path("again"))
                .exit_code,
            0);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "again" / "sequence.json"))["steps"], steps);
}

TEST_F(Cli, SequenceStepNamesKeepFourDigitsAndGrowPastTenThousandFrames) {
  EXPECT_EQ(cli::sequence_step_name(5, 12), "step_0005");
  EXPECT_EQ(cli::sequence_step_name(9999, 10000), "step_9999");
  EXPECT_EQ(cli::sequence_step_name(5, 10001), "step_00005");
  EXPECT_EQ(cli::sequence_step_name(10000, 10001), "step_10000");
  EXPECT_EQ(cli::sequence_step_name(99999, 100000), "step_99999");
}

TEST_F(Cli, RenderSequenceFlagErrors) {
  const std::string render = "render --camera " + camera_file() + " --size 80x60 --out " + path("x");
  expect_one_line_error(render + " --fps 10", 2, "--fps");
  expect_one_line_error(render + " --kidnap-at 3", 2, "--kidnap-at");
  expect_one_line_error(render + " --sequence 10 --fps 0", 2, "--fps: frame_rate must be positive");
  expect_one_line_error(render + " --sequence 10 --max-speed -1", 2, "--max-speed: max_speed must be positive");
  expect_one_line_error(render + " --sequence 10 --kidnap-at 10", 2,
                        "--kidnap-at: kidnap_frames: frame 10 is beyond the last frame 9");
  expect_one_line_error(render + " --sequence 10 --kidnap-at 0", 2, "--kidnap-at");
  expect_one_line_error(render + " --sequence 10 --kidnap-at 3,3", 2, "strictly increasing");
  expect_one_line_error(render + " --sequence 10 --kidnap-at 3,x", 2, "--kidnap-at");
  EXPECT_FALSE(fs::exists(dir_ / "x" / "sequence.json"));
}

// 13 frames at the origin, a kidnap at frame 1. The localizer: frame 0 exact, frame 1 1 m and 90
// degrees off, frame 2 failed, frames 3-12 0.1 m off. Position errors of the 12 estimates:
// 0, ten times 0.1, 1.0: median 0.1; p95 at rank 0.95 * 11 = 10.45: 0.1 + 0.45 * 0.9 = 0.505.
// Heading: eleven 0 and one 90: median 0, p95 0.45 * 90 = 40.5. Off: frames 1 and 2, 2 of 13.
// Recovery: frames 3-12 are the first 10 good ones in a row, 2 frames after the kidnap.
class EvalLocalization : public Cli {
 protected:
  void SetUp() override {
    Cli::SetUp();
    nlohmann::json steps = nlohmann::json::array();
    for (int i = 0; i < 13; ++i) {
      const std::string name = "step_" + std::to_string(10000 + i).substr(1);
      steps.push_back({{"frame", i},
                       {"time", i / 30.0},
                       {"image", name + ".png"},
                       {"truth", name + ".truth.json"},
                       {"pose", {{"x", 0.0}, {"y", 0.0}, {"theta", 0.0}}},
                       {"odometry", {{"dx", 0.0}, {"dy", 0.0}, {"dtheta", 0.0}}},
                       {"kidnapped", i == 1}});
    }
    write_text("sequence.json",
               nlohmann::json{{"field", "msl"}, {"frame_rate", 30}, {"kidnap_frames", {1}}, {"steps", steps}}.dump());
    std::string lines = "{\"frame\": 0, \"pose\": {\"x\": 0, \"y\": 0, \"theta\": 0}, \"quality\": 1}\n";
    lines += "{\"frame\": 1, \"pose\": {\"x\": 0, \"y\": 1, \"theta\": 1.5707963267948966}}\n";
    lines += "{\"frame\": 2, \"image\": \"step_0002.png\", \"error\": \"no lines in view\"}\n\n";
    // Frame 3 by its image only, with the folder the localizer saw it in.
    lines += "{\"image\": \"/data/seq/step_0003.png\", \"pose\": {\"x\": 0.1, \"y\": 0, \"theta\": 0}}\n";
    for (int i = 12; i >= 4; --i) {
      lines += "{\"frame\": " + std::to_string(i) + ", \"pose\": {\"x\": 0, \"y\": -0.1, \"theta\": 0}}\n";
    }
    write_text("result.ndjson", lines);
  }
  std::string args() const {
    return "eval --localization " + path("result.ndjson") + " --sequence " + path("sequence.json");
  }
};

TEST_F(EvalLocalization, TableWithHandComputedStatistics) {
  const CliRun r = run(args());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find(path("result.ndjson")), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| 13 | 12 | 1 | 0.100 | 0.505 | 0.00 | 40.50 | 15.4 % (2) |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("worst frame: 1 (position error 1.000 m, heading error 90.00 deg)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| 1 | 2 |"), std::string::npos) << r.out;
}

TEST_F(EvalLocalization, JsonWithHandComputedStatistics) {
  const CliRun r = run(args() + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(count_lines(r.out), 1);
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json["result"], path("result.ndjson"));
  EXPECT_EQ(json["frames"], 13);
  EXPECT_EQ(json["estimated"], 12);
  EXPECT_EQ(json["without_estimate"], 1);
  EXPECT_NEAR(json["position_error_m"]["median"].get<double>(), 0.1, 1e-9);
  EXPECT_NEAR(json["position_error_m"]["p95"].get<double>(), 0.505, 1e-9);
  EXPECT_NEAR(json["heading_error_deg"]["median"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(json["heading_error_deg"]["p95"].get<double>(), 40.5, 1e-9);
  EXPECT_EQ(json["worst"]["frame"], 1);
  EXPECT_NEAR(json["worst"]["heading_error_deg"].get<double>(), 90, 1e-9);
  EXPECT_EQ(json["off_frames"], 2);
  EXPECT_EQ(json["off_share"].get<double>(), 0.1538);  // 2 / 13, to the 4 digits it means
  EXPECT_EQ(json["off_threshold_m"], 0.3);
  EXPECT_EQ(json["recovery_hold_frames"], 10);
  ASSERT_EQ(json["kidnaps"].size(), 1u);
  EXPECT_EQ(json["kidnaps"][0], (nlohmann::json{{"frame", 1}, {"recovered", true}, {"frames_to_recover", 2}}));
}

TEST_F(EvalLocalization, NotRecoveredAndNoEstimates) {
  // Only the first three frames: no estimate from frame 3 on, so the kidnap is never recovered.
  std::istringstream all(slurp(dir_ / "result.ndjson"));
  std::string head, line;
  for (int i = 0; i < 3 && std::getline(all, line); ++i) head += line + "\n";
  write_text("result.ndjson", head);
  const CliRun r = run(args());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("| 1 | not recovered |"), std::string::npos) << r.out;
  const auto json = nlohmann::json::parse(run(args() + " --format json").out);
  EXPECT_EQ(json["kidnaps"][0]["recovered"], false);
  EXPECT_TRUE(json["kidnaps"][0]["frames_to_recover"].is_null());
  EXPECT_EQ(json["without_estimate"], 11);
  write_text("result.ndjson", "");
  const auto empty = nlohmann::json::parse(run(args() + " --format json").out);
  EXPECT_TRUE(empty["position_error_m"]["median"].is_null());
  EXPECT_TRUE(empty["worst"].is_null());
  EXPECT_EQ(empty["off_share"], 1.0);
}

TEST_F(EvalLocalization, ARenderedSequenceScoredAgainstItsOwnTruthIsPerfect) {
  ASSERT_EQ(run("render --camera " + camera_file() + " --size 80x60 --sequence 15 --kidnap-at 4 --out " + path("seq"))
                .exit_code,
            0);
  const auto sequence = nlohmann::json::parse(slurp(dir_ / "seq" / "sequence.json"));
  std::string lines;
  for (const auto& step : sequence["steps"]) {
    lines += nlohmann::json{{"frame", step["frame"]}, {"image", step["image"]}, {"pose", step["pose"]}}.dump() + "\n";
  }
  write_text("perfect.ndjson", lines);
  const CliRun r = run("eval --localization " + path("perfect.ndjson") + " --sequence " + path("seq/sequence.json") +
                       " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json["position_error_m"]["p95"], 0.0);
  EXPECT_EQ(json["off_frames"], 0);
  EXPECT_EQ(json["kidnaps"][0], (nlohmann::json{{"frame", 4}, {"recovered", true}, {"frames_to_recover", 0}}));
}

TEST_F(EvalLocalization, BadInputsAreOneLineUsageErrors) {
  const std::string result = " --localization " + path("result.ndjson");
  const std::string sequence = " --sequence " + path("sequence.json");
  expect_one_line_error("eval" + result, 2, "needs both --localization");
  expect_one_line_error("eval" + sequence, 2, "needs both --localization");
  expect_one_line_error("eval" + result + sequence + " --truth " + path("t.json"), 2, "exactly one of");
  expect_one_line_error("eval" + result + " --sequence " + path("none.json"), 2, "none.json: cannot open");
  expect_one_line_error("eval --localization " + path("none.ndjson") + sequence, 2, "none.ndjson: cannot open");
  expect_one_line_error(args() + " --format yaml", 2, "--format");
  const auto bad_sequence = [&](const std::string& text, const std::string& what) {
    write_text("bad_sequence.json", text);
    expect_one_line_error("eval" + result + " --sequence " + path("bad_sequence.json"), 2,
                          "bad_sequence.json: " + what);
  };
  // The command reads sequences with the library's loader (fieldline::config::load_sequence_file).
  const std::string pose = "\"pose\": {\"x\": 0, \"y\": 0, \"theta\": 0}";
  bad_sequence("{\"steps\": [", "not JSON");
  bad_sequence("{\"field\": \"msl\"}", "not a sequence file");
  bad_sequence("{\"steps\": []}", "not a sequence file");
  bad_sequence("{\"steps\": [{\"image\": \"a.png\"}]}", "step 0: needs a 'pose'");
  bad_sequence("{\"steps\": [{\"image\": \"a.png\", \"pose\": {\"x\": 0, \"y\": \"1\", \"theta\": 0}}]}",
               "step 0: pose: 'y' must be a finite number");
  bad_sequence("{\"steps\": [{\"frame\": 3, \"image\": \"a.png\", " + pose + "}]}", "step 0: 'frame' must be");
  bad_sequence("{\"steps\": [{" + pose + "}]}", "step 0: needs an 'image' file name");
  bad_sequence("{\"kidnap_frames\": [4], \"steps\": [{\"image\": \"a.png\", " + pose + "}]}",
               "'kidnap_frames' must be frame indices");
  bad_sequence("{\"steps\": [{\"image\": \"a.png\", \"kidnapped\": 1, " + pose + "}]}",
               "step 0: 'kidnapped' must be true or false");
  const auto bad_result = [&](const std::string& text, const std::string& what) {
    write_text("bad.ndjson", text);
    expect_one_line_error("eval --localization " + path("bad.ndjson") + sequence, 2, "bad.ndjson:" + what);
  };
  const std::string good = "{\"frame\": 0, \"pose\": {\"x\": 0, \"y\": 0, \"theta\": 0}}\n";
  bad_result(good + "{\"frame\": 1, \"pose\": \n", "2: not JSON");
  bad_result(good + "\n[1, 2]\n", "3: expected a JSON object");
  bad_result(good + "{\"frame\": \"1\", \"pose\": {\"x\": 0, \"y\": 0, \"theta\": 0}}\n",
             "2: 'frame' must be an integer");
  bad_result(good + "{\"frame\": 1.5, \"pose\": {\"x\": 0, \"y\": 0, \"theta\": 0}}\n",
             "2: 'frame' must be an integer");
  bad_result("{\"frame\": 13, \"pose\": {\"x\": 0, \"y\": 0, \"theta\": 0}}\n",
             "1: frame 13 is outside the sequence's frames 0 to 12");
  bad_result("{\"frame\": -1, \"error\": \"x\"}\n", "1: frame -1 is outside");
  bad_result(good + good, "2: frame 0 again (first on line 1)");
  bad_result(good + "{\"image\": \"step_0000.png\", \"error\": \"late\"}\n", "2: frame 0 again");
  bad_result("{\"image\": \"other.png\", \"pose\": {\"x\": 0, \"y\": 0, \"theta\": 0}}\n",
             "1: image 'other.png' is not in the sequence");
  bad_result("{\"image\": 7, \"pose\": {\"x\": 0, \"y\": 0, \"theta\": 0}}\n", "1: 'image' must be a string");
  bad_result("{\"pose\": {\"x\": 0, \"y\": 0, \"theta\": 0}}\n", "1: needs a 'frame' or an 'image'");
  bad_result("{\"frame\": 0}\n", "1: needs a 'pose' (or an 'error')");
  bad_result("{\"frame\": 0, \"pose\": {\"x\": 0, \"y\": 0}}\n", "1: 'pose' needs finite numbers x, y and theta");
  bad_result("{\"frame\": 0, \"pose\": [0, 0, 0]}\n", "1: 'pose' needs finite numbers");
  bad_result("{\"frame\": 0, \"error\": 3}\n", "1: 'error' must be a string");
}

TEST_F(EvalLocalization, HelpStatesTheRecoveryDefinition) {
  const CliRun r = run("eval --help");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("--localization"), std::string::npos);
  EXPECT_NE(r.out.find("10 consecutive frames"), std::string::npos) << r.out;
  EXPECT_NE(run("render --help").out.find("--kidnap-at"), std::string::npos);
}

TEST_F(Cli, RenderAndEvalBadInputs) {
  const std::string camera = " --camera " + camera_file() + " --out " + path("x");
  expect_one_line_error("render" + camera + " --look foggy", 2, "unknown look 'foggy'");
  expect_one_line_error("render" + camera + " --pose 1,2", 2, "--pose");
  expect_one_line_error("render" + camera + " --size 0x10", 2, "size");
  expect_one_line_error("render" + camera + " --field rugby", 2, "rugby");
  expect_one_line_error("render --camera " + path("none.yaml") + " --out " + path("x"), 2, "none.yaml");
  write_text("cam.yaml", "type: pinhole\nfx: -3\n");
  expect_one_line_error("render --camera " + path("cam.yaml") + " --out " + path("x"), 2, "fx and fy must be positive");
  write_text("tall.yaml", "type: pinhole\nwidth: 1\nheight: 2147483647\n");
  expect_one_line_error("render --camera " + path("tall.yaml") + " --out " + path("x"), 2,
                        "width and height must be in 1..16384, got 1x2147483647");
  write_text("cam2.yaml", "type: pinhole\nfocal: 3\n");
  expect_one_line_error("render --camera " + path("cam2.yaml") + " --out " + path("x"), 2, "focal: unknown key");
  write_text("det.json", "{\"segments\": []}");
  write_text("bad.json", "{\"width\": 10");
  expect_one_line_error("eval --truth " + path("bad.json") + " --detections " + path("det.json"), 3, "malformed JSON");
  expect_one_line_error("eval --truth " + path("det.json") + " --detections " + path("det.json"), 3,
                        "not a ground-truth file");
  expect_one_line_error("eval --detections " + path("det.json"), 2, "exactly one of");
  expect_one_line_error("eval --mask " + path("missing.png") + " --detections " + path("det.json"), 3, "no such file");
}

TEST_F(Cli, EvalAgainstAMask) {
  Image mask(60, 40, PixelFormat::grey8, 255);
  for (int y = 19; y <= 21; ++y)
    for (int x = 5; x < 55; ++x) mask.row(y)[x] = 127;
  write_bytes("mask.png", io::encode_png(mask.view()));
  write_text("det.json", "{\"segments\": [{\"start\": [5, 20], \"end\": [54, 20], \"count\": 3}]}");
  const CliRun r = run("eval --mask " + path("mask.png") + " --line-value 127 --detections " + path("det.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto score = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(score["precision"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(score["recall"].get<double>(), 1.0);
}

TEST_F(Cli, SuiteRunsBuiltInAndExternalDetectorsAlike) {
  write_text("suite.yaml", "name: tiny\nfield: msl\ncamera: " + camera_file() +
                               "\nseed: 3\nscenes_per_look: 2\nlooks: [clean, dim]\nsizes: [160x100]\n");
  const CliRun table = run("eval --suite " + path("suite.yaml"));
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("| clean | 160x100 | 2 |"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("| dim | 160x100 | 2 |"), std::string::npos) << table.out;
  const CliRun builtin = run("eval --suite " + path("suite.yaml") + " --format json");
  const CliRun external = run("eval --suite " + path("suite.yaml") + " --format json --cmd '" +
                              std::string(FIELDLINE_EXE) + " detect {image}'");
  ASSERT_EQ(external.exit_code, 0) << external.err;
  const auto a = nlohmann::json::parse(builtin.out), b = nlohmann::json::parse(external.out);
  ASSERT_EQ(a["rows"].size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    // The external run reads detect's JSON, whose coordinates are rounded to 1/1000 px.
    EXPECT_NEAR(a["rows"][i]["f1"].get<double>(), b["rows"][i]["f1"].get<double>(), 1e-4);
    EXPECT_EQ(a["rows"][i]["segments"], b["rows"][i]["segments"]);
  }
  // Robust mode is the default and finds nearly every line of the clean scenes; paper mode
  // finds none in the dim ones.
  EXPECT_GT(a["rows"][0]["f1"].get<double>(), 0.9);
  const auto paper =
      nlohmann::json::parse(run("eval --suite " + path("suite.yaml") + " --format json --mode paper").out);
  EXPECT_EQ(paper["rows"][1]["f1"].get<double>(), 0.0);
  // Absolute paths in a suite file are kept; a missing camera is a usage error.
  write_text("broken.yaml", "camera: nowhere.yaml\nsizes: [160x100]\n");
  expect_one_line_error("eval --suite " + path("broken.yaml"), 2, "nowhere.yaml");
}

TEST_F(Cli, SuiteGreyGivesTheDetectorGreyScenes) {
  // --grey converts each colour scene before the detector: an external detector's kept images
  // are grey8 with it and rgb8 without, and the built-in detector's rows differ from colour's.
  write_text("suite.yaml", "name: tiny\nfield: msl\ncamera: " + camera_file() +
                               "\ncolour: true\nseed: 3\nscenes_per_look: 1\nlooks: [sun]\nsizes: [160x100]\n");
  const std::string external = " --cmd '" + std::string(FIELDLINE_EXE) + " detect {image}' --keep-dir ";
  for (const bool grey : {false, true}) {
    const std::string kept = path(grey ? "grey" : "colour");
    const CliRun r = run("eval --suite " + path("suite.yaml") + (grey ? " --grey" : "") + external + kept);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out.find(", on grey input") != std::string::npos, grey) << r.out;
    int images = 0;
    for (const auto& entry : fs::directory_iterator(kept)) {
      EXPECT_EQ(io::read_image(entry.path().string()).format(), grey ? PixelFormat::grey8 : PixelFormat::rgb8);
      ++images;
    }
    EXPECT_EQ(images, 1);
  }
  const auto rows = [&](const std::string& flags) {
    const CliRun r = run("eval --suite " + path("suite.yaml") + " --format json" + flags);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return nlohmann::json::parse(r.out)["rows"][0];
  };
  const auto colour = rows(""), grey = rows(" --grey");
  EXPECT_NE(colour["detected_length_px"], grey["detected_length_px"]);
  // A suite with splits (the randomised suite's runner) converts its scenes too: one preset and
  // one randomised scene per split, all kept grey8.
  write_small_randomised_suite("split.yaml", "sun", 0);
  const CliRun split = run("eval --suite " + path("split.yaml") + " --grey" + external + path("split_kept"));
  ASSERT_EQ(split.exit_code, 0) << split.err;
  EXPECT_NE(split.out.find(", on grey input"), std::string::npos) << split.out;
  int images = 0;
  for (const auto& entry : fs::directory_iterator(path("split_kept"))) {
    EXPECT_EQ(io::read_image(entry.path().string()).format(), PixelFormat::grey8) << entry.path();
    ++images;
  }
  EXPECT_EQ(images, 4);
}

// ---- fieldline localize ---------------------------------------------------------------------

namespace localize {

std::string mra_file(const std::string& name) { return std::string(FIELDLINE_DATA_DIR) + "/mra/" + name; }

std::vector<nlohmann::json> ndjson(const std::string& text) {
  std::vector<nlohmann::json> lines;
  std::istringstream stream(text);
  for (std::string line; std::getline(stream, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

double angle_difference(double a, double b) { return std::abs(std::remainder(a - b, 2 * 3.14159265358979323846)); }

}  // namespace localize

TEST_F(Cli, LocalizeMraSyntheticPointsExactly) {
  // test2: from its guess, the expected pose (-1, -2, 0) in the MRA frame, within 1 mm and 0.05 deg.
  CliRun r = run("localize --points " + localize::mra_file("test2_shift_xy.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto json = nlohmann::json::parse(r.out);
  EXPECT_NEAR(json["mra_pose"]["x"].get<double>(), -1.0, 0.001);
  EXPECT_NEAR(json["mra_pose"]["y"].get<double>(), -2.0, 0.001);
  EXPECT_LT(localize::angle_difference(json["mra_pose"]["rz"].get<double>(), 0.0), 0.05 * 3.14159 / 180);
  // fieldline's frame: (x, y) = (y, -x) of the MRA frame.
  EXPECT_NEAR(json["pose"]["x"].get<double>(), -2.0, 0.001);
  EXPECT_NEAR(json["pose"]["y"].get<double>(), 1.0, 0.001);
  // test1 has no guess: the global search finds (0, 0, 0) and reports its mirror image beside it.
  r = run("localize --points " + localize::mra_file("test1_perfect_fit.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json = nlohmann::json::parse(r.out);
  EXPECT_EQ(json["start"], "global");
  ASSERT_GE(json["hypotheses"].size(), 2u);
  for (int k = 0; k < 2; ++k) {
    const auto& pose = json["hypotheses"][k]["pose"];
    EXPECT_NEAR(pose["x"].get<double>(), 0.0, 0.001);
    EXPECT_NEAR(pose["y"].get<double>(), 0.0, 0.001);
    EXPECT_NEAR(json["hypotheses"][k]["weight"].get<double>(), json["hypotheses"][0]["weight"].get<double>(), 1e-3);
  }
  EXPECT_LT(std::min(localize::angle_difference(json["hypotheses"][0]["pose"]["theta"].get<double>(), 0.0),
                     localize::angle_difference(json["hypotheses"][1]["pose"]["theta"].get<double>(), 0.0)),
            0.05 * 3.14159 / 180);
}

TEST_F(Cli, LocalizeMraRealPointsFromTheBadGuess) {
  // The Falcons' solver answers (0.5965, 3.0038, 1.7375 rad) on their robot's 142 real points.
  // fieldline lands 6.9 cm and 0.3 degrees from it: across the field (MRA x) the points leave a
  // shallow valley with more than one minimum along it (see the README), and neither answer is
  // surveyed truth. This pins today's result.
  const CliRun r = run("localize --points " + localize::mra_file("test3_grabs_r5_20191219_210335_bad_init.json"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto json = nlohmann::json::parse(r.out);
  const double dx = json["mra_pose"]["x"].get<double>() - 0.5965, dy = json["mra_pose"]["y"].get<double>() - 3.0038;
  EXPECT_LT(std::hypot(dx, dy), 0.08);
  EXPECT_LT(localize::angle_difference(json["mra_pose"]["rz"].get<double>(), 1.7375), 0.5 * 3.14159 / 180);
  EXPECT_EQ(json["observations"], 142);
}

TEST_F(Cli, LocalizeARenderedSequenceTracksAndScores) {
  ASSERT_EQ(
      run("render --camera " + camera_file() + " --size 320x240 --colour --sequence 24 --seed 5 --out " + path("seq"))
          .exit_code,
      0);
  const auto sequence = nlohmann::json::parse(slurp(dir_ / "seq" / "sequence.json"));
  const auto& first = sequence["steps"][0]["pose"];
  const std::string initial = std::to_string(first["x"].get<double>()) + "," +
                              std::to_string(first["y"].get<double>()) + "," +
                              std::to_string(first["theta"].get<double>());
  CliRun r = run("localize --sequence " + path("seq/sequence.json") + " --initial " + initial + " --json " +
                 path("track.ndjson"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto lines = localize::ndjson(slurp(dir_ / "track.ndjson"));
  ASSERT_EQ(lines.size(), 24u);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    EXPECT_EQ(lines[i]["frame"], i);
    for (const char* key : {"pose", "covariance", "hypotheses", "quality", "observations", "timing_us", "status"}) {
      EXPECT_TRUE(lines[i].contains(key)) << key;
    }
    for (const char* stage : {"detect", "observations", "predict", "update", "global", "total"}) {
      EXPECT_TRUE(lines[i]["timing_us"].contains(stage)) << stage;
    }
  }
  // Never confidently wrong: every frame's error is within 3 sigma of its reported covariance
  // (this low-resolution view sees few lines, so the sigmas are several centimetres).
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto& truth = sequence["steps"][i]["pose"];
    const auto& pose = lines[i]["pose"];
    const auto& c = lines[i]["covariance"];
    EXPECT_LT(std::abs(pose["x"].get<double>() - truth["x"].get<double>()), 3 * std::sqrt(c[0][0].get<double>()) + 0.01)
        << i;
    EXPECT_LT(std::abs(pose["y"].get<double>() - truth["y"].get<double>()), 3 * std::sqrt(c[1][1].get<double>()) + 0.01)
        << i;
  }
  r = run("eval --localization " + path("track.ndjson") + " --sequence " + path("seq/sequence.json") +
          " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto score = nlohmann::json::parse(r.out);
  EXPECT_LT(score["position_error_m"]["median"].get<double>(), 0.1);
  EXPECT_LT(score["heading_error_deg"]["median"].get<double>(), 1.0);
  EXPECT_EQ(score["off_frames"], 0);
}

TEST_F(Cli, LocalizeAFailedImageGetsAnErrorLineAndTheOthersStillRun) {
  ASSERT_EQ(
      run("render --camera " + camera_file() + " --size 320x240 --colour --sequence 6 --seed 6 --out " + path("seq"))
          .exit_code,
      0);
  fs::remove(dir_ / "seq" / "step_0003.png");
  const CliRun r = run("localize --sequence " + path("seq/sequence.json"));
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("step_0003.png"), std::string::npos);
  const auto lines = localize::ndjson(r.out);
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_TRUE(lines[3].contains("error"));
  EXPECT_FALSE(lines[3].contains("pose"));
  EXPECT_TRUE(lines[4].contains("pose"));
}

TEST_F(Cli, LocalizeBadInputsAreOneLineErrors) {
  write_text("not_json.json", "{\"steps\": [");
  write_text("no_steps.json", "{\"field\": \"msl\"}");
  write_text("bad_step.json",
             "{\"steps\": [{\"image\": \"a.png\", \"time\": 0}, {\"image\": \"b.png\", \"time\": 0}]}");
  write_text("no_camera.json", "{\"steps\": [{\"image\": \"a.png\"}]}");
  write_text("bad_points.json", "{\"Input\": {\"landmarks\": [{\"x\": 1}]}}");
  expect_one_line_error("localize", 2, "exactly one of --sequence");
  expect_one_line_error("localize --sequence a.json --points b.json", 2, "exactly one of --sequence");
  expect_one_line_error("localize --points " + path("none.json"), 2, "none.json: cannot open");
  expect_one_line_error("localize --sequence " + path("not_json.json"), 2, "not_json.json: not JSON");
  expect_one_line_error("localize --sequence " + path("no_steps.json"), 2, "no_steps.json: not a sequence file");
  expect_one_line_error("localize --sequence " + path("bad_step.json"), 2, "step 1: 'time' must increase");
  expect_one_line_error("localize --sequence " + path("no_camera.json"), 2, "give --camera");
  write_text("bad_camera.yaml", "type: pinhole\nwidth: 640\nheight: 480\nfx: -1\nfy: 320\ncx: 319.5\ncy: 239.5\n");
  expect_one_line_error("localize --sequence " + path("no_camera.json") + " --camera " + path("bad_camera.yaml"), 2,
                        "bad_camera.yaml");
  expect_one_line_error("localize --sequence " + path("no_camera.json") + " --camera " + path("none.yaml"), 2,
                        "none.yaml");
  expect_one_line_error("localize --points " + path("bad_points.json"), 2, "landmarks[0]: 'y' must be a finite number");
  expect_one_line_error("localize --points " + localize::mra_file("test2_shift_xy.json") + " --initial 1,2", 2,
                        "--initial");
  expect_one_line_error("localize --points " + localize::mra_file("test2_shift_xy.json") + " --initial 50,0,0", 2,
                        "off the field");
  expect_one_line_error("localize --points " + localize::mra_file("test2_shift_xy.json") + " --initial 0,0,0 --global",
                        2, "exclude each other");
  expect_one_line_error("localize --points " + localize::mra_file("test2_shift_xy.json") + " --field nowhere", 2,
                        "nowhere");
  expect_one_line_error(
      "localize --points " + localize::mra_file("test2_shift_xy.json") + " --json " + path("missing/folder/out.ndjson"),
      5, "cannot write");
}

// A randomised suite (bench/randomised_quick.yaml's distribution, fewer seeds): a table per
// split with the presets, the randomised scenes, the applied families and the overall row,
// naming the detector, and the field features' table, CSV columns and JSON beside it; the same
// table for any thread count.
TEST_F(Cli, RandomisedSuiteReportsPerSplitAndIsTheSameForAnyThreadCount) {
  write_small_randomised_suite("random.yaml", "clean, hard", 3);
  const CliRun one = run("eval --suite " + path("random.yaml") + " -j 1 --quiet");
  const CliRun two = run("eval --suite " + path("random.yaml") + " -j 2 --quiet");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  EXPECT_EQ(one.out, two.out);
  EXPECT_NE(one.out.find("detector: fieldline robust mode (built in)"), std::string::npos) << one.out;
  for (const std::string split : {"tuning", "held_out"}) {
    EXPECT_NE(one.out.find("| " + split + " | 160x100 | preset clean | 1 |"), std::string::npos) << one.out;
    EXPECT_NE(one.out.find("| " + split + " | 160x100 | preset hard | 1 |"), std::string::npos) << one.out;
    EXPECT_NE(one.out.find("| " + split + " | 160x100 | randomised (all) | 4 |"), std::string::npos) << one.out;
    EXPECT_NE(one.out.find("| " + split + " | 160x100 | overall | 6 |"), std::string::npos) << one.out;
  }
  EXPECT_NE(one.out.find("| tuning | 160x100 | family "), std::string::npos) << one.out;
  const CliRun paper = run("eval --suite " + path("random.yaml") + " -j 2 --quiet --mode paper --format json");
  ASSERT_EQ(paper.exit_code, 0) << paper.err;
  const auto json = nlohmann::json::parse(paper.out);
  EXPECT_EQ(json["detector"], "fieldline paper mode (built in)");
  EXPECT_EQ(json["rows"].back()["group"], "overall");
  // Field features, scored per split as the standard suite scores them. Every scene counts in
  // either the presets' row or the randomised row, so the overall row is their sum.
  EXPECT_NE(one.out.find("\nField features:\n\n| split | size | scenes of | scenes | true intersections | found |"),
            std::string::npos)
      << one.out;
  EXPECT_EQ(json["rows"].back()["features"]["detected_intersections"], 0);  // the paper's method finds none
  const CliRun robust = run("eval --suite " + path("random.yaml") + " -j 2 --quiet --format json");
  ASSERT_EQ(robust.exit_code, 0) << robust.err;
  std::map<std::string, nlohmann::json> tuning;
  const auto robust_json = nlohmann::json::parse(robust.out);
  for (const auto& row : robust_json["rows"]) {
    if (row["split"] == "tuning") tuning[row["group"].get<std::string>()] = row["features"];
  }
  ASSERT_EQ(tuning.count("overall"), 1u);
  for (const char* key : {"true_intersections", "detected_intersections", "true_ellipses", "detected_ellipses"}) {
    EXPECT_EQ(tuning["overall"][key].get<int>(),
              tuning["presets (all)"][key].get<int>() + tuning["randomised (all)"][key].get<int>())
        << key;
  }
  EXPECT_GT(tuning["overall"]["true_intersections"].get<int>(), 0);
  EXPECT_GT(tuning["overall"]["detected_intersections"].get<int>(), 0);
  const CliRun csv = run("eval --suite " + path("random.yaml") + " -j 2 --quiet --format csv");
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  EXPECT_EQ(csv.out.substr(0, csv.out.find('\n')),
            "suite,detector,split,size,group,scenes,precision,recall,f1,endpoint_error_px,fragmentation,"
            "true_intersections,detected_intersections,intersection_precision,intersection_recall,"
            "intersection_error_px,wrong_type,true_ellipses,detected_ellipses,ellipse_precision,ellipse_recall,"
            "centre_error_px,axis_error_px");
  // A split suite without its distribution is refused, naming the key.
  const std::string text = slurp(path("random.yaml"));
  write_text("broken.yaml", text.substr(0, text.find("\nrandomised:") + 1));
  expect_one_line_error("eval --suite " + path("broken.yaml"), 2, "randomised");
}

}  // namespace
}  // namespace fieldline
