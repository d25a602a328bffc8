#pragma once
// Camera files: fieldline's own pinhole and omnidirectional YAML, and the pinhole camera object of
// the JSON files the renderer writes.

#include <string>

#include <nlohmann/json.hpp>

#include "fieldline/config/config_error.hpp"
#include "fieldline/geometry/camera.hpp"
#include "fieldline/geometry/omni_calibration.hpp"

namespace fieldline::config {

/// A pinhole camera YAML file:
///   type: pinhole
///   width: 640
///   height: 480
///   fx: 320.0
///   fy: 320.0
///   cx: 319.5
///   cy: 239.5
///   distortion: [k1, k2, p1, p2, k3]    # OpenCV's order; optional
///   mount: {height: 0.75, pitch: 0.35, roll: 0, yaw: 0, x_offset: 0, y_offset: 0}   # m, rad
PinholeCamera load_pinhole_camera(const std::string& path);

/// An omnidirectional camera YAML file:
///   type: omni
///   width: 460
///   height: 460
///   centre: [230, 230]
///   rotation: 0                     # rad
///   table: [[radius_px, distance_m], ...]   # strictly increasing
OmniCamera load_omni_camera(const std::string& path);

/// The camera object of the renderer's JSON files ({"type": "pinhole", "width", ..., "mount": {...}}).
nlohmann::json camera_to_json(const PinholeCamera& camera);
/// Reads camera_to_json's object back. Throws ConfigError naming `where`.
PinholeCamera camera_from_json(const nlohmann::json& json, const std::string& where);

}  // namespace fieldline::config
