// Hardening (issue 13): every input gets an answer or a clear one-line refusal with the right
// exit code, in bounded time. Each test is named after the defect it guards and fails on the
// code before its fix.

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_test_support.hpp"
#include "fieldline/io/image_file.hpp"
#include "support/synthetic.hpp"

namespace fieldline {
namespace {

namespace fs = std::filesystem;
using test::camera_file;
using test::CliRun;
using test::count_lines;
using test::slurp;

class Hardening : public test::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    const Image rectangle = test::rectangle_image(320, 200, 60, 40, 259, 159, 40, 200);
    write_bytes("good.pgm", io::encode_pnm(rectangle.view()));
  }
};

// Defect 1.
TEST_F(Hardening, ImageWhoseFileNameIsNotUtf8IsProcessed) {
  const std::string name = "bad_\xff\xfe_name.pgm";
  fs::copy_file(dir_ / "good.pgm", dir_ / name);
  for (const char* mode : {"paper", "robust"}) {
    const CliRun r = run(std::string("detect --mode ") + mode + " '" + path(name) + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_EQ(count_lines(r.out), 1);
    const auto json = nlohmann::json::parse(r.out);
    // The invalid bytes become U+FFFD; the rest of the name is kept.
    EXPECT_NE(json["image"].get<std::string>().find("bad_\xef\xbf\xbd\xef\xbf\xbd_name.pgm"), std::string::npos);
  }
}

// Defect 2.
TEST_F(Hardening, NonScalarYamlKeyIsAUsageErrorInEveryReader) {
  const std::string image = " " + path("good.pgm");
  for (const std::string& text : {std::string("? [a, b]\n: 1\n"), std::string("scan: {[1]: 2}\n"),
                                  std::string("collinearity: {? {a: 1} : 2}\n")}) {
    write_text("config.yaml", text);
    expect_one_line_error("detect --config " + path("config.yaml") + image, 2, "config.yaml");
    expect_one_line_error("config --config " + path("config.yaml"), 2, "config.yaml");
  }
  write_text("camera.yaml", "type: pinhole\n? [a, b]\n: 1\n");
  expect_one_line_error("detect --camera " + path("camera.yaml") + image, 2, "camera.yaml");
  write_text("camera2.yaml", "type: pinhole\nmount: {[1]: 2}\n");
  expect_one_line_error("render --camera " + path("camera2.yaml") + " --out " + path("out"), 2, "camera2.yaml");
  write_text("field.yaml", "league: msl\n? [a, b]\n: 1\n");
  expect_one_line_error("render --camera " + camera_file() + " --field " + path("field.yaml") + " --out " + path("out"),
                        2, "field.yaml");
  write_text("field2.yaml", "league: msl\nletters: {[1]: 2}\n");
  expect_one_line_error(
      "render --camera " + camera_file() + " --field " + path("field2.yaml") + " --out " + path("out"), 2,
      "field2.yaml");
  write_text("suite.yaml", "camera: " + camera_file() + "\nsizes: [160x100]\n? [a, b]\n: 1\n");
  expect_one_line_error("eval --suite " + path("suite.yaml"), 2, "suite.yaml");
}

// Defect 3.
TEST_F(Hardening, TruthWithWrongTypedFieldsIsAnInputError) {
  write_text("det.json", "{\"segments\": []}");
  const std::string detections = " --detections " + path("det.json");
  const std::string samples = "\"samples\": [[1, 1, 1], [5, 5, 1]]";
  write_text("line.json",
             "{\"width\": 10, \"height\": 10, \"lines\": [{\"line\": 5, " + samples + "}], \"limits\": []}");
  expect_one_line_error("eval --truth " + path("line.json") + detections, 3, "line.json");
  write_text("pose.json", "{\"width\": 10, \"height\": 10, \"pose\": {\"x\": \"a\"}, \"lines\": [], \"limits\": []}");
  expect_one_line_error("eval --truth " + path("pose.json") + detections, 3, "pose.json");
  write_text("pose2.json", "{\"width\": 10, \"height\": 10, \"pose\": 3, \"lines\": [], \"limits\": []}");
  expect_one_line_error("eval --truth " + path("pose2.json") + detections, 3, "pose");
  // 4294967306 = 2^32 + 10: must be refused, not read as 10.
  write_text("wide.json", "{\"width\": 4294967306, \"height\": 10, \"lines\": [], \"limits\": []}");
  expect_one_line_error("eval --truth " + path("wide.json") + detections, 3, "width");
  write_text("neg.json", "{\"width\": -4294967286, \"height\": 10, \"lines\": [], \"limits\": []}");
  expect_one_line_error("eval --truth " + path("neg.json") + detections, 3, "width");
}

// Defect 5: a segment of two billion pixels is clipped to the image before it is sampled.
TEST_F(Hardening, HugeSegmentsAreClippedBeforeSampling) {
  Image mask(60, 40, PixelFormat::grey8, 255);
  for (int y = 19; y <= 21; ++y)
    for (int x = 0; x < 60; ++x) mask.row(y)[x] = 127;
  write_bytes("mask.png", io::encode_png(mask.view()));
  write_text("det.json", "{\"segments\": [{\"start\": [-1e9, 20], \"end\": [1e9, 20]}]}");
  const CliRun masked = run("eval --mask " + path("mask.png") + " --detections " + path("det.json"), 20);
  ASSERT_EQ(masked.exit_code, 0) << masked.err;
  EXPECT_LT(masked.seconds, 5.0);
  EXPECT_GT(nlohmann::json::parse(masked.out)["recall"].get<double>(), 0.9);
  write_text("truth.json",
             "{\"width\": 60, \"height\": 40, \"lines\": [{\"line\": \"a\", \"samples\": [[0, 20, 1.5], "
             "[59, 20, 1.5]]}], \"limits\": []}");
  const CliRun truth = run("eval --truth " + path("truth.json") + " --detections " + path("det.json"), 20);
  ASSERT_EQ(truth.exit_code, 0) << truth.err;
  EXPECT_LT(truth.seconds, 5.0);
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(truth.out)["recall"].get<double>(), 1.0);
}

