#pragma once
// fieldline::video: the frames of a video file (MP4, MKV, AVI, MJPEG, ... whatever container and
// codec FFmpeg's libavformat and libavcodec read) as fieldline Images in the pixel format a
// detector reads, and a small encoder that makes clips in memory (tests, benchmarks).
//
// Errors throw VideoError with a one-line message that says what is wrong but not which file (the
// caller knows the name and prefixes it), like fieldline::io. Nothing here prints or writes files:
// the encoder returns bytes.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "fieldline/image.hpp"

namespace fieldline::video {

class VideoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What the container says about the video stream, before any frame is decoded.
struct VideoInfo {
  int width = 0, height = 0;
  double fps = 0;                ///< the stream's average frame rate; 0 when the container does not say
  std::int64_t frame_count = 0;  ///< the container's frame count; 0 when it does not say (MKV)
  double duration = 0;           ///< seconds; 0 when unknown
  std::string codec;             ///< FFmpeg's codec name ("h264", "mpeg4", "mjpeg", ...)
  std::string container;         ///< FFmpeg's demuxer name ("mov,mp4,m4a,3gp,3g2,mj2", "matroska,webm", ...)
};

/// One decoded frame's place in the stream.
struct VideoFrame {
  std::int64_t index = -1;  ///< 0, 1, 2, ... in presentation order (the decoder's output order)
  bool has_pts = false;     ///< false when the stream gives this frame no timestamp
  double pts = 0;           ///< presentation timestamp in seconds (the stream's time_base)
};

struct ReaderOptions {
  /// grey8 (paper mode; the luma plane, limited range expanded to 0..255), rgb8 or yuyv8 (robust
  /// mode; full range as image.hpp defines them). Others throw std::invalid_argument.
  PixelFormat format = PixelFormat::grey8;
  /// With yuyv8: a video of odd width (which yuyv8 cannot hold) is read as rgb8 instead of refused;
  /// format() says which. For readers of both, such as robust mode, which then open a file once.
  bool odd_width_as_rgb8 = false;
  /// libavcodec's decoder threads. 1 by default: `fieldline detect -j N` gives the other cores to
  /// detectors, which cost more per frame than decoding; 0 lets FFmpeg choose (every core).
  int decoder_threads = 1;
};

/// A video file opened once: the demuxer, decoder, packet, frame and (only when the decoded
/// format needs it) the swscale context are allocated at open and reused for every frame.
///
///     fieldline::video::VideoReader reader("clip.mp4", {fieldline::PixelFormat::grey8});
///     fieldline::Image image;
///     fieldline::video::VideoFrame frame;
///     while (reader.read(image, frame)) detector.detect(image.view(), result);
///
/// Damage (a truncated file, a corrupt packet, a decoder error) throws VideoError from the read
/// after the last good frame: every frame decoded before the damage is returned first. Sizes are
/// checked against kMaxImageSide and kMaxImagePixels (image.hpp) before anything is allocated.
class VideoReader {
 public:
  /// Opens `path`. Throws VideoError when it cannot be read, holds no video stream, has no decoder
  /// here, or has a frame size of zero or over the caps (or an odd width for yuyv8); throws
  /// std::invalid_argument for bad options.
  explicit VideoReader(const std::string& path, const ReaderOptions& options = {});
  ~VideoReader();
  VideoReader(VideoReader&&) noexcept;
  VideoReader& operator=(VideoReader&&) noexcept;
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  const VideoInfo& info() const;
  PixelFormat format() const;

  /// Decodes the next frame into `image` (resized in the reader's format; its buffer is reused
  /// when large enough) and describes it in `frame`. Returns false at the end of a whole stream.
  /// Throws VideoError at the first damage, after the frames before it.
  bool read(Image& image, VideoFrame& frame);
  /// Decodes the next frame but does not convert it (for frames the caller drops: --start,
  /// --every). Returns false at the end; throws like read().
  bool skip(VideoFrame& frame);

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// True when FFmpeg recognises a video container in the first bytes of a file (the header alone,
/// with no help from the file's name), e.g. for telling video files from images in a list of
/// inputs. Still-image formats FFmpeg also reads (PNG, JPEG, GIF, ... through its image
/// demuxers) are not videos.
bool looks_like_video(const std::uint8_t* bytes, std::size_t size);

struct EncodeOptions {
  std::string container = "matroska";  ///< an FFmpeg muxer name: matroska, mp4, avi, mjpeg, ...
  std::string codec = "mpeg4";         ///< an FFmpeg encoder name: mpeg4, mjpeg, libx264, ffv1, ...
  double fps = 30;                     ///< frame rate (time base 1/fps; frame i has pts i / fps)
  std::int64_t bit_rate = 0;           ///< bits per second; 0 = the encoder's default (or its options')
  /// Encoder private options, e.g. {"crf", "18"}, {"preset", "veryfast"} for libx264.
  std::vector<std::pair<std::string, std::string>> codec_options;
  /// The encoder's global quality for codecs that take one (mpeg4, mjpeg: qscale 1..31, lower is
  /// better); 0 = unset.
  int qscale = 0;
};

/// Encodes frames into a video file held in memory: frames go in one at a time (grey8 or rgb8, all
/// of the size given), the file's bytes come out of finish().
class VideoEncoder {
 public:
  /// Throws VideoError for an unknown container or encoder, or one that refuses the settings;
  /// std::invalid_argument for a side outside 1..65535 (wider than the reader's caps, so that tests
  /// can make files it must refuse) or fps outside (0, 1000].
  VideoEncoder(int width, int height, const EncodeOptions& options = {});
  ~VideoEncoder();
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  /// Throws std::invalid_argument for a frame of another size or format, VideoError when encoding fails.
  void add(const ImageView& frame);
  /// Flushes the encoder, writes the trailer and returns the file. Throws VideoError.
  std::vector<std::uint8_t> finish();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace fieldline::video
