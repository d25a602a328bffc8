#!/usr/bin/env bash
# The batch figure of docs/BENCHMARKS.md: `fieldline detect` over a folder of rendered 640x480
# colour frames with -j 2 against -j 1, at 100, 1,000 and 10,000 frames: frames per second (decode
# included) and peak RSS, which must stay flat as the run grows.
#   usage: bench/batch_throughput.sh [FRAMES_DIR (default /tmp/fieldline-batch)] [ROUNDS (default 3)]
# Rounds alternate
# -j 1 and -j 2 so that both see the same machine load; the median of the rounds is reported.
# Writes docs/images/batch_throughput.png (needs python3-matplotlib) and prints a markdown table.
set -euo pipefail
cd "$(dirname "$0")/.."
exe=${FIELDLINE_EXE:-build/fieldline}
dir=${1:-/tmp/fieldline-batch}
rounds=${2:-3}
# 1,000 distinct frames are rendered once (about 0.6 GB, 5 min of one core) and kept for later runs;
# the 10,000-frame folder holds each of them 10 times under its own name (hard links: every file is
# still read, decoded and detected, but the disk holds 1,000).
mkdir -p "$dir/rendered"
have=$(find "$dir/rendered" -name 'render_*.png' | wc -l)
if [ "$have" -lt 1000 ]; then
  echo "rendering 1,000 frames into $dir/rendered (once)" >&2
  "$exe" render --camera data/cameras/msl_front.yaml --size 640x480 --colour --supersampling 1 --random-poses \
    --look noisy --count 1000 --seed 100 --quiet --out "$dir/rendered" > /dev/null
fi
for n in 100 1000 10000; do
  if [ ! -d "$dir/first$n" ]; then
    mkdir -p "$dir/first$n"
    i=0
    while [ "$i" -lt "$n" ]; do
      source_frame=$(printf '%s/rendered/render_%04d.png' "$dir" $((i % 1000)))
      ln "$source_frame" "$(printf '%s/first%d/frame_%05d.png' "$dir" "$n" "$i")"
      i=$((i + 1))
    done
  fi
done
results=$dir/results.tsv
echo -e "frames\tjobs\tround\tseconds\tpeak_rss_kb" > "$results"
for round in $(seq "$rounds"); do
  for n in 100 1000 10000; do
    folder=$dir/first$n
    for jobs in 1 2; do
      /usr/bin/time -f "%e %M" -o "$dir/time.txt" "$exe" detect -j "$jobs" --quiet --json /dev/null "$folder" 2> /dev/null
      read -r seconds rss < "$dir/time.txt"
      echo -e "$n\t$jobs\t$round\t$seconds\t$rss" >> "$results"
    done
  done
done
/usr/bin/python3 - "$results" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
table = {}
for r in rows:
    table.setdefault((int(r["frames"]), int(r["jobs"])), []).append((float(r["seconds"]), int(r["peak_rss_kb"])))
print("| frames | -j 1 frames/s | -j 2 frames/s | speed-up | -j 1 peak RSS (MB) | -j 2 peak RSS (MB) |")
print("|---|---|---|---|---|---|")
series = {1: [], 2: []}
frames_list = sorted({k[0] for k in table})
for n in frames_list:
    cells = []
    for jobs in (1, 2):
        seconds = statistics.median(s for s, _ in table[(n, jobs)])
        rss = max(m for _, m in table[(n, jobs)]) / 1024
        series[jobs].append((n, n / seconds, rss))
    f1, f2 = series[1][-1][1], series[2][-1][1]
    print(f"| {n:,} | {f1:.0f} | {f2:.0f} | {f2 / f1:.2f}x | {series[1][-1][2]:.1f} | {series[2][-1][2]:.1f} |")
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit(0)
fig, (speed, memory) = plt.subplots(1, 2, figsize=(9, 3.4))
for jobs, style in ((1, "o-"), (2, "s-")):
    speed.plot([n for n, _, _ in series[jobs]], [f for _, f, _ in series[jobs]], style, label=f"-j {jobs}")
    memory.plot([n for n, _, _ in series[jobs]], [m for _, _, m in series[jobs]], style, label=f"-j {jobs}")
for axis, label in ((speed, "frames per second (decode included)"), (memory, "peak RSS (MB)")):
    axis.set_xscale("log")
    axis.set_xlabel("frames in the run")
    axis.set_ylabel(label)
    axis.set_ylim(bottom=0)
    axis.grid(True, which="both", alpha=0.3)
    axis.legend()
fig.suptitle("fieldline detect over a folder of 640x480 colour PNGs (robust mode)")
fig.tight_layout()
fig.savefig("docs/images/batch_throughput.png", dpi=100)
PY
