#!/usr/bin/env bash
# Writes the fuzz targets' seed corpora into fuzz/corpus/<target>/ (small files, kept in the repo).
# Needs a built fieldline command: scripts/make_fuzz_corpus.sh [build/fieldline]
set -euo pipefail
cd "$(dirname "$0")/.."
exe=$(realpath "${1:-build/fieldline}")
out=fuzz/corpus
rm -rf "$out"
mkdir -p "$out"/{fuzz_decode_detect,fuzz_image_view,fuzz_params_yaml,fuzz_camera_field_yaml,fuzz_truth_scoring}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# Images: small renders (grey and colour PNG) and hand-made PNM files of every kind.
"$exe" render --camera data/cameras/msl_front.yaml --size 48x36 --pose -3,0.5,0.2 --out "$work/grey" > /dev/null
"$exe" render --camera data/cameras/msl_front.yaml --size 40x30 --pose -2,0,0.3 --colour --out "$work/colour" > /dev/null
cp "$work/grey/render_0000.png" "$out/fuzz_decode_detect/grey.png"
cp "$work/colour/render_0000.png" "$out/fuzz_decode_detect/colour.png"
python3 - "$out" <<'PY'
import sys, struct
out = sys.argv[1] + '/fuzz_decode_detect'
w, h = 16, 12
grey = bytes((x * 16 + y * 8) % 256 for y in range(h) for x in range(w))
open(f'{out}/grey.pgm', 'wb').write(b'P5\n16 12\n255\n' + grey)
open(f'{out}/colour.ppm', 'wb').write(b'P6\n16 12\n255\n' + bytes(v for g in grey for v in (g, 255 - g, 90)))
open(f'{out}/ascii.pgm', 'w').write('P2\n# a comment\n4 3\n15\n' + ' '.join(str(i % 16) for i in range(12)) + '\n')
open(f'{out}/ascii.ppm', 'w').write('P3\n2 2\n65535\n' + ' '.join(str(i * 5000) for i in range(12)) + '\n')
open(f'{out}/wide.pgm', 'wb').write(b'P5\n2 2\n65535\n' + struct.pack('>4H', 0, 1000, 40000, 65535))
# Raw views: width (2 bytes), height (2 bytes), padding, format, stride flag, then pixels.
views = sys.argv[1] + '/fuzz_image_view'
for fmt in range(5):
    open(f'{views}/view_{fmt}.bin', 'wb').write(bytes([16, 0, 12, 0, 3, fmt, 0]) + bytes((i * 7) % 256 for i in range(16 * 12 * 3 + 64)))
PY
# No JPEG seed: the command writes no JPEG and the repo holds none; libFuzzer reaches the JPEG
# reader from the FF D8 FF marker on its own (scripts/fuzz.sh's dictionary-free runs do).

# Params YAML: the effective configs of both modes and the bench's config.
"$exe" config --mode robust > "$out/fuzz_params_yaml/robust.yaml"
"$exe" config --mode paper > "$out/fuzz_params_yaml/paper.yaml"
cp bench/configs/robust_column_step_2.yaml "$out/fuzz_params_yaml/column_step_2.yaml"
printf 'mode: paper\ndetection_lines: {ray_count: 32, origin: [10, 20]}\ncollinearity: {tolerance: 5, max_search_points: 64}\n' \
  > "$out/fuzz_params_yaml/origin.yaml"

# Camera and field YAML.
cp data/cameras/*.yaml "$out/fuzz_camera_field_yaml/"
printf 'preset: spl\nletters: {A: 9.0}\n' > "$out/fuzz_camera_field_yaml/field_preset.yaml"
printf 'league: msl\nmeasured_to: outer_line_edge\nletters: {A: 22, B: 14, C: 6.9, D: 3.9, E: 2.25, F: 0.75, G: 0.75, H: 4, I: 3.6, J: 0.15, K: 0.125, L: 1, M: 1, N: 7.5, O: 1, P: 0.5, Q: 3.5}\n' \
  > "$out/fuzz_camera_field_yaml/field_msl.yaml"

# Truth + newline + detections, from a render and detect's output on it.
"$exe" render --camera data/cameras/msl_front.yaml --size 64x48 --pose -3,0.5,0.2 --out "$work/scene" > /dev/null
"$exe" detect "$work/scene/render_0000.png" > "$work/detections.json"
{ head -c -1 "$work/scene/render_0000.truth.json"; printf '\n'; cat "$work/detections.json"; } > "$out/fuzz_truth_scoring/render.txt"
printf '{"width": 60, "height": 40, "pose": {"x": 1, "y": 2, "theta": 0}, "lines": [{"line": "a", "samples": [[0, 20, 1.5], [59, 20, 1.5]]}], "limits": []}\n{"segments": [{"start": [-1e9, 20], "end": [1e9, 20]}, {"start": [1e308, 5], "end": [3, 4]}]}\n' \
  > "$out/fuzz_truth_scoring/hostile.txt"
du -sh "$out"
