image_width: 640
image_height: 480
camera_name: head_camera
camera_matrix:
  rows: 3
  cols: 3
  data: [414.868663, 0, 325.941939, 0, 415.156735, 246.123248, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.326515, 0.104372, 0.000716, -0.000296, 0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [310.553497, 0, 327.301211, 0, 0, 363.298584, 248.187469, 0, 0, 0, 1, 0]
