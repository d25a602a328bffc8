#!/usr/bin/env bash
# Writes the fuzz targets' seed corpora into fuzz/corpus/<target>/ (small files, kept in the repo).
# Needs a built fieldline command: scripts/make_fuzz_corpus.sh [build/fieldline]
set -euo pipefail
cd "$(dirname "$0")/.."
exe=$(realpath "${1:-build/fieldline}")
out=fuzz/corpus
rm -rf "$out"
mkdir -p "$out"/{fuzz_decode_detect,fuzz_image_view,fuzz_params_yaml,fuzz_camera_field_yaml,fuzz_truth_scoring,fuzz_localization}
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
# OpenCV's calibration YAML and ROS camera_info, as those tools write them, and a mount file.
cp tests/config/data/opencv_calibration.yaml tests/config/data/ros_camera_info.yaml tests/config/data/robot_mount.yaml \
   "$out/fuzz_camera_field_yaml/"
printf 'preset: spl\nletters: {A: 9.0}\n' > "$out/fuzz_camera_field_yaml/field_preset.yaml"
printf 'league: msl\nmeasured_to: outer_line_edge\nletters: {A: 22, B: 14, C: 6.9, D: 3.9, E: 2.25, F: 0.75, G: 0.75, H: 4, I: 3.6, J: 0.15, K: 0.125, L: 1, M: 1, N: 7.5, O: 1, P: 0.5, Q: 3.5}\n' \
  > "$out/fuzz_camera_field_yaml/field_msl.yaml"

# Truth + newline + detections, from a render and detect's output on it.
"$exe" render --camera data/cameras/msl_front.yaml --size 64x48 --pose -3,0.5,0.2 --out "$work/scene" > /dev/null
"$exe" detect "$work/scene/render_0000.png" > "$work/detections.json"
{ head -c -1 "$work/scene/render_0000.truth.json"; printf '\n'; cat "$work/detections.json"; } > "$out/fuzz_truth_scoring/render.txt"
printf '{"width": 60, "height": 40, "pose": {"x": 1, "y": 2, "theta": 0}, "lines": [{"line": "a", "samples": [[0, 20, 1.5], [59, 20, 1.5]]}], "limits": []}\n{"segments": [{"start": [-1e9, 20], "end": [1e9, 20]}, {"start": [1e308, 5], "end": [3, 4]}]}\n' \
  > "$out/fuzz_truth_scoring/hostile.txt"

# Localization programs (the byte format is fuzz/fuzz_localization.cpp's): a robot on the SPL field
# tracked over a few frames, a global search, and a hostile mix of special numbers.
python3 - "$out/fuzz_localization" <<'PY'
import sys, math, struct
out = sys.argv[1]
def plain(v, scale):  # 0xFF: always a plausible number, whatever the hostility byte
    u = max(0, min(65535, round((v / scale + 1) * 32767.5)))
    return bytes([0xFF]) + struct.pack('<H', u)
def special(tag):  # needs a hostility byte above 0
    return bytes([0, tag])
NAN, INF, NINF, BIG, NBIG, ZERO, NZERO, DENORM = range(8)
def line_points(pose):  # SPL centre lines (9 x 6 m, circle 0.75 m) seen from pose, within 4 m
    x0, y0, t = pose
    pts = [(0, y / 10) for y in range(-30, 31, 2)] + [(x / 10, 3) for x in range(-45, 46, 3)]
    pts += [(0.75 * math.cos(a / 10), 0.75 * math.sin(a / 10)) for a in range(0, 63, 3)]
    pts += [(-4.5, y / 10) for y in range(-30, 31, 3)]
    c, s = math.cos(t), math.sin(t)
    robot = [(c * (x - x0) + s * (y - y0), -s * (x - x0) + c * (y - y0)) for x, y in pts]
    return [(x, y) for x, y in robot if math.hypot(x, y) < 4 and abs(x) < 10 and abs(y) < 10]
def observations(points, sigma=0.05):
    points = points[::-(-len(points) // 64)]  # an even subsample: the harness takes at most 64
    b = bytes([0xFF]) + struct.pack('<H', len(points))  # 0xFF: a count up to 64 follows
    for x, y in points:
        b += plain(x, 10) + plain(y, 10) + plain(sigma, 0.5) + bytes([0])
    return b
def pose(p):
    return plain(p[0], 6) + plain(p[1], 4) + plain(p[2], 4)
def covariance(diagonal):
    return bytes([0]) + b''.join(plain(v, 1) for v in diagonal)
def op(code, dt=0.1):
    return bytes([code, round(dt * 256)])
truth = (-2.0, 1.0, 0.3)
seen = observations(line_points(truth))
track = bytes([0]) + op(6) + bytes([1]) + pose((-1.9, 1.1, 0.25)) + covariance((0.04, 0.04, 0.01))
for frame in range(4):
    track += op(2) + plain(0, 1) + plain(0, 1) + plain(0, 1) + op(4) + seen
track += op(7) + op(0) + seen + pose((-1.8, 0.9, 0.2)) + bytes([0]) + op(1) + seen
open(f'{out}/track.bin', 'wb').write(track)
search = bytes([0]) + op(1) + seen + op(6) + bytes([0]) + op(4) + seen + op(4) + seen
open(f'{out}/search.bin', 'wb').write(search)
def fnv(b):  # the harness's input hash (fuzz::hash)
    h = 1469598103934665603
    for x in b:
        h = ((h ^ x) * 1099511628211) % 2**64
    return h
# The same program with a final current() whose two bytes make the hash a multiple of 64: one of the
# inputs whose searches use the default grid.
default = next(search + bytes([op, t]) for op in range(7, 256, 8) for t in range(256) if fnv(search + bytes([op, t])) % 64 == 0)
open(f'{out}/search_default_grid.bin', 'wb').write(default)
hostile = bytes([128]) + op(0) + bytes([9])  # 9 observations
for x, y, sigma in [(special(NAN), plain(1, 10), plain(0.05, 0.5)), (special(INF), special(NINF), plain(0.05, 0.5)),
                    (special(BIG), special(NBIG), special(ZERO)), (plain(1, 10), plain(2, 10), special(NAN)),
                    (plain(1, 10), plain(-2, 10), plain(-0.1, 0.5)), (special(DENORM), special(NZERO), special(INF)),
                    (plain(3, 10), plain(0, 10), plain(0.05, 0.5)), (plain(0, 10), plain(3, 10), plain(0.05, 0.5)),
                    (plain(-1, 10), plain(1, 10), plain(0.05, 0.5))]:
    hostile += x + y + sigma + bytes([255])
hostile += special(NAN) + plain(0, 4) + special(BIG) + bytes([1]) + pose((0, 0, 0)) + bytes([1])  # prior: all-zero covariance
hostile += op(6) + bytes([1]) + pose((0, 0, 0)) + bytes([3]) + special(NAN) * 9
hostile += op(2) + special(INF) + plain(0, 1) + plain(0, 1) + bytes([2, 180]) + plain(1, 1) * 3  # then back in time
hostile += op(4) + seen + bytes([5, 230]) + bytes([7])
open(f'{out}/hostile.bin', 'wb').write(hostile)
PY
du -sh "$out"
