// Camera (pinhole in fieldline's, OpenCV's and ROS's formats, omni), mount and field YAML -> their loaders; a loaded
// pinhole camera also gives the expected stripe widths, as detect --camera does.
//
// Each input is parsed once (yaml::parse, the loaders' own parser) and the document goes to all five
// readers behind the public loaders (src/config/yaml_loaders.hpp): parsing the same text five
// times, from a temp file each time, was most of the time per input. One input in 32 (by a hash of
// its bytes, so a rerun takes the same path) also goes through the public path-taking loaders, from a
// temp file in /dev/shm (tmpfs; /tmp here is a disk, where rewriting a file costs more than a parse).
#include <cstdint>
#include <string>

#include "fieldline/config/camera_files.hpp"
#include "fieldline/config/scene_files.hpp"
#include "fieldline/geometry/camera.hpp"
#include "fuzz_support.hpp"
#include "yaml_loaders.hpp"
#include "yaml_reading.hpp"

namespace {

using namespace fieldline;

void refused(const config::ConfigError& error) {
  fuzz::expect_one_line_message("camera or field loader", error.what());
}

// `load(...)`, where a ConfigError is a refusal (one line) and any other exception a finding.
template <typename Load>
void expect_answer_or_refusal(const char* what, Load load) {
  try {
    load();
  } catch (const config::ConfigError& error) {
    refused(error);
  } catch (const std::exception& error) {
    fuzz::unexpected(what, error);
  }
}

// The camera's size is capped at kMaxImageSide a side, so this is bounded work for every camera a
// loader accepts.
void use_camera(const PinholeCamera& camera) { expected_stripe_widths(camera, 0.125); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Relative file references in the text (intrinsics:, mount:) are read beside the source: here,
  // the working directory.
  const std::string source = "fuzz_camera_field.yaml";
  YAML::Node root;
  bool parsed = false;
  expect_answer_or_refusal("parse", [&] {
    root = config::yaml::parse(text, source);
    parsed = true;
  });
  if (parsed) {
    expect_answer_or_refusal("read_pinhole_camera", [&] { use_camera(config::read_pinhole_camera(root, source)); });
    expect_answer_or_refusal("read_pinhole_intrinsics", [&] { config::read_pinhole_intrinsics(root, source); });
    expect_answer_or_refusal("read_camera_mount", [&] { config::read_camera_mount(root, source); });
    expect_answer_or_refusal("read_omni_camera", [&] { config::read_omni_camera(root, source); });
    expect_answer_or_refusal("read_field", [&] { config::read_field(root, source); });
  }
  if (fuzz::hash(data, size) % 32 == 0) {
    const std::string path = fuzz::write_temp("fieldline_fuzz_camera_field", data, size);
    expect_answer_or_refusal("load_pinhole_camera", [&] { use_camera(config::load_pinhole_camera(path)); });
    expect_answer_or_refusal("load_pinhole_intrinsics", [&] { config::load_pinhole_intrinsics(path); });
    expect_answer_or_refusal("load_camera_mount", [&] { config::load_camera_mount(path); });
    expect_answer_or_refusal("load_omni_camera", [&] { config::load_omni_camera(path); });
    expect_answer_or_refusal("load_field", [&] { config::load_field(path); });
  }
  return 0;
}