// Defect 7: echoed YAML values stay on one line and short; no message names its source twice.
TEST_F(Hardening, MessagesEchoingYamlValuesStayOnOneLine) {
  const std::string image = " " + path("good.pgm");
  const std::string long_value(5000, 'x');
  for (const std::string& text :
       {std::string("mode: |\n  robust\n  paper\n"), std::string("transitions: {trigger: \"5\\n6\"}\n"),
        std::string("scan:\n  pattern: |\n    grid\n    radial\n"), std::string("stripes: {smoothing: \"a\\nb\"}\n"),
        std::string("? |\n  multi\n  line\n: 1\n"), std::string("detection_lines: {origin: \"1\\n2\"}\n"),
        std::string("mode: ") + long_value + "\n"}) {
    write_text("config.yaml", text);
    const CliRun r = run("detect --config " + path("config.yaml") + image);
    EXPECT_EQ(r.exit_code, 2) << text << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << text << r.err;
    EXPECT_LT(r.err.size(), 400u) << text;
    EXPECT_EQ(r.err.find("config.yaml"), r.err.rfind("config.yaml")) << r.err;
  }
  write_text("camera.yaml", "type: |\n  pin\n  hole\n");
  expect_one_line_error("detect --camera " + path("camera.yaml") + image, 2, "camera.yaml");
  write_text("field.yaml", "league: msl\nmeasured_to: |\n  a\n  b\n");
  expect_one_line_error("render --camera " + camera_file() + " --field " + path("field.yaml") + " --out " + path("o"),
                        2, "field.yaml");
  write_text("suite.yaml", "camera: " + camera_file() + "\nsizes: [\"16\\n0x100\"]\nlooks: [\"a\\nb\"]\n");
  expect_one_line_error("eval --suite " + path("suite.yaml"), 2, "suite.yaml");
  write_text("suite2.yaml", "camera: " + camera_file() + "\nsizes: [\"16\\n0x100\"]\n");
  const CliRun suite = run("eval --suite " + path("suite2.yaml"));
  EXPECT_EQ(suite.exit_code, 2);
  EXPECT_EQ(count_lines(suite.err), 1) << suite.err;
  EXPECT_EQ(suite.err.find("suite2.yaml"), suite.err.rfind("suite2.yaml")) << suite.err;
  // An unwritable render output names the file once, not the folder and then the file in it.
  fs::create_directories(dir_ / "o" / "render_0000.png.partial");
  const CliRun render = run("render --camera " + camera_file() + " --size 64x48 --out " + path("o"));
  EXPECT_EQ(render.exit_code, 5);
  EXPECT_EQ(count_lines(render.err), 1) << render.err;
  EXPECT_EQ(render.err.find(path("o")), render.err.rfind(path("o"))) << render.err;
  // A suite whose field file is broken names the field file once, not the suite and the field twice.
  write_text("bad_field.yaml", "league: msl\nletters: {A: x}\n");
  write_text("suite3.yaml", "camera: " + camera_file() + "\nfield: bad_field.yaml\nsizes: [160x100]\n");
  const CliRun field = run("eval --suite " + path("suite3.yaml"));
  EXPECT_EQ(field.exit_code, 2);
  EXPECT_EQ(count_lines(field.err), 1) << field.err;
  EXPECT_EQ(field.err.find("bad_field.yaml"), field.err.rfind("bad_field.yaml")) << field.err;
}

