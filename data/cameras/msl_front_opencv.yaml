%YAML:1.0
---
calibration_time: "Tue 15 Dec 2026 02:40:00 UTC"
image_width: 640
image_height: 480
flags: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 3.2000000000000000e+02, 0., 3.1950000000000000e+02, 0.,
       3.2000000000000000e+02, 2.3950000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -5.0000000000000003e-02, 1.0000000000000000e-02, 0., 0., 0. ]
avg_reprojection_error: 2.1e-01
# data/cameras/msl_front.yaml as OpenCV's calibration writes it, with fieldline's mount added.
mount: {height: 0.75, pitch: 0.349, roll: 0, yaw: 0, x_offset: 0, y_offset: 0}
