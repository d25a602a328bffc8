# The standard suite with 6 scenes per look instead of 25: for quick checks and the -j timing
# in the README (same seeds, so its scenes are the standard suite's first six per look).
# Run: build/fieldline eval --suite bench/quick_suite.yaml [-j N]
name: quick
field: msl
camera: ../data/cameras/msl_front.yaml
seed: 2026
scenes_per_look: 6
looks: [clean, noisy, hard, dim, sun]
sizes: [320x200, 640x480]
colour: true
min_visible_line_px: 100
