#!/usr/bin/python3
"""Where robust mode's false and missed length comes from, over a folder of rendered scenes.

The suite's table gives precision and recall; this splits what is lost by cause, so that a change
aims at the largest part:
- false length (detected, farther from every truth sample of a line or limit than its half width
  plus 3 px, the scorer's margin), by where it lies:
  above the carpet's edge, along a truth line across a gap in its samples (worn paint or an
  occluder bridged), or elsewhere on the carpet (bands of light, nets, robots);
- missed length (truth pieces at least 2 px wide, as the scorer requires, not covered by a segment
  within half their width plus 3 px and 15 degrees), by the piece's width and by whether accepted
  candidates lie on it (found but not grouped) or none do (never found, or rejected); and, for
  those with none, by the reason most of the rejected stripes within half their width plus 8 px
  of the piece's middle were rejected for (`stripes.record_rejected` is turned on for this; it
  changes no detection).
Both are approximations of `fieldline eval`'s scorer, for diagnosis, not for reporting.

Run (the tuning split's seeds; never the held-out ones):
      build/fieldline render --randomised bench/randomised_suite.yaml --seed 1000 --count 200 \\
          --size 640x480 --colour --out DIR
      PYTHONPATH=build/python /usr/bin/python3 bench/error_causes.py DIR [--config C.yaml]
"""

import argparse
import collections
import glob
import json
import math
import os

import fieldline


def distance_to_segment(px, py, x0, y0, x1, y1):
    dx, dy = x1 - x0, y1 - y0
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((px - x0) * dx + (py - y0) * dy) / length2))
    return math.hypot(px - x0 - t * dx, py - y0 - t * dy)


def angle_between(ax, ay, bx, by):
    angle = abs(math.degrees(math.atan2(ax * by - ay * bx, ax * bx + ay * by)))
    return min(angle, 180 - angle)


