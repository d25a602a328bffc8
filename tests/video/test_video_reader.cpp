// fieldline::video: frames, indices and timestamps of clips the test encodes itself from rendered
// frames; detection on the decoded frames against the source frames; damage and size limits.

#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"
#include "support/video_clips.hpp"

namespace fieldline {
namespace {

using video::VideoError;
using video::VideoFrame;
using video::VideoReader;

class Video : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("fieldline_video_" + std::to_string(::getpid()) + "_" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const std::string& name, const std::vector<std::uint8_t>& bytes, std::size_t size) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(size));
    return path;
  }
  std::string write(const std::string& name, const std::vector<std::uint8_t>& bytes) const {
    return write(name, bytes, bytes.size());
  }

  std::filesystem::path dir_;
};

struct Clip {
  const char* container;
  const char* codec;
  const char* extension;
};
const Clip kClips[] = {{"matroska", "mpeg4", "mkv"}, {"avi", "mjpeg", "avi"}, {"mp4", "libx264", "mp4"}};

double mean_abs_difference(const Image& a, const Image& b) {
  double sum = 0;
  const auto n = static_cast<std::size_t>(a.stride()) * static_cast<std::size_t>(a.height());
  for (std::size_t i = 0; i < n; ++i) sum += std::abs(int(a.data()[i]) - int(b.data()[i]));
  return sum / static_cast<double>(n);
}

TEST_F(Video, EveryFrameComesBackInOrderWithItsIndexAndTimestamp) {
  const std::vector<Image> frames = test::walking_frames(12, 160, 120);
  for (const Clip& clip : kClips) {
    SCOPED_TRACE(clip.codec);
    const std::string path = write(std::string("clip.") + clip.extension,
                                   test::encode_clip(frames, test::clip_options(clip.container, clip.codec, 25)));
    VideoReader reader(path, {PixelFormat::rgb8});
    EXPECT_EQ(reader.info().width, 160);
    EXPECT_EQ(reader.info().height, 120);
    EXPECT_DOUBLE_EQ(reader.info().fps, 25);
    Image image;
    VideoFrame frame;
    int count = 0;
    while (reader.read(image, frame)) {
      ASSERT_LT(count, 12);
      EXPECT_EQ(frame.index, count);
      ASSERT_TRUE(frame.has_pts);
      EXPECT_NEAR(frame.pts, count / 25.0, 1e-9);
      ASSERT_EQ(image.format(), PixelFormat::rgb8);
      // The walk moves the picture: frame i resembles source frame i more than its neighbours.
      const double own = mean_abs_difference(image, frames[static_cast<std::size_t>(count)]);
      EXPECT_LT(own, 6.0) << count;
      if (count > 0) {
        EXPECT_LT(own, mean_abs_difference(image, frames[static_cast<std::size_t>(count - 1)])) << count;
      }
      ++count;
    }
    EXPECT_EQ(count, 12);
    EXPECT_FALSE(reader.read(image, frame));  // and stays at the end
  }
}

TEST_F(Video, GreyAndYuyvAreFullRangeLikeTheImageFormats) {
  // Flat frames: H.264 and MPEG-4 store limited range (16..235), which the reader stretches back.
  std::vector<Image> frames;
  for (const int level : {0, 60, 128, 200, 255}) frames.emplace_back(64, 48, PixelFormat::grey8, level);
  for (const Clip& clip : kClips) {
    SCOPED_TRACE(clip.codec);
    const std::string path = write(std::string("flat.") + clip.extension,
                                   test::encode_clip(frames, test::clip_options(clip.container, clip.codec)));
    for (const PixelFormat format : {PixelFormat::grey8, PixelFormat::yuyv8}) {
      VideoReader reader(path, {format});
      Image image;
      VideoFrame frame;
      for (const int level : {0, 60, 128, 200, 255}) {
        ASSERT_TRUE(reader.read(image, frame));
        ASSERT_EQ(image.format(), format);
        const std::uint8_t* row = image.row(20);
        EXPECT_NEAR(row[0], level, 2) << "level " << level;
        if (format == PixelFormat::yuyv8) {
          EXPECT_NEAR(row[1], 128, 2);  // grey: no chroma
          EXPECT_NEAR(row[3], 128, 2);
          EXPECT_NEAR(row[2], level, 2);
        }
      }
    }
  }
}

