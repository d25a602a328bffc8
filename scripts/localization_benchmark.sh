#!/usr/bin/env bash
# The localization benchmark: rendered sequences of a robot driving at 30 frames/s (every look, the
# MSL and SPL fields, 300 frames each, a kidnap at frame 150 that puts the robot down in its own
# half, as after a penalty), localized from their images by `fieldline localize` and scored by
# `fieldline eval --localization`. Prints a Markdown table; with --write it replaces the
# "## Localization" section of docs/BENCHMARKS.md.
#
#   bash scripts/localization_benchmark.sh [--frames N] [--out DIR] [--split tuning|held-out] [--write]
#
# Two splits of seeds: "tuning" (101-105 MSL, 111-115 SPL), which the localizer's defaults were
# tuned on, and "held-out" (201-205, 211-215), which they never were.
#
# Rendering is the slow part (about 0.3 s per 640x480 frame, two sequences at a time); rendered
# sequences in DIR are reused.
set -euo pipefail
cd "$(dirname "$0")/.."
frames=300
out=out/localization
write=0
split=tuning
while [ $# -gt 0 ]; do
  case "$1" in
    --split) split=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --write) write=1; shift ;;
    *) echo "localization_benchmark: unknown argument $1" >&2; exit 2 ;;
  esac
done
exe=${FIELDLINE_EXE:-build/fieldline}  # another build's command can be named here
[ -x "$exe" ] || { echo "localization_benchmark: build first (bash scripts/setup.sh)" >&2; exit 2; }
case "$split" in
  tuning) seed_offset=0 ;;
  held-out) seed_offset=100; out="$out/held-out" ;;
  *) echo "localization_benchmark: --split is tuning or held-out" >&2; exit 2 ;;
esac
mkdir -p "$out"

render() {  # field, look, seed
  local dir="$out/$1_$2"
  [ -f "$dir/sequence.json" ] && return 0
  rm -rf "$dir.partial"
  "$exe" render --camera data/cameras/msl_front.yaml --field "$1" --look "$2" --colour --supersampling 1 \
    --sequence "$frames" --seed "$3" --kidnap-at $((frames / 2)) --kidnap-own-half --out "$dir.partial" > /dev/null
  mv "$dir.partial" "$dir"
}
jobs=()
for field in msl spl; do
  seed=$(( $([ "$field" = msl ] && echo 100 || echo 110) + seed_offset ))
  for look in clean noisy hard dim sun; do
    seed=$((seed + 1))
    render "$field" "$look" "$seed" &
    jobs+=($!)
    if [ ${#jobs[@]} -ge 2 ]; then wait "${jobs[0]}" || exit 1; jobs=("${jobs[@]:1}"); fi
  done
done
for job in "${jobs[@]}"; do wait "$job" || exit 1; done

table=$(mktemp)
{
  echo "| sequence | frames | median position (m) | p95 position (m) | median heading (deg) | p95 heading (deg) | tracking p95 position (m) | tracking p95 heading (deg) | off > 0.3 m | kidnap: frames to recover | update median (us) |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
  for field in msl spl; do
    for look in clean noisy hard dim sun; do
      dir="$out/${field}_${look}"
      start=$(python3 -c "import json,sys; p=json.load(open(sys.argv[1]))['steps'][0]['pose']; print('%r,%r,%r' % (p['x'], p['y'], p['theta']))" "$dir/sequence.json")
      "$exe" localize --sequence "$dir/sequence.json" --initial="$start" --side own --json "$dir/localization.ndjson" 2> /dev/null || true
      "$exe" eval --localization "$dir/localization.ndjson" --sequence "$dir/sequence.json" --format json > "$dir/score.json"
      python3 - "$dir" "${field} ${look}" <<'PY'
import json, sys, statistics
d = json.load(open(sys.argv[1] + "/score.json"))
updates = [json.loads(l)["timing_us"]["localization"] for l in open(sys.argv[1] + "/localization.ndjson") if "timing_us" in l]
k = d["kidnaps"][0] if d["kidnaps"] else None
recover = "-" if k is None else (str(k["frames_to_recover"]) if k["recovered"] else "not recovered")
t = d["tracking"]
print("| %s | %d | %.3f | %.3f | %.2f | %.2f | %.3f | %.2f | %.1f %% | %s | %.0f |" % (
    sys.argv[2], d["frames"], d["position_error_m"]["median"], d["position_error_m"]["p95"],
    d["heading_error_deg"]["median"], d["heading_error_deg"]["p95"], t["position_error_m"]["p95"],
    t["heading_error_deg"]["p95"], 100 * d["off_share"], recover, statistics.median(updates)))
PY
    done
  done
} > "$table"
cat "$table"
if [ "$write" = 1 ]; then
  python3 - "$table" "$split" <<'PY'
import sys
table, split = open(sys.argv[1]).read(), sys.argv[2]
intro = """## Localization

`bash scripts/localization_benchmark.sh --split tuning --write` and `... --split held-out --write`
(this section). Rendered sequences, 640x480 colour, the forward camera `data/cameras/msl_front.yaml`
(0.75 m up, 20 degrees down, 90 degrees wide), 30 frames/s, seeded random drives within a robot's
speed and turn limits, noisy odometry (the model in each `sequence.json`), a kidnap at frame 150
that puts the robot down in its own half. The tracker starts from the first true pose
(`--initial`) with the side prior `--side own` for its searches. "Tracking" columns leave out the
frames from the kidnap to its recovery; "off" counts every frame more than 0.3 m off, recovery
frames included; "update" is the localizer's median time per frame (prediction, fit, searches; the
detector not included). The defaults were tuned on the tuning split only.
"""
title = {"tuning": "### Tuning split (seeds 101-105 MSL, 111-115 SPL)",
         "held-out": "### Held-out split (seeds 201-205 MSL, 211-215 SPL), never tuned on"}[split]
sub = title + "\n\n" + table
path = "docs/BENCHMARKS.md"
text = open(path).read()
start = text.find("\n## Localization")
if start < 0:
    text = text.rstrip("\n") + "\n\n" + intro
    start = text.find("\n## Localization")
end = text.find("\n## ", start + 1)
section, rest = (text[start:end], text[end:]) if end >= 0 else (text[start:], "")
head = section[:section.find("\n### ")] if "\n### " in section else section
parts = {}
for chunk in section.split("\n### ")[1:]:
    parts[chunk.split("\n", 1)[0].split(" ")[0].lower()] = "### " + chunk.rstrip("\n")
parts[split.split("-")[0] if split == "tuning" else "held-out"] = sub.rstrip("\n")
ordered = [parts[k] for k in ("tuning", "held-out") if k in parts]
text = text[:start] + "\n" + intro.rstrip("\n") + "\n\n" + "\n\n".join(ordered) + "\n" + rest
open(path, "w").write(text)
PY
fi
rm -f "$table"