class TruthIndex:
    """The truth samples of one scene in 8 px cells, and each line's samples in order."""

    CELL = 8

    def __init__(self, truth):
        self.cells = collections.defaultdict(list)
        for line in truth["lines"] + truth.get("limits", []):
            for u, v, half_width in line["samples"]:
                self.cells[(int(u // self.CELL), int(v // self.CELL))].append((u, v, half_width))
        self.max_half_width = max((half for samples in self.cells.values() for _, _, half in samples), default=0)
        self.polylines = collections.defaultdict(list)
        for line in truth["lines"]:
            self.polylines[line["line"]] += [(u, v) for u, v, _ in line["samples"]]
        self.edge = [(u, v) for line in truth.get("limits", []) for u, v, _ in line["samples"]]

    def near_sample(self, u, v, margin=3.0):
        cu, cv = int(u // self.CELL), int(v // self.CELL)
        reach = 2 + int(self.max_half_width // self.CELL)
        return any(math.hypot(u - su, v - sv) <= half + margin for du in range(-reach, reach + 1)
                   for dv in range(-reach, reach + 1) for su, sv, half in self.cells.get((cu + du, cv + dv), ()))

    def above_carpet_edge(self, u, v):
        rows = [sv for su, sv in self.edge if abs(su - u) < 6]
        return bool(rows) and v < min(rows) - 4

    def along_a_line(self, u, v):
        return any(distance_to_segment(u, v, *a, *b) < 4 for points in self.polylines.values()
                   for a, b in zip(points, points[1:]))


def false_causes(segments, index, into):
    for x0, y0, x1, y1 in segments:
        length = math.hypot(x1 - x0, y1 - y0)
        n = max(2, int(length / 2))
        for i in range(n):
            u, v = x0 + (x1 - x0) * i / (n - 1), y0 + (y1 - y0) * i / (n - 1)
            if index.near_sample(u, v):
                continue
            if index.above_carpet_edge(u, v):
                cause = "above the carpet's edge"
            elif index.along_a_line(u, v):
                cause = "along a truth line, across a gap"
            else:
                cause = "elsewhere on the carpet"
            into[cause] += length / n


def width_class(width):
    return "2-3 px" if width < 3 else "3-5 px" if width < 5 else "5-10 px" if width < 10 else "10+ px"


def nearest_rejection(mu, mv, half, rejected):
    reasons = collections.Counter(reason for x, y, reason in rejected if math.hypot(x - mu, y - mv) < half + 8)
    return reasons.most_common(1)[0][0] if reasons else "none near"


def missed_causes(truth, segments, candidates, rejected, into, by_rejection):
    for line in truth["lines"]:
        samples = line["samples"]
        for a, b in zip(samples, samples[1:]):
            half = (a[2] + b[2]) / 2
            if 2 * half < 2:
                continue
            du, dv = b[0] - a[0], b[1] - a[1]
            length = math.hypot(du, dv)
            mu, mv = (a[0] + b[0]) / 2, (a[1] + b[1]) / 2
            if any(distance_to_segment(mu, mv, *s) <= half + 3 and angle_between(du, dv, s[2] - s[0], s[3] - s[1]) <= 15
                   for s in segments):
                continue
            on_it = any(math.hypot(cu - mu, cv - mv) < 12 + half and
                        distance_to_segment(cu, cv, a[0] - 5 * du, a[1] - 5 * dv, b[0] + 5 * du, b[1] + 5 * dv) < half + 3
                        for cu, cv in candidates)
            into[(width_class(2 * half), "candidates on it, no segment" if on_it else "no candidate")] += length
            if not on_it:
                by_rejection[(width_class(2 * half), nearest_rejection(mu, mv, half, rejected))] += length


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scenes", help="a folder of NAME.png with NAME.truth.json beside each")
    parser.add_argument("--config", help="a YAML file of robust-mode parameters, as the command's --config")
    args = parser.parse_args()
    params = fieldline.RobustDetector(args.config).params
    params["stripes"]["record_rejected"] = True
    detector = fieldline.RobustDetector(params)
    false_length, missed_length, missed_by_rejection = collections.Counter(), collections.Counter(), collections.Counter()
    false_by_scene = collections.Counter()
    missed_by_scene = collections.defaultdict(collections.Counter)  # (width, cause or reason) -> scene -> px
    detected = truth_length = 0.0
    for image in sorted(glob.glob(os.path.join(args.scenes, "*.png"))):
        with open(os.path.splitext(image)[0] + ".truth.json") as f:
            truth = json.load(f)
        result = detector.detect(fieldline.read_image(image))
        segments = [tuple(map(float, s)) for s in result.segments]
        candidates = [tuple(map(float, c)) for c in result.candidates]
        rejected = [(float(x), float(y), fieldline.REJECT_REASONS[int(reason)])
                    for (x, y), reason in zip(result.rejected_points, result.rejected_reasons)]
        detected += sum(math.hypot(s[2] - s[0], s[3] - s[1]) for s in segments)
        truth_length += sum(math.hypot(b[0] - a[0], b[1] - a[1]) for line in truth["lines"]
                            for a, b in zip(line["samples"], line["samples"][1:]) if a[2] + b[2] >= 2)
        before = sum(false_length.values())
        false_causes(segments, TruthIndex(truth), false_length)
        false_by_scene[os.path.basename(image)] += sum(false_length.values()) - before
        scene = os.path.basename(image)
        missed_here, rejection_here = collections.Counter(), collections.Counter()
        missed_causes(truth, segments, candidates, rejected, missed_here, rejection_here)
        missed_length.update(missed_here)
        missed_by_rejection.update(rejection_here)
        for key, length in list(missed_here.items()) + list(rejection_here.items()):
            missed_by_scene[key][scene] += length
    print(f"detected {detected:.0f} px; false length by cause (px, share of the detected length):")
    for cause, length in false_length.most_common():
        print(f"  {cause}: {length:.0f} ({length / max(detected, 1):.1%})")
    print("  most in: " + ", ".join(f"{scene} {length:.0f}" for scene, length in false_by_scene.most_common(8)))
    print(f"truth {truth_length:.0f} px (pieces at least 2 px wide); missed length by width and cause:")
    for (width, cause), length in sorted(missed_length.items()):
        print(f"  {width}, {cause}: {length:.0f} ({length / max(truth_length, 1):.1%})")
    print("missed length with no candidate, by the nearest rejected stripes' reason:")
    for (width, reason), length in sorted(missed_by_rejection.items()):
        print(f"  {width}, {reason}: {length:.0f} ({length / max(truth_length, 1):.1%})")
    print("the largest missed classes (at least 1 % of the truth), most in:")
    for key in sorted(missed_by_scene):
        total = sum(missed_by_scene[key].values())
        if total >= 0.01 * truth_length:
            scenes = ", ".join(f"{scene} {length:.0f}" for scene, length in missed_by_scene[key].most_common(8))
            print(f"  {key[0]}, {key[1]}: {scenes}")


if __name__ == "__main__":
    main()
