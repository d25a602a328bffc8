#!/usr/bin/env bash
# The README's "on your robot" program on a rendered frame seen five times: the tracker must find
# the pose it was rendered from (-2 m, 1 m, 0.3 rad; the own half, so no mirror) within 10 cm and
# 0.05 rad, with a tuned YAML that `fieldline config` printed and an OpenCV calibration file.
set -euo pipefail
example=$1 fieldline=$2 source_dir=$3
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
"$fieldline" render --camera "$source_dir/data/cameras/msl_front.yaml" --pose -2,1,0.3 --colour --supersampling 1 \
  --seed 3 --out "$scratch" > /dev/null
"$fieldline" config --config "$source_dir/data/configs/robust_tuned_example.yaml" > "$scratch/tuned.yaml"
frame=$scratch/render_0000.png
"$example" "$scratch/tuned.yaml" "$source_dir/data/cameras/msl_front_opencv.yaml" "$frame" "$frame" "$frame" "$frame" \
  "$frame" | tee "$scratch/out.txt"
tail -n 1 "$scratch/out.txt" | awk '
  { x = $(NF - 7); y = $(NF - 4); theta = $(NF - 1) }
  $0 !~ /tracking/ { print "not tracking"; exit 1 }
  (x + 2) ^ 2 > 0.01 || (y - 1) ^ 2 > 0.01 || (theta - 0.3) ^ 2 > 0.0025 { print "pose off: " x ", " y ", " theta; exit 1 }'
