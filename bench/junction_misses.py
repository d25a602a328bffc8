#!/usr/bin/python3
"""Why true junctions are missed: the eleventh round's diagnosis of `features.intersection_gap_px`.

For every complete true junction of a folder of rendered scenes with no detected intersection
within the scorer's radius (2.5 % of the width), it looks for a detected segment along each of the
junction's two lines (one covering at least a third of that line's truth samples within 40 px of
the junction). Where both are found and are not the same segment, it prints how far each segment
ends short of the point where the two meet, their angle, and how far that point lies from the true
junction. The summary counts the misses by cause.

Run:  build/fieldline render --randomised bench/randomised_suite.yaml --seed 1000 --count 200 \\
          --size 640x480 --colour --out DIR   (the tuning split's seeds; never the held-out ones)
      /usr/bin/python3 bench/junction_misses.py --fieldline build/fieldline DIR [--config C.yaml]
With `features: {intersection_gap_px: 12}` in C.yaml it gives the figures before the change.
"""

import argparse
import collections
import glob
import json
import math
import os
import subprocess


def distance_to_segment(p, a, b):
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = 0 if length2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2))
    return math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)


def segment_along(segments, samples, at):
    """The first detected segment covering a third of the line's samples near `at`, else None;
    the string "invisible" when the line has no sample there."""
    near = [s for s in samples if math.hypot(s[0] - at[0], s[1] - at[1]) < 40]
    if not near:
        return "invisible"
    for seg in segments:
        covered = sum(1 for q in near if distance_to_segment(q, seg["start"], seg["end"]) < q[2] + 3)
        if covered >= max(2, len(near) // 3):
            return seg
    return None


def meeting(a, b):
    """Where the lines of segments a and b meet, how far beyond each one's ends, and their angle."""
    ax, ay = a["end"][0] - a["start"][0], a["end"][1] - a["start"][1]
    bx, by = b["end"][0] - b["start"][0], b["end"][1] - b["start"][1]
    la, lb = math.hypot(ax, ay), math.hypot(bx, by)
    sine = (ax * by - ay * bx) / (la * lb)
    if abs(sine) < 1e-6:
        return None
    ox, oy = b["start"][0] - a["start"][0], b["start"][1] - a["start"][1]
    ta = (ox * by / lb - oy * bx / lb) / sine
    tb = (ox * ay / la - oy * ax / la) / sine
    point = (a["start"][0] + ta * ax / la, a["start"][1] + ta * ay / la)
    beyond = max(max(0, -ta, ta - la), max(0, -tb, tb - lb))
    return point, beyond, math.degrees(math.asin(min(1.0, abs(sine))))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fieldline", default="build/fieldline")
    parser.add_argument("--config")
    parser.add_argument("folder")
    args = parser.parse_args()
    pngs = sorted(glob.glob(os.path.join(args.folder, "*.png")))
    command = [args.fieldline, "detect", *pngs, "--json", "-", "--quiet"]
    if args.config:
        command += ["--config", args.config]
    results = subprocess.run(command, capture_output=True, text=True, check=True).stdout.splitlines()
    causes = collections.Counter()
    for png, line in zip(pngs, results):
        detected = json.loads(line)
        truth = json.load(open(png[:-4] + ".truth.json"))
        radius = 0.025 * truth["width"]
        lines = {l["line"]: l["samples"] for l in truth["lines"] + truth["limits"]}
        for junction in truth["features"]["intersections"]:
            if not junction["complete"]:
                continue
            at = junction["at"]
            found = [d for d in detected["features"]["intersections"]
                     if math.hypot(d["at"][0] - at[0], d["at"][1] - at[1]) <= radius]
            if found:
                causes["hit" if any(d["type"] == junction["type"] for d in found) else "wrong type"] += 1
                continue
            pair = [segment_along(detected["segments"], lines.get(name, []), at) for name in junction["lines"]]
            if not all(isinstance(s, dict) for s in pair):
                causes["missed: a line without its segment"] += 1
                continue
            met = meeting(*pair)
            if pair[0] is pair[1] or met is None:
                causes["missed: one segment matches both lines"] += 1
                continue
            point, beyond, angle = met
            error = math.hypot(point[0] - at[0], point[1] - at[1])
            if error > 8:
                cause = "missed: the segments meet elsewhere"
            elif angle < 25:
                cause = "missed: under 25 degrees"
            else:
                cause = "missed: ends %s short" % ("13-25 px" if 12 < beyond <= 25 else "%.0f px" % beyond)
            causes[cause] += 1
            print(truth["seed"], junction["type"], "angle %.0f" % angle, "short by %.0f px" % beyond,
                  "met %.1f px from the truth" % error)
    for cause, count in sorted(causes.items()):
        print("%4d  %s" % (count, cause))


if __name__ == "__main__":
    main()
