#pragma once
// Small videos made by the tests themselves: frames rendered by the repo's renderer (so their
// lines are known) and encoded in memory with libavcodec's encoders (fieldline::video).

#include <cstdint>
#include <string>
#include <vector>

#include "fieldline/truth/suite.hpp"
#include "fieldline/video/video_reader.hpp"

namespace fieldline::test {

/// `count` rgb8 frames of a robot walking 3 cm per frame across an MSL field of `look`, width x
/// height, deterministic for `seed`.
inline std::vector<Image> walking_frames(int count, int width, int height, Look look = Look::noisy,
                                         std::uint64_t seed = 7) {
  PinholeIntrinsics k;
  k.fx = k.fy = 320;
  CameraMount mount;
  mount.height = 0.75;
  mount.pitch = 0.349;
  const PinholeCamera camera = PinholeCamera(k, mount).resized(width, height);
  SuiteScene start = random_scene(field_preset("msl"), camera, look, seed, 3.0 * (width + height));
  RenderOptions options;
  options.supersampling = 1;
  std::vector<Image> frames;
  for (int i = 0; i < count; ++i) {
    Scene scene = start.scene;
    scene.pose.x += 0.03 * i;
    frames.push_back(render_scene(scene, options));
  }
  return frames;
}

/// The frames encoded as one video file, held in memory.
inline std::vector<std::uint8_t> encode_clip(const std::vector<Image>& frames, const video::EncodeOptions& options) {
  video::VideoEncoder encoder(frames.at(0).width(), frames.at(0).height(), options);
  for (const Image& frame : frames) encoder.add(frame.view());
  return encoder.finish();
}

/// Near-lossless settings for the codecs the tests use: MPEG-4 part 2 and MJPEG at qscale 2,
/// H.264 (libx264) at CRF 12 without B-frames.
inline video::EncodeOptions clip_options(const std::string& container, const std::string& codec, double fps = 25) {
  video::EncodeOptions options;
  options.container = container;
  options.codec = codec;
  options.fps = fps;
  if (codec == "libx264") {
    options.codec_options = {{"crf", "12"}, {"preset", "veryfast"}, {"bf", "0"}};
  } else {
    options.qscale = 2;
  }
  return options;
}

}  // namespace fieldline::test
