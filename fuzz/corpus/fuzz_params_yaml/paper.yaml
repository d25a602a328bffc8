mode: paper
collinearity:
  max_search_points: 256
  tolerance: 5
detection_lines:
  origin: bottom
  ray_count: 64
selection_grid:
  cell_size: 20
transitions:
  trigger: 50
