#!/usr/bin/env python3
"""The Python module's overhead: fieldline.detect / RobustDetector.detect against the C++ call
RobustDetector::detect on the same 640x480 RGB frame, interleaved, medians.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [--rounds 40] [--block 25]

The C++ side is fieldline._core._bench_cpp_detect (a benchmark helper): the same C++ detector object,
timed call by call with std::chrono::steady_clock around RobustDetector::detect. The Python side is
timed call by call with time.perf_counter_ns around the Python call, which includes reading the
array, releasing and taking back the GIL and building the result's numpy arrays.
"""

import argparse
import statistics
import time

import numpy as np

import fieldline
from fieldline import _core


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=40, help="interleaved rounds (default 40)")
    parser.add_argument("--block", type=int, default=25, help="calls per side per round (default 25)")
    parser.add_argument("--look", default="noisy", help="the rendered frame's look (default noisy)")
    args = parser.parse_args()

    image, _ = fieldline.render((-3.0, -1.5, 0.35), look=args.look, seed=7)
    assert image.shape == (480, 640, 3)
    detector = fieldline.RobustDetector()
    # Same segments from every path.
    reference = detector.detect(image).segments
    np.testing.assert_array_equal(fieldline.detect(image).segments, reference)

    cpp, method, convenience = [], [], []
    for _ in range(args.rounds):
        cpp.extend(_core._bench_cpp_detect(detector, image, "rgb", args.block).tolist())
        for _ in range(args.block):
            start = time.perf_counter_ns()
            detector.detect(image)
            method.append(time.perf_counter_ns() - start)
        for _ in range(args.block):
            start = time.perf_counter_ns()
            fieldline.detect(image)
            convenience.append(time.perf_counter_ns() - start)

    base = statistics.median(cpp)
    print("640x480 RGB, look %s, %d segments; %d calls each, interleaved in %d rounds"
          % (args.look, len(reference), len(cpp), args.rounds))
    print("%-34s %12s %12s %8s" % ("path", "median (us)", "p90 (us)", "ratio"))
    for name, times in (("C++ RobustDetector::detect", cpp), ("Python RobustDetector.detect", method),
                        ("Python fieldline.detect", convenience)):
        median = statistics.median(times)
        p90 = statistics.quantiles(times, n=10)[-1]
        print("%-34s %12.1f %12.1f %8.3f" % (name, median / 1e3, p90 / 1e3, median / base))


if __name__ == "__main__":
    main()
