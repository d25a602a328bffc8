#!/usr/bin/python3
"""Robust mode on cameras it was never tuned on: random pinhole cameras (height 0.3-1.2 m, pitch
5-50 deg, horizontal field of view 50-120 deg, no distortion), one small suite each, scored by
`fieldline eval --suite` without a camera model (as an outside evaluator runs it).

Two camera sets from two seeds: tune on one (--set tune), check on the other (--set check), so
that a change is not fitted to one set of views.

Run:  /usr/bin/python3 bench/varied_scenes.py --fieldline build/fieldline --set tune [--cameras 8]
      [--scenes 3] [-- extra eval flags, e.g. --config my.yaml]
Prints one row per camera (its F1 per look and size) and each look and size's F1 over all cameras.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

SET_SEEDS = {"tune": 11, "check": 29}
LOOKS = ["clean", "noisy", "hard", "sun"]
SIZES = ["320x200", "640x480"]


class SplitMix64:
    """The renderer's generator, so that a camera set is the same everywhere."""

    def __init__(self, seed):
        self.state = seed & 0xFFFFFFFFFFFFFFFF

    def next(self):
        self.state = (self.state + 0x9E3779B97F4A7C15) & 0xFFFFFFFFFFFFFFFF
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & 0xFFFFFFFFFFFFFFFF
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & 0xFFFFFFFFFFFFFFFF
        return z ^ (z >> 31)

    def uniform(self, low, high):
        return low + (high - low) * (self.next() >> 11) / float(1 << 53)


def cameras(set_name, count):
    engine = SplitMix64(SET_SEEDS[set_name])
    out = []
    for _ in range(count):
        height = engine.uniform(0.3, 1.2)
        pitch = engine.uniform(5, 50)
        hfov = engine.uniform(50, 120)
        out.append((height, pitch, hfov))
    return out


CAMERA_YAML = """type: pinhole
width: 640
height: 480
fx: {f:.3f}
fy: {f:.3f}
cx: 319.5
cy: 239.5
distortion: [0, 0, 0, 0, 0]
mount: {{height: {height:.3f}, pitch: {pitch:.4f}, roll: 0, yaw: 0, x_offset: 0, y_offset: 0}}
"""

SUITE_YAML = """name: varied
field: msl
camera: {camera}
seed: {seed}
scenes_per_look: {scenes}
looks: [{looks}]
sizes: [{sizes}]
colour: true
min_visible_line_px: 100
"""


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--fieldline", default="build/fieldline")
    parser.add_argument("--set", choices=sorted(SET_SEEDS), default="tune")
    parser.add_argument("--cameras", type=int, default=8)
    parser.add_argument("--scenes", type=int, default=3)
    parser.add_argument("-j", "--jobs", type=int, default=2)
    parser.add_argument("extra", nargs="*", help="extra flags for fieldline eval")
    args = parser.parse_args()
    totals = {}
    with tempfile.TemporaryDirectory() as folder:
        print("| camera | height (m) | pitch (deg) | hfov (deg) | " + " | ".join(
            f"{look} {size}" for size in SIZES for look in LOOKS) + " |")
        print("|---" * (4 + len(LOOKS) * len(SIZES)) + "|")
        for index, (height, pitch, hfov) in enumerate(cameras(args.set, args.cameras)):
            f = 320.0 / math.tan(math.radians(hfov) / 2)
            camera = os.path.join(folder, f"camera{index}.yaml")
            with open(camera, "w") as out:
                out.write(CAMERA_YAML.format(f=f, height=height, pitch=math.radians(pitch)))
            suite = os.path.join(folder, f"suite{index}.yaml")
            with open(suite, "w") as out:
                out.write(SUITE_YAML.format(camera=camera, seed=SET_SEEDS[args.set] * 1000 + index,
                                            scenes=args.scenes, looks=", ".join(LOOKS), sizes=", ".join(SIZES)))
            run = subprocess.run([args.fieldline, "eval", "--suite", suite, "--format", "json", "--quiet",
                                  "-j", str(args.jobs)] + args.extra, capture_output=True, text=True)
            if run.returncode != 0:
                sys.exit(f"varied_scenes: eval failed on camera {index}: {run.stderr.strip()}")
            rows = json.loads(run.stdout)
            f1 = {}
            for cell in rows["rows"]:
                key = (cell["look"], cell["size"])
                f1[key] = cell["f1"] if cell["f1"] is not None else float("nan")
                pooled = totals.setdefault(key, [0.0, 0.0, 0.0, 0.0])
                for k, name in enumerate(["correct_length_px", "detected_length_px", "covered_length_px",
                                          "truth_length_px"]):
                    pooled[k] += cell[name]
            print(f"| {index} | {height:.2f} | {pitch:.1f} | {hfov:.0f} | " + " | ".join(
                f"{f1.get((look, size), float('nan')):.3f}" for size in SIZES for look in LOOKS) + " |", flush=True)
    # F1 of each look and size over all cameras, from the pooled lengths (as the scorer pools scenes).
    means = []
    for size in SIZES:
        for look in LOOKS:
            correct, detected, covered, truth = totals[(look, size)]
            precision = correct / detected if detected else 0.0
            recall = covered / truth if truth else 0.0
            means.append(2 * precision * recall / (precision + recall) if precision + recall else 0.0)
    print("| pooled | | | | " + " | ".join(f"{m:.3f}" for m in means) + " |")
    print(f"mean of the pooled F1s {sum(means) / len(means):.3f}")


if __name__ == "__main__":
    main()
