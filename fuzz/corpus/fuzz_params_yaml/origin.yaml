mode: paper
detection_lines: {ray_count: 32, origin: [10, 20]}
collinearity: {tolerance: 5, max_search_points: 64}