// Defect 9: the paper mode's worst case at the caps is bounded (minutes before the caps).
TEST_F(Hardening, PaperParametersAtTheirCapsGiveBoundedTime) {
  Image noise(640, 480, PixelFormat::grey8);
  std::uint32_t state = 12345;
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x)
      noise.row(y)[x] = static_cast<std::uint8_t>((state = state * 1664525u + 1013904223u) >> 24);
  write_bytes("noise.pgm", io::encode_pnm(noise.view()));
  write_bytes("small.pgm", io::encode_pnm(test::rectangle_image(80, 50, 10, 10, 60, 40, 40, 200).view()));
  const CliRun r = run("detect --mode paper --trigger 0 --cell 2 --rays 1024 --tolerance 1e9 --max-search-points 256 " +
                           path("noise.pgm") + " " + path("noise.pgm") + " " + path("small.pgm"),
                       60);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_LT(r.seconds, 20.0);
  // The settings are out of range now; 0 no longer means "no cap".
  const std::string small = " " + path("small.pgm");
  expect_one_line_error("detect --mode paper --max-search-points 0" + small, 2, "max_search_points");
  expect_one_line_error("detect --mode paper --max-search-points 4096" + small, 2, "max_search_points");
  expect_one_line_error("detect --mode paper --cell 1" + small, 2, "cell_size");
  expect_one_line_error("detect --mode paper --rays 4096" + small, 2, "ray_count");
}

// Defect 10.
TEST_F(Hardening, RenderSizeIsCapped) {
  expect_one_line_error("render --camera " + camera_file() + " --size 16384x16384 --out " + path("o"), 2, "4096");
  write_text("huge.yaml", "type: pinhole\nwidth: 16000\nheight: 16000\nfx: 8000\nfy: 8000\ncx: 8000\ncy: 8000\n");
  expect_one_line_error("render --camera " + path("huge.yaml") + " --out " + path("o"), 2, "4096");
}

// Defect 11.
TEST_F(Hardening, FieldYamlWithScalarTopLevelIsAUsageError) {
  write_text("field.yaml", "just a scalar\n");
  expect_one_line_error("render --camera " + camera_file() + " --field " + path("field.yaml") + " --out " + path("o"),
                        2, "field.yaml");
  write_text("field2.yaml", "[1, 2]\n");
  expect_one_line_error("render --camera " + camera_file() + " --field " + path("field2.yaml") + " --out " + path("o"),
                        2, "field2.yaml");
}

// Defect 12.
TEST_F(Hardening, SuiteKeepDirThatIsAFileIsAnOutputError) {
  write_text("suite.yaml", "camera: " + camera_file() + "\nscenes_per_look: 1\nlooks: [clean]\nsizes: [160x100]\n");
  write_text("a_file", "x");
  expect_one_line_error("eval --suite " + path("suite.yaml") + " --cmd '" + std::string(FIELDLINE_EXE) +
                            " detect {image}' --keep-dir " + path("a_file"),
                        5, "a_file");
}

// A FIFO (or any file that is not a regular one) among the inputs is refused at once: nothing
// opens it and waits for a writer. The regular image beside it is still processed.
TEST_F(Hardening, AFifoIsRefusedNotWaitedOn) {
  ASSERT_EQ(::mkfifo(path("pipe.png").c_str(), 0600), 0);
  const CliRun r = run("detect " + path("pipe.png") + " " + path("good.pgm") + " --json " + path("out.json"), 20);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("pipe.png: is not a regular file"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "out.json"));
}

