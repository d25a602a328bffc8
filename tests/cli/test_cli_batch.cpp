// Many inputs (issue 12): folders, numbered patterns, -j N in input order, interruption.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "batch.hpp"
#include "cli_test_support.hpp"
#include "fieldline/io/image_file.hpp"
#include "support/synthetic.hpp"

namespace fieldline {
namespace {

using test::CliRun;
using test::count_lines;

class Batch : public test::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    std::filesystem::create_directories(dir_ / "frames");
    // Distinct images, so that a mix-up of their order shows.
    for (int i = 0; i < 12; ++i) {
      const Image image = test::rectangle_image(320, 200, 30 + 8 * i, 40, 259, 159, 40, 200);
      write_bytes("frames/" + numbered(i) + ".png", io::encode_png(image.view()));
    }
  }
  static std::string numbered(int i) {
    std::string n = std::to_string(i);
    return std::string(5 - n.size(), '0') + n;
  }
  // detect's output without the run's timings, which differ from run to run.
  static std::string without_timing(const std::string& text) {
    return std::regex_replace(text, std::regex("\"timing_us\":\\{[^}]*\\}"), "");
  }
};

TEST_F(Batch, AFolderGivesItsImagesInNameOrderAndCountsTheOtherFiles) {
  write_text("frames/notes.txt", "not an image");
  write_text("frames/zz.json", "{}");
  const CliRun r = run("detect --mode paper -j 1 " + path("frames"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "fieldline: " + path("frames") + ": 2 files that are not images skipped\n");
  ASSERT_EQ(count_lines(r.out), 12);
  std::istringstream lines(r.out);
  std::string line;
  for (int i = 0; std::getline(lines, line); ++i) {
    EXPECT_EQ(nlohmann::json::parse(line)["image"], path("frames") + "/" + numbered(i) + ".png");
  }
}

TEST_F(Batch, ANumberedPatternRunsFromItsFirstFrameWhileFramesExist) {
  std::filesystem::remove(dir_ / "frames" / "00000.png");  // patterns may start at 1, as FFmpeg's do
  std::filesystem::remove(dir_ / "frames" / "00009.png");  // and end at the first gap
  const CliRun r = run("detect --mode paper " + path("frames/%05d.png"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(count_lines(r.out), 8);
  EXPECT_EQ(nlohmann::json::parse(r.out.substr(0, r.out.find('\n')))["image"], path("frames/00001.png"));
  expect_one_line_error("detect " + path("none/%04d.png"), 2, "none/%04d.png: no frames");
}

TEST_F(Batch, TwoJobsWriteWhatOneWritesInInputOrder) {
  // A failure in the middle (a PNG cut short: still an image by its first bytes): its message keeps
  // its place.
  const std::string png = test::slurp(dir_ / "frames" / "00005.png");
  write_text("frames/00005.png", png.substr(0, 100));
  for (const std::string mode : {"paper", "robust"}) {
    const std::string args = "detect --mode " + mode + " " + path("frames") + " --debug-dir " + path("figures_");
    const CliRun one = run(args + "1 -j 1");
    const CliRun two = run(args + "2 -j 2");
    EXPECT_EQ(one.exit_code, 3) << one.err;
    EXPECT_EQ(two.exit_code, 3) << two.err;
    EXPECT_EQ(count_lines(one.out), 11);
    EXPECT_EQ(without_timing(two.out), without_timing(one.out)) << mode;
    EXPECT_EQ(two.err, one.err) << mode;
    EXPECT_NE(one.err.find("00005.png"), std::string::npos);
    // The same figures, by the same names.
    int figures = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir_ / "figures_1")) {
      ++figures;
      EXPECT_TRUE(std::filesystem::exists(dir_ / "figures_2" / entry.path().filename())) << entry.path();
    }
    EXPECT_GT(figures, 11);
    std::filesystem::remove_all(dir_ / "figures_1");
    std::filesystem::remove_all(dir_ / "figures_2");
  }
}

TEST_F(Batch, CtrlCStopsAfterTheCurrentFramesWithWholeLinesAndExitCode130) {
  // Enough frames that the run is still going when the signal comes (hard links: no disk space).
  std::filesystem::create_directories(dir_ / "many");
  const Image big = test::rectangle_image(640, 480, 60, 80, 579, 399, 40, 200);
  write_bytes("big.png", io::encode_png(big.view()));
  for (int i = 0; i < 4000; ++i)
    std::filesystem::create_hard_link(dir_ / "big.png", dir_ / "many" / (numbered(i) + ".png"));
  for (const int jobs : {1, 2}) {
    const std::string out = path("out.ndjson"), err = path("err.txt");
    // The signal comes once the first results are written (so the run is under way), as a user's would.
    const std::string status_file = path("status.txt");
    // Figures make each frame slow enough (tens of ms) that the run cannot end before the signal.
    std::filesystem::remove(out);
    std::filesystem::remove_all(dir_ / "figures");
    const std::string command = "( " + std::string(FIELDLINE_EXE) + " detect -j " + std::to_string(jobs) + " " +
                                path("many") + " --debug-dir " + path("figures") + " --json " + out + " 2> " + err +
                                " & pid=$!; " + "for i in $(seq 600); do [ -s " + out +
                                " ] && break; sleep 0.05; done; " + "kill -INT $pid; wait $pid; echo $? > " +
                                status_file + " )";
    ASSERT_EQ(std::system(command.c_str()), 0);
    EXPECT_EQ(test::slurp(status_file), "130\n") << test::slurp(err);
    const std::string written = test::slurp(out);
    const int lines = count_lines(written);
    EXPECT_GT(lines, 0);
    EXPECT_LT(lines, 4000);
    EXPECT_EQ(written.back(), '\n');
    std::istringstream each(written);
    for (std::string line; std::getline(each, line);) EXPECT_TRUE(nlohmann::json::accept(line)) << line;
    EXPECT_EQ(test::slurp(err),
              "fieldline: interrupted after " + std::to_string(lines) + " of 4000 images; the output holds those\n");
  }
}

TEST_F(Batch, ASuiteOnTwoJobsGivesTheTableOfOne) {
  write_text("suite.yaml",
             "name: tiny\nfield: msl\ncamera: " + test::camera_file() +
                 "\nseed: 5\nscenes_per_look: 3\nlooks: [clean, noisy, hard]\nsizes: [160x100, 320x200]\n");
  const CliRun one = run("eval --suite " + path("suite.yaml") + " --format json -j 1");
  const CliRun two = run("eval --suite " + path("suite.yaml") + " --format json -j 2");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  // Bit for bit: the scores are added in scene order whatever thread finished first.
  EXPECT_EQ(two.out, one.out);
  EXPECT_EQ(nlohmann::json::parse(one.out)["rows"].size(), 6u);
}

TEST_F(Batch, AnInterruptedSuiteLeavesNoTableAndNoTemporaryFolder) {
  write_text("suite.yaml", "name: long\nfield: msl\ncamera: " + test::camera_file() +
                               "\nseed: 5\nscenes_per_look: 200\nlooks: [clean]\nsizes: [640x480]\n");
  const std::string out = path("out.txt"), err = path("err.txt"), status_file = path("status.txt");
  // SIGTERM once the run is under way (its temporary folder exists), as a job scheduler would.
  const std::string command = "( " + std::string(FIELDLINE_EXE) + " eval --suite " + path("suite.yaml") + " -j 2 > " +
                              out + " 2> " + err + " & pid=$!; " +
                              "for i in $(seq 600); do [ -d /tmp/fieldline-suite-$pid ] && break; sleep 0.05; done; " +
                              "sleep 0.5; kill -TERM $pid; wait $pid; echo $? > " + status_file + "; " +
                              "[ -e /tmp/fieldline-suite-$pid ] && echo left >> " + status_file + "; true )";
  ASSERT_EQ(std::system(command.c_str()), 0);
  EXPECT_EQ(test::slurp(status_file), "130\n") << test::slurp(err);
  EXPECT_EQ(test::slurp(out), "");
  EXPECT_NE(test::slurp(err).find("interrupted after "), std::string::npos) << test::slurp(err);
  EXPECT_NE(test::slurp(err).find(" of 200 scenes; no table"), std::string::npos) << test::slurp(err);
}

TEST_F(Batch, NoProgressLineWhenStderrIsNotATerminal) {
  const CliRun r = run("detect " + path("frames") + " --json " + path("out.ndjson"));
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(run("detect --quiet " + path("frames") + " --json " + path("out.ndjson")).err, "");
}

// Results carry buffers from the workers to the emitter and back (localize's ground points,
// render's PNG files): over 200 items on 2 threads only the results in flight ever get a new one.
TEST(BufferPool, ResultsInFlightAreAllTheBuffersEverMade) {
  cli::BufferPool<std::vector<int>> pool;
  std::atomic<int> made{0};
  std::vector<int> firsts;
  const std::size_t emitted = cli::run_in_order(
      200, 2, [] { return 0; },
      [&](int&, std::size_t i) {
        std::vector<int> values = pool.take();
        if (values.capacity() == 0) ++made;
        values.assign(50, static_cast<int>(i));
        return values;
      },
      [&](std::size_t, std::vector<int> values) {
        firsts.push_back(values.front());
        pool.give(std::move(values));
        return true;
      });
  ASSERT_EQ(emitted, 200u);
  for (int i = 0; i < 200; ++i) EXPECT_EQ(firsts[static_cast<std::size_t>(i)], i);
  // At most the window (4 per thread) waiting, one in work per thread, one being emitted.
  EXPECT_LE(made.load(), 4 * 2 + 2 + 1);
  // One thread: one buffer, taken and given back frame after frame.
  cli::BufferPool<std::vector<int>> single;
  std::vector<int> first = single.take();
  first.assign(50, 1);
  const int* buffer = first.data();
  single.give(std::move(first));
  EXPECT_EQ(single.take().data(), buffer);
}

}  // namespace
}  // namespace fieldline
