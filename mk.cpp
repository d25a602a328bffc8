#include "support/video_clips.hpp"
#include <fstream>
int main(int argc, char** argv) {
  auto frames = fieldline::test::walking_frames(20, 160, 120);
  auto bytes = fieldline::test::encode_clip(frames, fieldline::test::clip_options("matroska", "mpeg4"));
  std::ofstream("/tmp/vexp/c.mkv", std::ios::binary).write((const char*)bytes.data(), bytes.size());
  std::ofstream("/tmp/vexp/h.mkv", std::ios::binary).write((const char*)bytes.data(), bytes.size()/2);
}
