type: pinhole
intrinsics: ros_camera_info.yaml   # relative to this file
mount: robot_mount.yaml