TEST_F(Video, DetectionOnDecodedFramesMatchesTheSourceFrames) {
  const std::vector<Image> frames = test::walking_frames(6, 320, 240, Look::clean);
  const std::string path = write("walk.mp4", test::encode_clip(frames, test::clip_options("mp4", "libx264")));
  // Robust segments: the length of the source segments that decoded segments on the same line (both
  // ends within 2 px of it) cover, and the other way round. Where a run of stripes ends moves along
  // a line with the compression noise; across it, it must not.
  const auto covered = [](const std::vector<RobustSegment>& from, const std::vector<RobustSegment>& by) {
    double length = 0, covered_length = 0;
    for (const RobustSegment& s : from) {
      const double dx = s.end.x - s.start.x, dy = s.end.y - s.start.y, l = std::hypot(dx, dy);
      length += l;
      const auto across = [&](SubpixelPoint p) {
        return std::abs((p.x - s.start.x) * dy - (p.y - s.start.y) * dx) / l;
      };
      const auto along = [&](SubpixelPoint p) { return ((p.x - s.start.x) * dx + (p.y - s.start.y) * dy) / l; };
      double best = 0;
      for (const RobustSegment& t : by) {
        if (across(t.start) > 2.0 || across(t.end) > 2.0) continue;
        const double a = along(t.start), b = along(t.end);
        best = std::max(best, std::min(l, std::max(a, b)) - std::max(0.0, std::min(a, b)));
      }
      covered_length += best;
    }
    return length > 0 ? covered_length / length : 0.0;
  };
  for (const PixelFormat format : {PixelFormat::yuyv8, PixelFormat::rgb8}) {
    SCOPED_TRACE(static_cast<int>(format));
    VideoReader reader(path, {format});
    RobustDetector detector;
    RobustResult source, decoded;
    Image image;
    VideoFrame frame;
    for (const Image& original : frames) {
      ASSERT_TRUE(reader.read(image, frame));
      detector.detect(original.view(), source);
      detector.detect(image.view(), decoded);
      ASSERT_GE(source.segments.size(), 3u);
      EXPECT_GE(covered(source.segments, decoded.segments), 0.85) << frame.index;
      EXPECT_GE(covered(decoded.segments, source.segments), 0.85) << frame.index;
    }
  }
  // Paper mode reads grey: its points and segments are exact integers, compared the same way.
  VideoReader reader(path, {PixelFormat::grey8});
  PaperDetector paper;
  PaperResult source, decoded;
  Image image, grey;
  VideoFrame frame;
  int total = 0, found = 0;
  for (const Image& original : frames) {
    ASSERT_TRUE(reader.read(image, frame));
    to_grey(original.view(), grey);
    paper.detect(grey.view(), source);
    paper.detect(image.view(), decoded);
    for (const Segment& s : source.segments) {
      ++total;
      for (const Segment& t : decoded.segments) {
        const auto close = [](PixelPoint a, PixelPoint b) { return std::hypot(a.x - b.x, a.y - b.y) <= 8.0; };
        if ((close(s.start, t.start) && close(s.end, t.end)) || (close(s.start, t.end) && close(s.end, t.start))) {
          ++found;
          break;
        }
      }
    }
  }
  ASSERT_GT(total, 6);
  EXPECT_GE(found, 0.75 * total) << found << " of " << total;
}

