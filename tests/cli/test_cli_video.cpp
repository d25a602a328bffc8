// `fieldline detect` on video files (issue 12): a JSON line per frame with its index and
// timestamp, --every/--start/--frames, damage, -j N in order, Ctrl-C. The clips are made here from
// rendered frames (tests/support/video_clips.hpp).

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_test_support.hpp"
#include "fieldline/io/image_file.hpp"
#include "support/video_clips.hpp"

namespace fieldline {
namespace {

using test::CliRun;
using test::count_lines;

std::vector<nlohmann::json> json_lines(const std::string& text) {
  std::vector<nlohmann::json> lines;
  std::istringstream each(text);
  for (std::string line; std::getline(each, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

std::vector<long long> frame_indices(const std::string& text) {
  std::vector<long long> indices;
  for (const nlohmann::json& line : json_lines(text)) indices.push_back(line["frame"].get<long long>());
  return indices;
}

std::string without_timing(const std::string& text) {
  return std::regex_replace(text, std::regex("\"timing_us\":\\{[^}]*\\}"), "");
}

class VideoCli : public test::CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    frames_ = test::walking_frames(20, 160, 120);
    clip_ = test::encode_clip(frames_, test::clip_options("matroska", "mpeg4", 25));
    write_bytes("clip.mkv", clip_);
  }
  std::vector<Image> frames_;
  std::vector<std::uint8_t> clip_;
};

TEST_F(VideoCli, OneLinePerFrameWithItsIndexAndTimestamp) {
  for (const std::string mode : {"paper", "robust"}) {
    const CliRun r = run("detect --mode " + mode + " " + path("clip.mkv"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    const std::vector<nlohmann::json> lines = json_lines(r.out);
    ASSERT_EQ(lines.size(), 20u);
    for (std::size_t i = 0; i < lines.size(); ++i) {
      EXPECT_EQ(lines[i]["image"], path("clip.mkv"));
      EXPECT_EQ(lines[i]["frame"], i);
      EXPECT_NEAR(lines[i]["pts"].get<double>(), static_cast<double>(i) / 25.0, 1e-9);
      EXPECT_EQ(lines[i]["width"], 160);
      EXPECT_EQ(lines[i]["mode"], mode);
      EXPECT_FALSE(lines[i]["segments"].empty()) << i;
    }
  }
  // Other containers and codecs: MJPEG in AVI, H.264 in MP4, a raw MJPEG stream (told by its name).
  write_bytes("clip.avi", test::encode_clip(frames_, test::clip_options("avi", "mjpeg")));
  write_bytes("clip.mp4", test::encode_clip(frames_, test::clip_options("mp4", "libx264")));
  write_bytes("clip.mjpeg", test::encode_clip(frames_, test::clip_options("mjpeg", "mjpeg")));
  for (const std::string name : {"clip.avi", "clip.mp4", "clip.mjpeg"}) {
    const CliRun r = run("detect " + path(name));
    EXPECT_EQ(r.exit_code, 0) << name << r.err;
    EXPECT_EQ(count_lines(r.out), 20) << name;
  }
}

TEST_F(VideoCli, EveryStartAndFramesChooseTheFrames) {
  EXPECT_EQ(frame_indices(run("detect " + path("clip.mkv") + " --start 3 --every 4").out),
            (std::vector<long long>{3, 7, 11, 15, 19}));
  EXPECT_EQ(frame_indices(run("detect " + path("clip.mkv") + " --start 3 --every 4 --frames 2").out),
            (std::vector<long long>{3, 7}));
  EXPECT_EQ(frame_indices(run("detect " + path("clip.mkv") + " --frames 3").out), (std::vector<long long>{0, 1, 2}));
  // Seconds: 0.4 s at 25 frames/s is frame 10.
  EXPECT_EQ(frame_indices(run("detect " + path("clip.mkv") + " --start 0.4s --every 5").out),
            (std::vector<long long>{10, 15}));
  // Past the end: no lines, no error.
  const CliRun past = run("detect " + path("clip.mkv") + " --start 50");
  EXPECT_EQ(past.exit_code, 0) << past.err;
  EXPECT_EQ(past.out, "");
  // A chosen frame's line is the one the full run gives for it.
  const std::vector<nlohmann::json> all = json_lines(run("detect --mode paper " + path("clip.mkv")).out);
  const std::vector<nlohmann::json> some =
      json_lines(run("detect --mode paper " + path("clip.mkv") + " --start 7 --frames 1").out);
  ASSERT_EQ(some.size(), 1u);
  EXPECT_EQ(some[0]["segments"], all[7]["segments"]);
}

TEST_F(VideoCli, BadVideoFlagsAreUsageErrors) {
  expect_one_line_error("detect " + path("clip.mkv") + " --every 0", 2, "--every");
  expect_one_line_error("detect " + path("clip.mkv") + " --frames 0", 2, "--frames");
  expect_one_line_error("detect " + path("clip.mkv") + " --start soon", 2, "--start: expected a frame index");
  expect_one_line_error("detect " + path("clip.mkv") + " --start -3", 2, "--start");
  write_bytes("image.png", io::encode_png(frames_[0].view()));
  expect_one_line_error("detect " + path("image.png") + " --every 2", 2, "apply to video inputs");
}

TEST_F(VideoCli, ATruncatedVideoGivesItsFramesBeforeTheDamageThenTheErrorAndTheOtherInputs) {
  write_bytes("half.mkv",
              std::vector<std::uint8_t>(clip_.begin(), clip_.begin() + static_cast<std::ptrdiff_t>(clip_.size() / 2)));
  write_bytes("after.png", io::encode_png(frames_[0].view()));
  const CliRun r = run("detect " + path("half.mkv") + " " + path("after.png"));
  EXPECT_EQ(r.exit_code, 3) << r.err;
  const std::vector<nlohmann::json> lines = json_lines(r.out);
  ASSERT_GE(lines.size(), 4u);
  ASSERT_LT(lines.size(), 21u);
  const std::size_t frames = lines.size() - 1;
  for (std::size_t i = 0; i < frames; ++i) EXPECT_EQ(lines[i]["frame"], i);
  EXPECT_EQ(lines.back()["image"], path("after.png"));  // the next input still ran
  EXPECT_FALSE(lines.back().contains("frame"));
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_EQ(r.err.rfind("fieldline: " + path("half.mkv") + ": truncated", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("after " + std::to_string(frames) + " frames"), std::string::npos) << r.err;
}

TEST_F(VideoCli, AFileNamedLikeAVideoThatIsNotOneIsAnInputError) {
  write_text("notes.mp4", "these are notes, not a video\n");
  expect_one_line_error("detect " + path("notes.mp4"), 3, path("notes.mp4") + ": not a video file FFmpeg can read");
  expect_one_line_error("detect " + path("missing.mp4"), 3, path("missing.mp4") + ": cannot read the file");
  write_bytes("empty.mkv", {});
  expect_one_line_error("detect " + path("empty.mkv"), 3, path("empty.mkv") + ": ");
}

TEST_F(VideoCli, AVideoWithoutAVideoNameIsRecognisedByItsContent) {
  write_bytes("recording.bin", clip_);
  const CliRun r = run("detect " + path("recording.bin"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(count_lines(r.out), 20);
}

TEST_F(VideoCli, TwoJobsWriteWhatOneWrites) {
  write_bytes("half.mkv", std::vector<std::uint8_t>(clip_.begin(),
                                                    clip_.begin() + static_cast<std::ptrdiff_t>(clip_.size() * 2 / 3)));
  write_bytes("still.png", io::encode_png(frames_[3].view()));
  for (const std::string mode : {"paper", "robust"}) {
    const std::string args = "detect --mode " + mode + " " + path("clip.mkv") + " " + path("still.png") + " " +
                             path("half.mkv") + " " + path("clip.mkv") + " --every 2";
    const CliRun one = run(args + " -j 1");
    const CliRun two = run(args + " -j 2");
    EXPECT_EQ(one.exit_code, 3) << one.err;
    EXPECT_EQ(two.exit_code, 3) << two.err;
    EXPECT_GT(count_lines(one.out), 21);
    EXPECT_EQ(without_timing(two.out), without_timing(one.out)) << mode;
    EXPECT_EQ(two.err, one.err) << mode;
  }
}

TEST_F(VideoCli, DebugFiguresAreNamedByFrame) {
  const CliRun r = run("detect " + path("clip.mkv") + " --frames 2 --start 5 --debug-dir " + path("figures"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir_ / "figures" / "clip_f5.robust_segments.png"));
  EXPECT_TRUE(std::filesystem::exists(dir_ / "figures" / "clip_f6.robust_segments.png"));
}

TEST_F(VideoCli, CtrlCStopsAfterTheCurrentFramesWithWholeLinesAndExitCode130) {
  // A long clip (MJPEG encodes fast); figures make each frame slow enough that the run is still
  // going when the signal comes.
  {
    video::VideoEncoder encoder(320, 240, test::clip_options("avi", "mjpeg"));
    const std::vector<Image> frames = test::walking_frames(10, 320, 240);
    for (int i = 0; i < 3000; ++i) encoder.add(frames[static_cast<std::size_t>(i % 10)].view());
    write_bytes("long.avi", encoder.finish());
  }
  for (const int jobs : {1, 2}) {
    const std::string out = path("out.ndjson"), err = path("err.txt"), status_file = path("status.txt");
    std::filesystem::remove(out);
    std::filesystem::remove_all(dir_ / "figures");
    const std::string command = "( " + std::string(FIELDLINE_EXE) + " detect -j " + std::to_string(jobs) + " " +
                                path("long.avi") + " --debug-dir " + path("figures") + " --json " + out + " 2> " + err +
                                " & pid=$!; for i in $(seq 600); do [ -s " + out +
                                " ] && break; sleep 0.05; done; kill -INT $pid; wait $pid; echo $? > " + status_file +
                                " )";
    ASSERT_EQ(std::system(command.c_str()), 0);
    EXPECT_EQ(test::slurp(status_file), "130\n") << test::slurp(err);
    const std::string written = test::slurp(out);
    const int lines = count_lines(written);
    EXPECT_GT(lines, 0);
    EXPECT_LT(lines, 3000);
    ASSERT_FALSE(written.empty());
    EXPECT_EQ(written.back(), '\n');
    long long expected = 0;
    for (const nlohmann::json& line : json_lines(written)) EXPECT_EQ(line["frame"], expected++);  // whole, in order
    EXPECT_EQ(test::slurp(err), "fieldline: interrupted after " + std::to_string(lines) +
                                    " images and video frames; the output holds those\n");
  }
}

}  // namespace
}  // namespace fieldline
