#!/usr/bin/python3
"""How many other segments cross each detected segment, against how much of it is a real line.

A goal net over the carpet is a grid of thin white bars: the robust detector takes its lower bars
for lines. A bar is crossed by the net's uprights; a field line by few others. This prints, per
number of crossings (an X, or being the through-line of a T, in `features.intersections`), the
detected length that is false (under half of its samples within 4 px of a truth sample) and true,
over a folder of rendered scenes, to show whether a crossing count separates nets from lines.

Run:  build/fieldline render --randomised bench/randomised_suite.yaml --seed 1000 --count 200 \\
          --size 640x480 --colour --out DIR   (the tuning split's seeds; never the held-out ones)
      /usr/bin/python3 bench/segment_crossings.py --fieldline build/fieldline DIR
"""

import argparse
import collections
import json
import math
import os
import subprocess
import sys


def truth_pixels(truth):
    """Every pixel within 4 px of a truth sample of a line or limit."""
    near = set()
    for line in truth["lines"] + truth.get("limits", []):
        for sample in line.get("samples", []):
            u, v = sample[0], sample[1]
            for x in range(int(u) - 4, int(u) + 5):
                for y in range(int(v) - 4, int(v) + 5):
                    if (x - u) ** 2 + (y - v) ** 2 < 16:
                        near.add((x, y))
    return near


def true_share(segment, near):
    (x0, y0), (x1, y1) = segment["start"], segment["end"]
    n = max(2, int(math.hypot(x1 - x0, y1 - y0) / 2))
    hits = sum((round(x0 + (x1 - x0) * i / (n - 1)), round(y0 + (y1 - y0) * i / (n - 1))) in near for i in range(n))
    return hits / n


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--fieldline", default="build/fieldline")
    parser.add_argument("scenes", help="a folder of NAME.png with NAME.truth.json beside each")
    args = parser.parse_args()
    run = subprocess.run([args.fieldline, "detect", args.scenes, "--quiet", "-j", "2", "--json", "-"],
                         capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"segment_crossings: fieldline detect failed ({run.returncode}): {run.stderr.strip()}")
    by_count = collections.defaultdict(lambda: [0.0, 0.0, 0])  # false px, true px, segments
    scenes = with_nets = 0
    crossed_most = collections.Counter()  # scene -> its segments with 4 or more crossings
    for line in run.stdout.splitlines():
        result = json.loads(line)
        base = os.path.splitext(os.path.basename(result["image"]))[0]
        with open(os.path.join(args.scenes, base + ".truth.json")) as f:
            truth = json.load(f)
        near = truth_pixels(truth)
        scenes += 1
        with_nets += bool(truth.get("variation", {}).get("goal_nets", {}).get("applied"))
        crossings = collections.Counter()
        for x in result["features"]["intersections"]:
            first, second = x["segments"]
            if x["type"] == "X":
                crossings[first] += 1
            if x["type"] in ("X", "T"):
                crossings[second] += 1  # a T's stem comes first, its through-line second
        for k, segment in enumerate(result["segments"]):
            (x0, y0), (x1, y1) = segment["start"], segment["end"]
            length = math.hypot(x1 - x0, y1 - y0)
            row = by_count[min(crossings[k], 5)]
            row[0 if true_share(segment, near) < 0.5 else 1] += length
            row[2] += 1
            if crossings[k] >= 4:
                crossed_most[base] += 1
    print("| crossings | false length (px) | true length (px) | segments |")
    print("|---|---|---|---|")
    for count in sorted(by_count):
        false, true, segments = by_count[count]
        print(f"| {count}{'+' if count == 5 else ''} | {false:.0f} | {true:.0f} | {segments} |")
    print(f"\n{with_nets} of {scenes} scenes have goal nets; segments with 4 or more crossings, by scene: "
          + (", ".join(f"{scene} {n}" for scene, n in sorted(crossed_most.items())) or "none"))


if __name__ == "__main__":
    main()
