#!/usr/bin/env python3
"""Whether two runs of `fieldline detect ... --json FILE` found the same things, to a tolerance.

    build/fieldline detect DIR/*.png --json before.jsonl --quiet      # one build
    build/fieldline detect DIR/*.png --json after.jsonl --quiet       # the other
    python3 bench/same_detections.py before.jsonl after.jsonl [TOLERANCE]

Compares every result line by line (segments, candidates, boundary, features, rejections), numbers
within TOLERANCE (default 0: equal as printed), ignoring the timings and the parameter echo (a new
parameter changes the echo, not the result). Prints the first difference of each image and how
many images differ; exits 1 if any does.
"""
import json
import sys


def load(path):
    results = []
    with open(path) as lines:
        for line in lines:
            result = json.loads(line)
            result.pop("timing_us", None)
            result.pop("params", None)
            results.append(result)
    return results


def first_difference(a, b, where, tolerance):
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            return f"{where}: keys {sorted(set(a) ^ set(b))}"
        for key in a:
            found = first_difference(a[key], b[key], f"{where}.{key}", tolerance)
            if found:
                return found
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{where}: {len(a)} entries against {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            found = first_difference(x, y, f"{where}[{i}]", tolerance)
            if found:
                return found
        return None
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return None if abs(a - b) <= tolerance else f"{where}: {a!r} against {b!r}"
    return None if a == b else f"{where}: {a!r} against {b!r}"


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    before, after = load(sys.argv[1]), load(sys.argv[2])
    tolerance = float(sys.argv[3]) if len(sys.argv) == 4 else 0.0
    if len(before) != len(after):
        print(f"{len(before)} results against {len(after)}")
        sys.exit(1)
    differ = 0
    for a, b in zip(before, after):
        found = first_difference(a, b, a.get("image", "?"), tolerance)
        if found:
            differ += 1
            print(found)
    print(f"{differ} of {len(before)} images differ")
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
