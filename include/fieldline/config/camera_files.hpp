#pragma once
// Camera files: fieldline's own pinhole and omnidirectional YAML, and the pinhole camera object of
// the JSON files the renderer writes.

#include <string>

#include <nlohmann/json.hpp>

#include "fieldline/config/config_error.hpp"
#include "fieldline/geometry/camera.hpp"
#include "fieldline/geometry/omni_calibration.hpp"

namespace fieldline::config {

/// A pinhole camera file, in any of three formats (told apart by their keys):
///
/// fieldline's own:
///   type: pinhole
///   width: 640
///   height: 480
///   fx: 320.0
///   fy: 320.0
///   cx: 319.5
///   cy: 239.5
///   distortion: [k1, k2, p1, p2, k3]    # OpenCV's order; optional
///   mount: {height: 0.75, pitch: 0.35, roll: 0, yaw: 0, x_offset: 0, y_offset: 0}   # m, rad
/// where `intrinsics: calibration.yaml` may replace width ... distortion (an OpenCV or ROS file,
/// relative to this one) and `mount: mount.yaml` the mount mapping (see load_camera_mount). A
/// missing mount is the CameraMount defaults.
///
/// OpenCV's calibration YAML as cv::FileStorage writes it (`%YAML:1.0`, `image_width`,
/// `image_height`, `camera_matrix` and `distortion_coefficients` as `!!opencv-matrix`), or ROS
/// camera_info YAML (camera_calibration_parsers: the same names without the tag, plus
/// `distortion_model: plumb_bob`). Those tools' other keys are ignored. Such a file has no mount,
/// so it needs a `mount` key added (a mapping or a file name): a default mount would put every
/// ground point in the wrong place. Distortion: 4, 5, 8, 12 or 14 coefficients, those past k3
/// zero.
///
/// Throws ConfigError naming the file and the key.
PinholeCamera load_pinhole_camera(const std::string& path);

/// The intrinsics of any of the three formats above (the mount, if any, is not read).
PinholeIntrinsics load_pinhole_intrinsics(const std::string& path);

/// A mount file: `mount: {height, pitch, roll, yaw, x_offset, y_offset}` or those keys at the top
/// level (metres, radians; missing keys keep CameraMount's defaults).
CameraMount load_camera_mount(const std::string& path);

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
