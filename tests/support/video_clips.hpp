#pragma once
// Small videos made by the tests themselves: frames rendered by the repo's renderer (so their
// lines are known) and encoded in memory with libavcodec's encoders (fieldline::video).

#include <cstdint>
#include <string>
#include <vector>

#include "fieldline/truth/suite.hpp"
#include "fieldline/video/video_reader.hpp"

namespace fieldline::test {

/// A robot walking across an MSL field of `look`, seen by a 0.75 m high camera at width x height;
/// frame i is the start pose moved `step` metres per frame along the field's x and turned `turn`
/// radians per frame. Deterministic for `seed`.
struct WalkingClip {
  Scene start;
  double step = 0.03, turn = 0;
  RenderOptions options;
  Image frame(int i) const {
    Scene scene = start;
    scene.pose.x += step * i;
    scene.pose.theta += turn * i;
    return render_scene(scene, options);
  }
};

inline WalkingClip walking_clip(int width, int height, Look look = Look::noisy, std::uint64_t seed = 7) {
  PinholeIntrinsics k;
  k.fx = k.fy = 320;
  CameraMount mount;
  mount.height = 0.75;
  mount.pitch = 0.349;
  const PinholeCamera camera = PinholeCamera(k, mount).resized(width, height);
  // A pose with plenty of line in view (3 px of line per pixel of the image's width and height).
  WalkingClip clip{random_scene(field_preset("msl"), camera, look, seed, 3.0 * (width + height)).scene, 0.03, 0, {}};
  clip.options.supersampling = 1;
  return clip;
}

/// `count` rgb8 frames of walking_clip (3 cm per frame, straight on).
inline std::vector<Image> walking_frames(int count, int width, int height, Look look = Look::noisy,
                                         std::uint64_t seed = 7) {
  const WalkingClip clip = walking_clip(width, height, look, seed);
  std::vector<Image> frames;
  for (int i = 0; i < count; ++i) frames.push_back(clip.frame(i));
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
