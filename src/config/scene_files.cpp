#include "fieldline/config/scene_files.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "yaml_loaders.hpp"
#include "yaml_reading.hpp"

namespace fieldline::config {

FieldModel load_field(const std::string& preset_or_path) {
  for (const std::string& preset : field_preset_names()) {
    if (preset == preset_or_path) return field_preset(preset);
  }
  if (!std::filesystem::exists(preset_or_path)) {
    throw ConfigError("--field " + preset_or_path + ": neither a preset (msl, msl18x12, spl, kidsize) nor a file");
  }
  return read_field(yaml::load_file(preset_or_path), preset_or_path);
}

FieldModel read_field(const YAML::Node& root, const std::string& source) {
  // Indexing a scalar or a list by key throws in yaml-cpp: the shape is checked first.
  if (!root.IsMap()) yaml::fail(source, "(top level)", "expected a mapping of keys");
  FieldLetters letters;
  bool have_league = false;
  if (root["preset"]) {
    const std::string preset = yaml::text(root["preset"], source, "preset");
    letters = yaml::wrap_invalid(source, [&] { return field_preset_letters(preset); });
    have_league = true;
  }
  yaml::for_each_key(root, source, "", [&](const std::string& key, const YAML::Node& value, const std::string& path) {
    if (key == "preset") return true;
    if (key == "league") {
      letters.league = yaml::text(value, source, path);
      have_league = true;
    } else if (key == "measured_to") {
      const std::string convention = yaml::text(value, source, path);
      if (convention == "outer_line_edge") {
        letters.measured_to = MeasuredTo::outer_line_edge;
      } else if (convention == "line_centre") {
        letters.measured_to = MeasuredTo::line_centre;
      } else {
        yaml::fail(source, path, "expected outer_line_edge or line_centre, got '" + yaml::one_line(convention) + "'");
      }
    } else if (key == "letters") {
      yaml::for_each_key(value, source, path,
                         [&](const std::string& letter, const YAML::Node& v, const std::string& p) {
                           letters.letters[letter] = yaml::number(v, source, p);
                           return true;
                         });
    } else {
      return false;
    }
    return true;
  });
  if (!have_league) yaml::fail(source, "league", "missing (msl, spl or kidsize), or give a preset");
  return yaml::wrap_invalid(source, [&] { return make_field(letters, std::filesystem::path(source).stem().string()); });
}

RobotPose parse_pose(const std::string& text) {
  const std::vector<double> v = yaml::parse_numbers(text, ',', 3, "--pose (X,Y,THETA in m, m, rad)");
  return {v[0], v[1], v[2]};
}

std::pair<int, int> parse_size(const std::string& text) {
  const std::vector<double> v = yaml::parse_numbers(text, 'x', 2, "size (WxH)");
  if (v[0] != std::floor(v[0]) || v[1] != std::floor(v[1]) || v[0] < 2 || v[1] < 2 || v[0] > kMaxRenderSide ||
      v[1] > kMaxRenderSide) {
    throw ConfigError("size '" + yaml::one_line(text) + "' must be two integers in 2.." +
                      std::to_string(kMaxRenderSide));
  }
  return {static_cast<int>(v[0]), static_cast<int>(v[1])};
}

void check_render_size(const PinholeCamera& camera, const std::string& source) {
  const PinholeIntrinsics& k = camera.intrinsics();
  if (k.width > kMaxRenderSide || k.height > kMaxRenderSide) {
    throw ConfigError(source + ": image size " + std::to_string(k.width) + "x" + std::to_string(k.height) +
                      " is over the renderer's cap of " + std::to_string(kMaxRenderSide) + "x" +
                      std::to_string(kMaxRenderSide) + " (give --size)");
  }
}

namespace {

// Every family with its probability and every parameter as [low, high]: the file documents the
// whole distribution, so nothing may be left to the library's defaults.
VariationSpec load_variation(const YAML::Node& node, const std::string& source, const std::string& prefix) {
  VariationSpec spec = VariationSpec::defaults();
  const auto& families = variation_families();
  std::vector<std::vector<bool>> seen(families.size());
  std::vector<bool> family_seen(families.size(), false), probability_seen(families.size(), false);
  for (std::size_t f = 0; f < families.size(); ++f) seen[f].assign(families[f].parameters.size(), false);
  yaml::for_each_key(node, source, prefix, [&](const std::string& name, const YAML::Node& value, const std::string& p) {
    const int f = VariationSpec::family_index(name);
    if (f < 0) return false;
    const auto fi = static_cast<std::size_t>(f);
    family_seen[fi] = true;
    yaml::for_each_key(value, source, p, [&](const std::string& parameter, const YAML::Node& v, const std::string& q) {
      if (parameter == "probability") {
        spec.families[fi].probability = yaml::number(v, source, q);
        probability_seen[fi] = true;
        return true;
      }
      const int k = VariationSpec::parameter_index(f, parameter);
      if (k < 0) return false;
      if (!v.IsSequence() || v.size() != 2) yaml::fail(source, q, "expected a range [LOW, HIGH]");
      spec.families[fi].ranges[static_cast<std::size_t>(k)] = {yaml::number(v[0], source, q),
                                                               yaml::number(v[1], source, q)};
      seen[fi][static_cast<std::size_t>(k)] = true;
      return true;
    });
    return true;
  });
  for (std::size_t f = 0; f < families.size(); ++f) {
    const std::string name = prefix + "." + families[f].name;
    if (!family_seen[f]) yaml::fail(source, name, "missing: the suite file writes down every family");
    if (!probability_seen[f]) yaml::fail(source, name + ".probability", "missing");
    for (std::size_t k = 0; k < seen[f].size(); ++k) {
      if (!seen[f][k]) yaml::fail(source, name + "." + families[f].parameters[k].name, "missing: a range [LOW, HIGH]");
    }
  }
  try {
    validate_variation_spec(spec);
  } catch (const std::invalid_argument& error) {
    yaml::fail(source, prefix, error.what());
  }
  return spec;
}

}  // namespace

SuiteSpec load_suite(const std::string& path) {
  const YAML::Node root = yaml::load_file(path);
  SuiteSpec suite;
  bool have_variation = false;
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  yaml::for_each_key(root, path, "", [&](const std::string& key, const YAML::Node& value, const std::string& p) {
    if (key == "name") {
      suite.name = yaml::text(value, path, p);
    } else if (key == "field") {
      const std::string field = yaml::text(value, path, p);
      // One vector: begin() and end() of two temporaries are a heap overflow (found by ASan).
      const std::vector<std::string> presets = field_preset_names();
      const bool preset = std::find(presets.begin(), presets.end(), field) != presets.end();
      suite.field = preset ? field : (base / field).string();
    } else if (key == "camera") {
      suite.camera = (base / yaml::text(value, path, p)).string();
    } else if (key == "seed") {
      const int seed = yaml::integer(value, path, p);
      if (seed < 0) yaml::fail(path, p, "must not be negative");
      suite.seed = static_cast<std::uint64_t>(seed);
    } else if (key == "scenes_per_look") {
      suite.scenes_per_look = yaml::integer(value, path, p);
      if (suite.scenes_per_look < 1 || suite.scenes_per_look > 10000) yaml::fail(path, p, "must be in 1..10000");
    } else if (key == "looks") {
      if (!value.IsSequence()) yaml::fail(path, p, "expected a list of looks");
      for (std::size_t i = 0; i < value.size(); ++i) {
        const std::string name = yaml::text(value[i], path, p);
        try {
          suite.looks.push_back(look_from_name(name));
        } catch (const std::invalid_argument& error) {
          yaml::fail(path, p, error.what());
        }
      }
    } else if (key == "sizes") {
      if (!value.IsSequence()) yaml::fail(path, p, "expected a list of WxH sizes");
      for (std::size_t i = 0; i < value.size(); ++i) {
        try {
          suite.sizes.push_back(parse_size(yaml::text(value[i], path, p)));
        } catch (const ConfigError& error) {
          yaml::fail(path, p, error.what());
        }
      }
    } else if (key == "colour") {
      suite.colour = yaml::boolean(value, path, p);
    } else if (key == "splits") {
      yaml::for_each_key(value, path, p, [&](const std::string& name, const YAML::Node& range, const std::string& q) {
        if (name != "tuning" && name != "held_out") return false;
        if (!range.IsSequence() || range.size() != 2) yaml::fail(path, q, "expected [FIRST_SEED, LAST_SEED]");
        const int first = yaml::integer(range[0], path, q), last = yaml::integer(range[1], path, q);
        if (first < 0 || last < first || last - first >= 100000) {
          yaml::fail(path, q, "expected 0 <= FIRST_SEED <= LAST_SEED, at most 100000 seeds");
        }
        suite.splits.push_back({name, static_cast<std::uint64_t>(first), static_cast<std::uint64_t>(last)});
        return true;
      });
    } else if (key == "randomised") {
      suite.variation = load_variation(value, path, p);
      have_variation = true;
    } else if (key == "min_visible_line_px") {
      suite.min_visible_line_px = yaml::number(value, path, p);
      if (!(suite.min_visible_line_px >= 0)) yaml::fail(path, p, "must be a non-negative number");
    } else {
      return false;
    }
    return true;
  });
  if (suite.camera.empty()) yaml::fail(path, "camera", "missing: a pinhole camera YAML file");
  if (suite.looks.empty()) suite.looks = all_looks();
  if (suite.sizes.empty()) yaml::fail(path, "sizes", "missing: a list of WxH sizes");
  if (!suite.splits.empty() && !have_variation) yaml::fail(path, "randomised", "missing: splits need a distribution");
  if (suite.splits.empty() && have_variation) yaml::fail(path, "splits", "missing: a randomised suite needs splits");
  return suite;
}

}  // namespace fieldline::config
