# A forward-looking robot camera, as on the paper's robot: 0.75 m above the ground, pitched
# 20 degrees down, 90 degrees horizontal field of view at 640x480, mild barrel distortion.
# Intrinsics are for 640x480; `--size` rescales them (square pixels kept).
type: pinhole
width: 640
height: 480
fx: 320.0
fy: 320.0
cx: 319.5
cy: 239.5
distortion: [-0.05, 0.01, 0.0, 0.0, 0.0]   # k1, k2, p1, p2, k3 (OpenCV's order)
mount:
  height: 0.75       # metres
  pitch: 0.349       # radians (20 degrees), positive looks down
  roll: 0.0
  yaw: 0.0
  x_offset: 0.0
  y_offset: 0.0
