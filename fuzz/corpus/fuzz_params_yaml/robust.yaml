mode: robust
boundary:
  enabled: true
  margin_px: 4
  run_fraction: 0.08
grouping:
  angle_deg: 15
  distance_px: 1.5
  extend_px: 5
  max_gap_px: 40
  max_hypotheses: 2048
  max_segments: 128
  merge_angle_deg: 3
  merge_distance_px: 3
  merge_gap_px: 60
  min_length_px: 10
  min_support: 4
  width_factor: 0.25
scan:
  column_spacing: 0
  column_step: 1
  pattern: grid
  rays: 64
  row_spacing: 0
  top_row_spacing_fraction: 0.5
stripes:
  box_radius_fraction: 0.1
  box_radius_max: 5
  contrast_fraction: 0.5
  direction_scale_max: 4
  edge_span: 2
  fall_fraction: 0.5
  flank_px: 2
  green_side_fraction: 0.3
  max_candidates: 4096
  max_width_bottom_fraction: 0.12
  max_width_top: 8
  noise_factor: 2.5
  signal: min_channel
  smoothing: true
  trigger_max: 60
  trigger_min: 10
  use_colour: true
  white_chroma_ratio: 1.2
  white_greenness_ratio: 1.05
