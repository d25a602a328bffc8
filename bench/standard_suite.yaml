# The standard suite: every look, 25 scenes each, at the paper's 320x200 and at 640x480,
# rendered on the fly (MSL field, the forward camera of data/cameras/msl_front.yaml).
# Run: build/fieldline eval --suite bench/standard_suite.yaml [--cmd 'DETECTOR {image}']
name: standard
field: msl
camera: ../data/cameras/msl_front.yaml
seed: 2026
scenes_per_look: 25
looks: [clean, noisy, hard, dim, sun]
sizes: [320x200, 640x480]
colour: true
min_visible_line_px: 100
