// The one file of the bindings that uses fieldline::config, the loader the command uses too (its
// params YAML and camera files), so that Python gets the same keys, validation and messages.

#include "config_bridge.hpp"

#include <stdexcept>

#include "fieldline/config/camera_files.hpp"
#include "fieldline/config/detector_config.hpp"

namespace fieldline::python {

namespace loader = fieldline::config;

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
    return loader::load_pinhole_camera(path);
  } catch (const loader::ConfigError& error) {
    throw std::invalid_argument(error.what());
  }
}

std::string params_to_json_text(const DetectorParams& params) {
  return loader::params_to_json(to_config(params)).dump();
}

}  // namespace fieldline::python
