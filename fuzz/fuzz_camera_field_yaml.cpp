// Camera (pinhole in fieldline's, OpenCV's and ROS's formats, omni), mount and field YAML -> their loaders; a loaded
// pinhole camera also gives the expected stripe widths, as detect --camera does.
#include <cstdint>
#include <string>

#include "fieldline/config/camera_files.hpp"
#include "fieldline/config/scene_files.hpp"
#include "fieldline/geometry/camera.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldline;
  const std::string path = fuzz::write_temp("fieldline_fuzz_camera_field", data, size);
  const auto refused = [](const config::ConfigError& error) {
    if (std::string(error.what()).find('\n') != std::string::npos) std::abort();  // one line
  };
  try {
    const PinholeCamera camera = config::load_pinhole_camera(path);
    if (static_cast<long long>(camera.intrinsics().width) * camera.intrinsics().height <= (1 << 22)) {
      expected_stripe_widths(camera, 0.125);
    }
  } catch (const config::ConfigError& error) {
    refused(error);
  } catch (const std::exception& error) {
    fuzz::unexpected("load_pinhole_camera", error);
  }
  try {
    config::load_pinhole_intrinsics(path);
  } catch (const config::ConfigError& error) {
    refused(error);
  } catch (const std::exception& error) {
    fuzz::unexpected("load_pinhole_intrinsics", error);
  }
  try {
    config::load_camera_mount(path);
  } catch (const config::ConfigError& error) {
    refused(error);
  } catch (const std::exception& error) {
    fuzz::unexpected("load_camera_mount", error);
  }
  try {
    config::load_omni_camera(path);
  } catch (const config::ConfigError& error) {
    refused(error);
  } catch (const std::exception& error) {
    fuzz::unexpected("load_omni_camera", error);
  }
  try {
    config::load_field(path);
  } catch (const config::ConfigError& error) {
    refused(error);
  } catch (const std::exception& error) {
    fuzz::unexpected("load_field", error);
  }
  return 0;
}
