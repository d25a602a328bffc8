#!/usr/bin/env bash
# Worst case per frame at the parameter caps (issue 13): runs `fieldline detect` on hostile
# 640x480 frames (noise, dense stripes, a grid of white lines on green) with every work-scaling
# parameter at the end of its range, and prints the slowest steady frame (timing_us.total, the
# first frame of each size excluded: it builds the per-layout tables) and the peak RSS.
#   usage: scripts/worst_case.sh [build/fieldline] [frames per image (default 20)]
set -euo pipefail
exe=${1:-build/fieldline}
frames=${2:-20}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

python3 - "$work" <<'PY'
import random, sys
w, h = 640, 480
out = sys.argv[1]
random.seed(13)
def save(name, kind, pixels):
    header = b'P5' if kind == 1 else b'P6'
    open(f'{out}/{name}', 'wb').write(header + f'\n{w} {h}\n255\n'.encode() + bytes(pixels))
save('noise_grey.pgm', 1, [random.getrandbits(8) for _ in range(w * h)])
save('noise_rgb.ppm', 3, [random.getrandbits(8) for _ in range(3 * w * h)])
green, white = (40, 140, 40), (235, 235, 235)
stripes, grid = [], []
for y in range(h):
    for x in range(w):
        stripes += white if (x % 6) < 2 else green
        grid += white if (x % 8) < 2 or (y % 8) < 2 else green
save('stripes.ppm', 3, stripes)
save('grid.ppm', 3, grid)
PY

cat > "$work/robust_caps.yaml" <<'YAML'
scan: {column_spacing: 1, row_spacing: 1, column_step: 1, top_row_spacing_fraction: 0.1}
stripes: {trigger_min: 1, trigger_max: 1, noise_factor: 0, max_width_top: 4096, max_width_bottom_fraction: 1,
          fall_fraction: 0, flank_px: 64, direction_scale_max: 8, edge_span: 4, box_radius_fraction: 1,
          box_radius_max: 8, contrast_fraction: 0, green_side_fraction: 0, white_chroma_ratio: 10,
          max_candidates: MAXC}
boundary: {enabled: false}
grouping: {distance_px: 100, width_factor: 10, angle_deg: 90, min_support: 2, max_gap_px: 1e5,
           min_length_px: 0, extend_px: 1000, max_segments: MAXS, max_hypotheses: MAXH,
           merge_angle_deg: 90, merge_distance_px: 1e5, merge_gap_px: 1e5}
YAML
cat > "$work/robust_caps_radial.yaml" <<'YAML'
scan: {pattern: radial, rays: RAYS}
stripes: {trigger_min: 1, trigger_max: 1, noise_factor: 0, max_width_top: 4096, max_width_bottom_fraction: 1,
          fall_fraction: 0, flank_px: 64, direction_scale_max: 8, edge_span: 4, box_radius_fraction: 1,
          box_radius_max: 8, contrast_fraction: 0, green_side_fraction: 0, white_chroma_ratio: 10,
          max_candidates: MAXC}
boundary: {enabled: false}
grouping: {distance_px: 100, width_factor: 10, angle_deg: 90, min_support: 2, max_gap_px: 1e5,
           min_length_px: 0, extend_px: 1000, max_segments: MAXS, max_hypotheses: MAXH,
           merge_angle_deg: 90, merge_distance_px: 1e5, merge_gap_px: 1e5}
YAML

# The caps as the library states them: the top of each validated range, read from the message
# that an out-of-range value (0) gives.
cap() {  # mode, section, key
  printf 'mode: %s\n%s: {%s: 0}\n' "$1" "$2" "$3" > "$work/probe.yaml"
  "$exe" config --config "$work/probe.yaml" 2>&1 | grep -o "$3 must be in [0-9]*\.\.[0-9]*," | grep -o '[0-9]*,$' | tr -d , || true
}
maxc=$(cap robust stripes max_candidates)
maxh=$(cap robust grouping max_hypotheses)
maxs=$(cap robust grouping max_segments)
maxr=$(cap paper detection_lines ray_count)
maxp=$(cap paper collinearity max_search_points)
minc=$(printf 'mode: paper\nselection_grid: {cell_size: 0}\n' > "$work/probe.yaml"; "$exe" config --config "$work/probe.yaml" 2>&1 | grep -o 'cell_size must be in [0-9]*' | grep -o '[0-9]*$' || true)
# A cap that cannot be read (a changed message) must stop the run, not measure a smaller one.
for value in "$maxc" "$maxh" "$maxs" "$maxr" "$maxp" "$minc"; do
  if ! [[ "$value" =~ ^[0-9]+$ ]]; then
    echo "worst_case: cannot read a cap from fieldline config's range messages (got '$value')" >&2
    exit 1
  fi
done
for f in robust_caps.yaml robust_caps_radial.yaml; do
  sed -i "s/MAXC/$maxc/; s/MAXS/$maxs/; s/MAXH/$maxh/; s/RAYS/$maxr/" "$work/$f"
done

images=("$work/noise_grey.pgm" "$work/noise_rgb.ppm" "$work/stripes.ppm" "$work/grid.ppm")
run() {  # label, then detect's arguments
  local label=$1; shift
  for image in "${images[@]}"; do
    local list=()
    for ((i = 0; i < frames + 1; ++i)); do list+=("$image"); done
    # One worker (-j 1): one detector, so only the first frame builds the tables (with a detector
    # per core, each worker's first frame would count as steady).
    /usr/bin/time -f "%M" -o "$work/rss" "$exe" detect -j 1 "$@" "${list[@]}" > "$work/out.jsonl"
    python3 - "$label" "$(basename "$image")" "$(cat "$work/rss")" "$work/out.jsonl" <<'PY'
import json, sys
label, image, rss_kb, path = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
frames = [json.loads(line) for line in open(path)]
steady = [f['timing_us']['total'] / 1000 for f in frames[1:]]
print(f"| {label} | {image} | {frames[0]['timing_us']['total'] / 1000:.1f} | {sorted(steady)[len(steady) // 2]:.1f} | "
      f"{max(steady):.1f} | {rss_kb / 1024:.0f} |")
PY
  done
}
echo "caps: rays $maxr, cell_size >= $minc, max_search_points $maxp, max_candidates $maxc, max_hypotheses $maxh, max_segments $maxs"
echo "| parameter set | image | first frame (ms) | median frame (ms) | slowest frame (ms) | peak RSS (MiB) |"
echo "|---|---|---|---|---|---|"
run "paper: trigger 0, cell $minc, rays $maxr, tolerance 1e9, max_search_points $maxp" \
  --mode paper --trigger 0 --cell "$minc" --rays "$maxr" --tolerance 1e9 --max-search-points "$maxp"
run "paper: trigger 0, cell $minc, rays $maxr, tolerance 5, max_search_points $maxp" \
  --mode paper --trigger 0 --cell "$minc" --rays "$maxr" --tolerance 5 --max-search-points "$maxp"
run "paper: trigger 0, origin centre, rays $maxr, max_search_points $maxp" \
  --mode paper --trigger 0 --cell "$minc" --origin centre --rays "$maxr" --tolerance 1e9 --max-search-points "$maxp"
run "robust: grid, every column and row, caps" --config "$work/robust_caps.yaml"
run "robust: radial $maxr rays, caps" --config "$work/robust_caps_radial.yaml"
run "robust: defaults" --mode robust
