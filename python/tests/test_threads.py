"""The GIL is released during detection: other Python threads run while a frame is detected."""

import functools
import threading
import time

import numpy as np

import fieldline


# A large frame scanned densely: one detection takes long enough (tens of milliseconds) to see
# whether Python runs meanwhile.
DENSE = {"scan": {"column_spacing": 1, "row_spacing": 1}}


@functools.lru_cache(maxsize=None)
def big_frame():
    image, _ = fieldline.render((-3.0, 1.0, 0.3), look="noisy", seed=3, supersampling=1)
    frame = np.ascontiguousarray(np.tile(image, (6, 6, 1)))  # 3840 x 2880
    frame.setflags(write=False)
    return frame


def test_python_runs_while_a_frame_is_detected():
    frame = big_frame()
    detector = fieldline.RobustDetector(DENSE)
    detector.detect(frame)  # warm up: buffers sized
    start = time.perf_counter()
    detector.detect(frame)
    duration = time.perf_counter() - start
    assert duration > 0.02, "the frame is too small to tell"

    go, done = threading.Event(), threading.Event()
    interval = []

    def worker():
        go.wait()
        start = time.perf_counter()
        detector.detect(frame)
        interval.extend([start, time.perf_counter()])
        done.set()

    thread = threading.Thread(target=worker)
    thread.start()
    ticks = []
    go.set()
    while not done.is_set():
        ticks.append(time.perf_counter())
    thread.join()
    # The longest stretch of the worker's call in which this thread made no progress: with the GIL
    # held for the whole call it would be about `duration`; released, the loop keeps ticking.
    start, end = interval
    inside = [start] + [t for t in ticks if start < t < end] + [end]
    stall = max(b - a for a, b in zip(inside, inside[1:]))
    assert len(inside) > 100
    assert stall < 0.5 * duration, (stall, duration)


def test_two_threads_two_detectors_give_the_same_result():
    frame, _ = fieldline.render((-2.0, -1.0, 0.5), look="clean", seed=1)
    expected = fieldline.RobustDetector().detect(frame).segments
    results = []

    def worker():
        detector = fieldline.RobustDetector()
        for _ in range(20):
            results.append(detector.detect(frame).segments)

    threads = [threading.Thread(target=worker) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(results) == 40
    for segments in results:
        np.testing.assert_array_equal(segments, expected)


def test_fieldline_detect_caches_a_detector_per_thread():
    frame, _ = fieldline.render((-2.0, -1.0, 0.5), look="clean", seed=1)
    errors = []

    def worker():
        try:
            for _ in range(20):
                fieldline.detect(frame)
        except Exception as error:  # pragma: no cover - the failure being tested for
            errors.append(error)

    threads = [threading.Thread(target=worker) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []


def test_one_detector_in_two_threads_at_once_is_refused():
    frame = big_frame()
    detector = fieldline.RobustDetector(DENSE)
    detector.detect(frame)
    errors = []
    started = threading.Event()

    def worker():
        started.set()
        try:
            for _ in range(3):
                detector.detect(frame)
        except RuntimeError as error:  # whichever thread comes second is refused
            errors.append(str(error))

    thread = threading.Thread(target=worker)
    thread.start()
    started.wait()
    deadline = time.perf_counter() + 5
    while thread.is_alive() and time.perf_counter() < deadline:
        try:
            detector.detect(frame)
        except RuntimeError as error:
            errors.append(str(error))
            break
    thread.join()
    assert errors and "running in another thread" in errors[0]
