#!/usr/bin/env python3
"""What the centre circle's arc pieces (features.arc_pieces) cost per frame: robust mode with and
without them on the same image, interleaved frame by frame, medians of the detector's own stage
timing. "After grouping" is the total less the scan, candidate and grouping stages (merging,
clipping and the features stage, where the pieces are made).

    PYTHONPATH=build/python /usr/bin/python3 bench/arc_pieces_cost.py IMAGE [--frames 400]

Use a frame with a fitted circle (for example a tuning scene of the randomised suite:
build/fieldline render --randomised bench/randomised_suite.yaml --seed 1019 --size 640x480
--colour --out DIR, then DIR/random_1019.png); without one both sides do the same work.
"""

import argparse
import statistics

import fieldline


def after_grouping(timing):
    return timing["total"] - timing["scan"] - timing["candidates"] - timing["grouping"]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("image")
    parser.add_argument("--frames", type=int, default=400)
    args = parser.parse_args()
    image = fieldline.read_image(args.image)
    detectors = {"arc pieces": fieldline.RobustDetector(),
                 "chords": fieldline.RobustDetector({"features": {"arc_pieces": False}})}
    after, total = {name: [] for name in detectors}, {name: [] for name in detectors}
    for _ in range(args.frames):
        for name, detector in detectors.items():
            timing = detector.detect(image).timing_us
            after[name].append(after_grouping(timing))
            total[name].append(timing["total"])
    for name in detectors:
        print(f"{name}: after grouping {statistics.median(after[name]):.1f} us, "
              f"whole frame {statistics.median(total[name]):.1f} us (medians of {args.frames})")


if __name__ == "__main__":
    main()
