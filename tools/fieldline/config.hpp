#pragma once
// The YAML configuration: sections mirror the params structs one to one.
//
//   detection_lines: {ray_count: 64, origin: bottom}     # origin: bottom | centre | [x, y]
//   transitions:     {trigger: 50}
//   selection_grid:  {cell_size: 20}
//   collinearity:    {tolerance: 5, max_search_points: 256}
//
// Unknown keys are rejected with their full path. Precedence: defaults < file < flags.

#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "fieldline/paper_detector.hpp"

namespace fieldline::cli {

/// A problem with the configuration; the message is one line and names the key.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Overwrites the fields of `params` that `yaml_text` sets. `source` names the text in messages
/// (a file name). Throws ConfigError for malformed YAML, unknown keys, wrong types and
/// out-of-range values (the last via the library's validate()).
void apply_yaml_config(const std::string& yaml_text, const std::string& source, PaperParams& params);

/// Reads `path` and applies it. Throws ConfigError (also for an unreadable file).
void apply_config_file(const std::string& path, PaperParams& params);

/// Parses the --origin value: "bottom", "centre"/"center" or "X,Y". Throws ConfigError.
void parse_origin(const std::string& text, DetectionLineParams& params);
/// The origin as the config writes it: "bottom", "centre" or "X,Y".
std::string origin_text(const DetectionLineParams& params);

/// The effective configuration as YAML text (what `fieldline config` prints) and as JSON (the
/// "params" object of detect's output): same tree, same keys.
std::string params_to_yaml(const PaperParams& params);
nlohmann::json params_to_json(const PaperParams& params);

}  // namespace fieldline::cli
