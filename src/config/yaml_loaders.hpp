#pragma once
// The camera, mount and field loaders of camera_files.hpp and scene_files.hpp from a parsed YAML
// document (private to the library; the public loaders are these after yaml::load_file). `source`
// is the file's path: it names the file in messages, and relative file references in the document
// (`intrinsics: calibration.yaml`, `mount: mount.yaml`) are read beside it. fuzz_camera_field_yaml
// parses each input once and hands the document to all five.

#include <yaml-cpp/yaml.h>

#include <string>

#include "fieldline/geometry/camera.hpp"
#include "fieldline/geometry/field_model.hpp"

namespace fieldline::config {

PinholeCamera read_pinhole_camera(const YAML::Node& root, const std::string& source);
PinholeIntrinsics read_pinhole_intrinsics(const YAML::Node& root, const std::string& source);
CameraMount read_camera_mount(const YAML::Node& root, const std::string& source);
OmniCamera read_omni_camera(const YAML::Node& root, const std::string& source);
/// A field file's document (load_field's file case; presets are load_field's alone).
FieldModel read_field(const YAML::Node& root, const std::string& source);

}  // namespace fieldline::config