TEST_F(Video, ATruncatedFileGivesTheFramesBeforeTheDamageThenAnError) {
  const std::vector<Image> frames = test::walking_frames(20, 160, 120);
  for (const Clip& clip : {kClips[0], kClips[1]}) {  // MP4 keeps its index at the end: cut, nothing is left
    SCOPED_TRACE(clip.codec);
    const std::vector<std::uint8_t> bytes = test::encode_clip(frames, test::clip_options(clip.container, clip.codec));
    const std::string path = write(std::string("half.") + clip.extension, bytes, bytes.size() / 2);
    VideoReader reader(path, {PixelFormat::grey8});
    Image image;
    VideoFrame frame;
    int count = 0;
    std::string error;
    try {
      while (reader.read(image, frame)) {
        EXPECT_EQ(frame.index, count);
        ++count;
      }
    } catch (const VideoError& e) {
      error = e.what();
    }
    EXPECT_GT(count, 3);
    EXPECT_LT(count, 20);
    EXPECT_NE(error.find("truncated"), std::string::npos) << error;
    EXPECT_NE(error.find(std::to_string(count)), std::string::npos) << error;  // says where
  }
  // The MP4's index is gone with its second half: refused at once.
  const std::vector<std::uint8_t> mp4 = test::encode_clip(frames, test::clip_options("mp4", "libx264"));
  const std::string path = write("half.mp4", mp4, mp4.size() / 2);
  try {
    VideoReader reader(path);
    FAIL() << "opened half an MP4";
  } catch (const VideoError& e) {
    EXPECT_NE(std::string(e.what()).find("moov atom not found"), std::string::npos) << e.what();
  }
}

TEST_F(Video, ACorruptPacketStopsAfterTheFramesBeforeIt) {
  const std::vector<Image> frames = test::walking_frames(12, 160, 120);
  std::vector<std::uint8_t> bytes = test::encode_clip(frames, test::clip_options("avi", "mjpeg"));
  // Frame 8's JPEG data overwritten (AVI's chunks are in frame order, after "movi").
  const std::string movi = "movi";
  std::size_t at =
      static_cast<std::size_t>(std::search(bytes.begin(), bytes.end(), movi.begin(), movi.end()) - bytes.begin());
  for (int seen = 0; seen <= 8; ++seen) {
    for (++at; at + 4 < bytes.size() &&
               !(bytes[at] == '0' && bytes[at + 1] == '0' && bytes[at + 2] == 'd' && bytes[at + 3] == 'c');)
      ++at;
  }
  ASSERT_LT(at + 600, bytes.size());
  // The JPEG's markers (start of image, tables) after the chunk's 8-byte header: undecodable.
  std::fill(bytes.begin() + static_cast<std::ptrdiff_t>(at + 8), bytes.begin() + static_cast<std::ptrdiff_t>(at + 200),
            0);
  const std::string path = write("corrupt.avi", bytes);
  VideoReader reader(path);
  Image image;
  VideoFrame frame;
  int count = 0;
  std::string error;
  try {
    while (reader.read(image, frame)) ++count;
  } catch (const VideoError& e) {
    error = e.what();
  }
  EXPECT_EQ(count, 8) << error;
  EXPECT_FALSE(error.empty());
}

TEST_F(Video, AFileThatIsNotAVideoIsRefusedWhenOpened) {
  const std::string text = write("notes.mp4", std::vector<std::uint8_t>(5000, 'x'));
  try {
    VideoReader reader(text);
    FAIL();
  } catch (const VideoError& e) {
    EXPECT_NE(std::string(e.what()).find("not a video file"), std::string::npos) << e.what();
  }
  EXPECT_THROW(VideoReader((dir_ / "missing.mkv").string()), VideoError);
  EXPECT_THROW(VideoReader(text, {PixelFormat::bgr8}), std::invalid_argument);
}

