# Where the head camera sits: metres above the ground and forward of the robot's centre, radians.
mount:
  height: 0.48
  pitch: 0.61
  x_offset: 0.02
