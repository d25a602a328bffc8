// The one file of the bindings that uses the command's YAML loader (tools/fieldline/config.hpp,
// namespace fieldline::cli, static library fieldline_cli_support). When the loader moves into the
// library (target fieldline::config, header fieldline/config/detector_config.hpp, namespace
// fieldline::config, same names), change the include and the namespace alias below, and the
// target in python/CMakeLists.txt; nothing else. (load_camera_file uses the command's camera file
// reader, scene_config.hpp, which is not part of that move: keep it from fieldline_cli_support or
// move it too.)

#include "config_bridge.hpp"

#include <stdexcept>

#include "config.hpp"
#include "scene_config.hpp"

namespace fieldline::python {

namespace loader = fieldline::cli;

namespace {

loader::DetectorConfig to_config(const DetectorParams& params) {
  loader::DetectorConfig config;
  config.mode = params.paper_mode ? loader::DetectorMode::paper : loader::DetectorMode::robust;
  config.paper = params.paper;
  config.robust = params.robust;
  return config;
}

}  // namespace

DetectorParams params_from_yaml(const std::string& yaml_text, const std::string& source) {
  loader::DetectorConfig config;
  try {
    loader::apply_yaml_config(yaml_text, source, config);
  } catch (const loader::ConfigError& error) {
    throw std::invalid_argument(error.what());
  }
  DetectorParams params;
  params.paper_mode = config.mode == loader::DetectorMode::paper;
  params.paper = config.paper;
  params.robust = config.robust;
  return params;
}

PinholeCamera load_camera_file(const std::string& path) {
  try {
    return fieldline::cli::load_pinhole_camera(path);
  } catch (const loader::ConfigError& error) {
    throw std::invalid_argument(error.what());
  }
}

std::string params_to_json_text(const DetectorParams& params) { return loader::params_to_json(to_config(params)).dump(); }

}  // namespace fieldline::python
