// The one file of the bindings that uses the command's YAML loader (tools/fieldline/config.hpp,
// namespace fieldline::cli, static library fieldline_cli_support). When the loader moves into the
// library (target fieldline::config, header fieldline/config/detector_config.hpp, namespace
// fieldline::config, same names), change the include and the namespace alias below, and the
// target in python/CMakeLists.txt; nothing else.

#include "config_bridge.hpp"

#include <stdexcept>

#include "config.hpp"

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

std::string params_to_json_text(const DetectorParams& params) { return loader::params_to_json(to_config(params)).dump(); }

}  // namespace fieldline::python