// Defect 13 (first part): a pixel origin outside the image is a parameter error.
TEST_F(Hardening, RayOriginOutsideTheImageIsAUsageError) {
  expect_one_line_error("detect --mode paper --origin 1000,1000 " + path("good.pgm"), 2, "origin");
  const CliRun inside = run("detect --mode paper --origin 10,10 " + path("good.pgm"));
  EXPECT_EQ(inside.exit_code, 0) << inside.err;
}

// Defect 7, the command's own messages: a path given on the command line (or named in a file)
// is echoed with its control characters escaped, so that a file name holding a newline cannot
// split a message in two. Paths are passed in single quotes, which keep the newline.
TEST_F(Hardening, PathsWithANewlineGiveOneLineMessages) {
  const auto quoted = [this](const std::string& name) { return "'" + path(name) + "'"; };
  // A missing image beside a good one: one line naming it, and the good image's result is kept.
  CliRun r = run("detect " + quoted("no\nsuch.png") + " " + path("good.pgm"));
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("no\\nsuch.png"), std::string::npos) << r.err;
  EXPECT_EQ(count_lines(r.out), 1) << r.out;
  // A damaged image whose name holds a newline and a tab.
  write_bytes("bad\n\tname.pgm", {'P', '5', '\n', '9', ' ', '9', '\n'});
  expect_one_line_error("detect " + quoted("bad\n\tname.pgm"), 3, "bad\\n\\tname.pgm");
  // An output that cannot be written, in both commands that write one.
  write_text("a_file", "x");
  expect_one_line_error("detect " + path("good.pgm") + " --json " + quoted("a_file/x\ny.json"), 5, "x\\ny.json");
  expect_one_line_error("render --camera " + camera_file() + " --out " + quoted("a_file/o\nut"), 5, "o\\nut");
  // Inputs of eval and localize, and an unknown flag (CLI11's message echoes it).
  ASSERT_EQ(run("detect " + path("good.pgm") + " --json " + path("d.json")).exit_code, 0);
  expect_one_line_error("eval --mask " + quoted("m\nask.png") + " --detections " + path("d.json"), 3, "m\\nask.png");
  expect_one_line_error("eval --mask " + path("good.pgm") + " --detections " + quoted("d\n.json"), 3, "d\\n.json");
  expect_one_line_error("localize --points " + quoted("p\noints.json"), 2, "p\\noints.json");
  expect_one_line_error("detect '--no\nsuch-flag' " + path("good.pgm"), 2, "no\\nsuch-flag");
}

// A path named inside a file (a sequence's step image), not on the command line: the command's
// own message escapes it too, and the other frames' results are kept.
TEST_F(Hardening, AStepImageWithANewlineInASequenceGivesAOneLineMessage) {
  ASSERT_EQ(run("render --camera " + camera_file() + " --size 80x60 --sequence 2 --out " + path("seq")).exit_code, 0);
  const std::string file = path("seq") + "/sequence.json";
  nlohmann::json sequence = nlohmann::json::parse(slurp(file));
  sequence["steps"][1]["image"] = "missing\nstep.png";
  write_text("seq/sequence.json", sequence.dump());
  const CliRun r = run("localize --sequence " + file);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("missing\\nstep.png"), std::string::npos) << r.err;
  EXPECT_EQ(count_lines(r.out), 2) << r.out;  // both frames, the second without an estimate
}

// Flags that only eval --suite reads are refused elsewhere instead of being ignored.
TEST_F(Hardening, SuiteOnlyFlagsWithoutASuiteAreUsageErrors) {
  ASSERT_EQ(run("detect " + path("good.pgm") + " --json " + path("d.json")).exit_code, 0);
  const std::string mask = "eval --mask " + path("good.pgm") + " --detections " + path("d.json");
  ASSERT_NE(run(mask).exit_code, 2);  // the mask is the wrong kind of image (exit 3), not a usage error
  expect_one_line_error(mask + " --grey", 2, "--grey is for eval --suite only");
  expect_one_line_error(mask + " --camera-widths", 2, "--camera-widths is for eval --suite only");
  expect_one_line_error(mask + " --keep-dir " + path("k"), 2, "--keep-dir is for eval --suite only");
  expect_one_line_error(mask + " --cmd true", 2, "--cmd is for eval --suite only");
}

}  // namespace
}  // namespace fieldline
