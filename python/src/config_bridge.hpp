#pragma once
// Detector parameters from YAML text, and back as JSON text: fieldline::config, the command's
// loader, so that Python gets exactly its keys, validation and one-line messages. Only
// config_bridge.cpp names fieldline::config.

#include <string>

#include "fieldline/geometry/camera.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"

namespace fieldline::python {

struct DetectorParams {
  bool paper_mode = false;  ///< the text's `mode:` (robust when absent)
  PaperParams paper;
  RobustParams robust;
};

/// Defaults overwritten by `yaml_text` (YAML or JSON text). `source` prefixes the messages (a file
/// name, or "params" for a dict). Throws std::invalid_argument with the loader's one-line message.
DetectorParams params_from_yaml(const std::string& yaml_text, const std::string& source);

/// The effective parameters as JSON text (the "params" object of `fieldline detect --json`).
std::string params_to_json_text(const DetectorParams& params);

/// A pinhole camera YAML file (data/cameras/*.yaml, the command's --camera). Throws
/// std::invalid_argument with the loader's message.
PinholeCamera load_camera_file(const std::string& path);

}  // namespace fieldline::python
