# The randomised suite's quick version, for tests and CI: the same distribution as
# bench/randomised_suite.yaml (keep the two in step), 12 seeds per split, 2 scenes per preset,
# 320x200 only. The held-out split is only ever reported, never tuned on.
# Run: build/fieldline eval --suite bench/randomised_quick.yaml -j 2
name: randomised-quick
field: msl
camera: ../data/cameras/msl_front.yaml
scenes_per_look: 2
looks: [clean, noisy, hard, dim, sun]
sizes: [320x200]
colour: true
min_visible_line_px: 100
splits:
  tuning: [1000, 1011]
  held_out: [5000, 5011]   # only ever reported, never tuned on
randomised:
  # The robot's camera: focal length from the horizontal field of view at each size (pinhole,
  # square pixels, centred principal point).
  camera: {probability: 1, height_m: [0.3, 1.2], pitch_deg: [5, 50], hfov_deg: [50, 120], roll_deg: [-3, 3]}
  # OpenCV's k1, k2; halved until the lens is monotonic and invertible out to the image corners.
  distortion: {probability: 0.5, k1: [-0.2, 0.02], k2: [0.0, 0.03]}
  line_width: {probability: 1, width_m: [0.05, 0.12]}
  # Carpet colour (RGB before lighting) and its texture: amplitude and cells per metre.
  carpet: {probability: 1, red: [20, 70], green: [90, 150], blue: [20, 70], grain: [0.04, 0.3], grain_per_m: [15, 60]}
  # Mowing stripes in a uniformly drawn direction.
  stripes: {probability: 0.7, width_m: [0.5, 2.0], contrast: [0.02, 0.15]}
  # Lighting (changes pixel values, never where the lines are).
  dim: {probability: 0.2, contrast: [0.25, 0.5], offset: [5, 20]}
  white_balance: {probability: 0.4, red_gain: [0.75, 1.25], blue_gain: [0.75, 1.25]}
  vignetting: {probability: 0.4, strength: [0.2, 0.6]}
  gradient: {probability: 0.5, strength: [0.1, 0.45]}
  # Sunlit bands on the ground (windows): brighter, less saturated (0 grey .. 1 all colour kept),
  # warmer or cooler; direction uniform; the width is capped at 80 % of the period.
  sun_bands: {probability: 0.3, gain: [1.3, 2.0], width_m: [0.3, 1.5], period_m: [1.0, 4.0], saturation: [0.3, 1.0], warmth: [-0.15, 0.15]}
  # Shadows of the robots and people (ray-cast towards a sun at a uniform azimuth; length per
  # metre of height). Only visible when robots or legs stand in the scene.
  shadows: {probability: 0.4, darkness: [0.3, 0.7], length: [0.5, 2.0]}
  # Image faults. Blur reach is capped at 3 px (the scorer's margin): a blurred line's centre
  # does not move, so the truth stays exact.
  gaussian_noise: {probability: 0.6, sd: [2, 18]}
  salt_pepper: {probability: 0.2, fraction: [0.001, 0.02]}
  defocus: {probability: 0.3, radius_px: [0.5, 2.5]}
  motion_blur: {probability: 0.2, length_px: [2, 6]}
  jpeg: {probability: 0.4, quality: [20, 80]}
  # Occluders: solid objects in front of the camera (within 80 % of its field of view); the truth
  # drops every line sample they hide. Robots are black, grey, team blue, team red, or white.
  robots: {probability: 0.6, count: [1, 6], white_share: [0.2, 0.5], distance_m: [0.8, 7]}
  legs: {probability: 0.3, people: [1, 2], distance_m: [0.8, 5]}
  ball: {probability: 0.5, distance_m: [0.5, 5]}
  # Goal nets: strings (1.2 cm) with gaps; the truth drops samples behind a string only.
  goal_nets: {probability: 0.5, spacing_m: [0.08, 0.15], depth_m: [0.5, 1.0]}
  # Worn paint: the carpet shows where the wear noise exceeds 1 - wear; the truth is cut there.
  worn_paint: {probability: 0.3, wear: [0.1, 0.4], patch_m: [0.2, 1.0]}
