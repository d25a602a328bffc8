#pragma once
// The YAML configuration: sections mirror the params structs one to one.
//
//   mode: robust                                         # robust (default) | paper
//   # paper mode (PaperParams)
//   detection_lines: {ray_count: 64, origin: bottom}     # origin: bottom | centre | [x, y]
//   transitions:     {trigger: 50}
//   selection_grid:  {cell_size: 20}
//   collinearity:    {tolerance: 5, max_search_points: 256}
//   # robust mode (RobustParams)
//   scan:     {pattern: grid, column_spacing: 0, row_spacing: 0, ...}
//   stripes:  {signal: min_channel, box_radius_fraction: 0.1, noise_factor: 2.5, fall_fraction: 0.5, ...}
//   boundary: {enabled: true, run_fraction: 0.25, margin_px: 4}
//   grouping: {distance_px: 1.5, angle_deg: 15, min_support: 4, ...}
//
// Unknown keys are rejected with their full path. Precedence: defaults < file < flags.

#include <string>

#include <nlohmann/json.hpp>

#include "fieldline/config/config_error.hpp"
#include "fieldline/paper_detector.hpp"
#include "fieldline/robust_detector.hpp"

namespace fieldline::config {

enum class DetectorMode { robust, paper };
const char* mode_name(DetectorMode mode);
/// "robust" or "paper"; throws ConfigError.
DetectorMode mode_from_name(const std::string& name);

/// Everything a detector is configured with: which mode, and both modes' parameters.
struct DetectorConfig {
  DetectorMode mode = DetectorMode::robust;
  PaperParams paper;
  RobustParams robust;
};

/// Overwrites the fields of `config` that `yaml_text` sets. `source` names the text in messages
/// (a file name). Throws ConfigError for malformed YAML, unknown keys, wrong types and
/// out-of-range values (the last via the library's validate()).
void apply_yaml_config(const std::string& yaml_text, const std::string& source, DetectorConfig& config);

/// Reads `path` and applies it. Throws ConfigError (also for an unreadable file).
void apply_config_file(const std::string& path, DetectorConfig& config);

/// Parses the --origin value: "bottom", "centre"/"center" or "X,Y". Throws ConfigError.
void parse_origin(const std::string& text, DetectionLineParams& params);
/// The origin as the config writes it: "bottom", "centre" or "X,Y".
std::string origin_text(const DetectionLineParams& params);

/// The effective configuration as YAML text (what `fieldline config` prints: the mode's sections in
/// the parameter table's order, each value commented with its range, unit and meaning) and as
/// JSON (the "params" object of detect's output): the mode and its sections, same tree, same keys.
std::string params_to_yaml(const DetectorConfig& config);
nlohmann::json params_to_json(const DetectorConfig& config);
nlohmann::json params_to_json(const PaperParams& params);
nlohmann::json params_to_json(const RobustParams& params);

/// The defaults of one mode as a Markdown table (parameter, default, range, meaning): the README's
/// parameter tables are this text (`fieldline config --markdown`).
std::string params_markdown(DetectorMode mode);

}  // namespace fieldline::config