TEST_F(Video, AFrameSizeOverTheImageCapsIsRefusedBeforeDecoding) {
  // 16 x 16400: a small frame, but taller than kMaxImageSide (16384), as a hostile header could say.
  const std::vector<std::uint8_t> pixels(16 * 16400, 100);
  video::VideoEncoder encoder(16, 16400, test::clip_options("avi", "mjpeg"));
  encoder.add(ImageView::grey8(pixels.data(), 16, 16400));
  const std::string path = write("tall.avi", encoder.finish());
  try {
    VideoReader reader(path);
    FAIL() << "opened a 16x16400 video";
  } catch (const VideoError& e) {
    EXPECT_NE(std::string(e.what()).find("16x16400 is over the limit"), std::string::npos) << e.what();
  }
  // Just inside the cap it opens and decodes.
  std::vector<Image> inside(1, Image(16, 16384, PixelFormat::grey8, 100));
  VideoReader reader(write("tall_ok.avi", test::encode_clip(inside, test::clip_options("avi", "mjpeg"))));
  Image image;
  VideoFrame frame;
  EXPECT_TRUE(reader.read(image, frame));
  EXPECT_EQ(image.height(), 16384);
}

TEST_F(Video, TheImageBufferIsReusedFrameAfterFrame) {
  const std::vector<Image> frames = test::walking_frames(4, 160, 120);
  VideoReader reader(write("clip.mkv", test::encode_clip(frames, test::clip_options("matroska", "mpeg4"))),
                     {PixelFormat::yuyv8});
  Image image;
  VideoFrame frame;
  ASSERT_TRUE(reader.read(image, frame));
  const std::uint8_t* first = image.data();
  ASSERT_TRUE(reader.skip(frame));  // decoded, counted, not converted
  EXPECT_EQ(frame.index, 1);
  ASSERT_TRUE(reader.read(image, frame));
  EXPECT_EQ(frame.index, 2);
  EXPECT_EQ(image.data(), first);
}

// yuyv8 holds pixel pairs: an odd width is refused, or read as rgb8 when the reader says it reads
// both (robust mode), with the same pixels as an rgb8 reader's.
TEST_F(Video, AnOddWidthIsReadAsRgb8WhenTheReaderTakesEither) {
  const std::string path =
      write("odd.avi", test::encode_clip(test::walking_frames(2, 161, 120), test::clip_options("avi", "mjpeg")));
  EXPECT_THROW(VideoReader(path, {PixelFormat::yuyv8}), VideoError);
  video::ReaderOptions either;
  either.format = PixelFormat::yuyv8;
  either.odd_width_as_rgb8 = true;
  VideoReader reader(path, either);
  EXPECT_EQ(reader.format(), PixelFormat::rgb8);
  VideoReader rgb(path, {PixelFormat::rgb8});
  Image image, expected;
  VideoFrame frame;
  ASSERT_TRUE(reader.read(image, frame));
  ASSERT_TRUE(rgb.read(expected, frame));
  EXPECT_EQ(image.width(), 161);
  EXPECT_EQ(image.format(), PixelFormat::rgb8);
  EXPECT_EQ(mean_abs_difference(image, expected), 0.0);
  // An even width stays yuyv8.
  VideoReader even(
      write("even.avi", test::encode_clip(test::walking_frames(1, 160, 120), test::clip_options("avi", "mjpeg"))),
      either);
  EXPECT_EQ(even.format(), PixelFormat::yuyv8);
}

TEST_F(Video, ContainersAreRecognisedByTheirFirstBytes) {
  const std::vector<Image> frames = test::walking_frames(2, 64, 48);
  for (const Clip& clip : kClips) {
    const std::vector<std::uint8_t> bytes = test::encode_clip(frames, test::clip_options(clip.container, clip.codec));
    EXPECT_TRUE(video::looks_like_video(bytes.data(), std::min<std::size_t>(bytes.size(), 4096))) << clip.container;
  }
  const std::string text = "just some text, not a video at all\n";
  EXPECT_FALSE(video::looks_like_video(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  const std::string gif = "GIF89a and then some";  // an image FFmpeg reads too
  EXPECT_FALSE(video::looks_like_video(reinterpret_cast<const std::uint8_t*>(gif.data()), gif.size()));
  std::vector<std::uint8_t> noise(4096);
  for (std::size_t i = 0; i < noise.size(); ++i) noise[i] = static_cast<std::uint8_t>((i * 2654435761u) >> 13);
  EXPECT_FALSE(video::looks_like_video(noise.data(), noise.size()));
}

}  // namespace
}  // namespace fieldline
