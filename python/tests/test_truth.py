"""The renderer, its ground truth and the scorer."""

import math

import numpy as np
import pytest

import fieldline
from conftest import suite_scene


def test_render_gives_an_image_and_its_truth():
    image, truth = fieldline.render((-4.0, 1.5, 0.2), look="clean", seed=2)
    assert image.shape == (480, 640, 3) and image.dtype == np.uint8
    assert (truth.width, truth.height) == (640, 480)
    assert truth.pose == pytest.approx((-4.0, 1.5, 0.2))
    assert len(truth.lines) > 0 and all(samples.shape[1] == 3 for _, samples in truth.lines)
    assert truth.visible_line_length() > 300
    grey, _ = fieldline.render((-4.0, 1.5, 0.2), colour=False)
    assert grey.shape == (480, 640)
    # Another camera: its image size.
    small, _ = fieldline.render((0.0, 0.0, 0.0), camera=fieldline.Camera(width=320, height=240, fx=250, fy=250,
                                                                         cx=159.5, cy=119.5))
    assert small.shape == (240, 320, 3)
    with pytest.raises(ValueError, match="look"):
        fieldline.render((0.0, 0.0, 0.0), look="foggy")


def test_render_and_score_robust_mode():
    # Micro-averaged over two suite-like scenes per look. Measured (4 scenes per look): F1 0.992
    # clean, 0.996 noisy, 0.993 sun (0.897 hard, 0.994 dim).
    totals = {}
    for look in ("clean", "noisy", "sun"):
        correct = detected = covered = required = 0.0
        for seed in range(2):
            image, truth = suite_scene(look, seed)
            s = fieldline.score(truth, fieldline.detect(image).segments)
            correct += s["correct_length"]
            detected += s["detected_length"]
            covered += s["covered_length"]
            required += s["truth_length"]
        precision, recall = correct / detected, covered / required
        totals[look] = 2 * precision * recall / (precision + recall)
    assert min(totals.values()) > 0.97, totals


def test_score_is_length_based():
    image, truth = suite_scene("clean", 1)
    segments = fieldline.detect(image).segments
    perfect = fieldline.score(truth, segments)
    assert 0.9 < perfect["precision"] < 1 + 1e-9 and 0.5 < perfect["recall"] < 1 + 1e-9
    assert perfect["segments"] == len(segments)
    # Segments shifted far off every line are wrong: precision drops, recall drops.
    shifted = fieldline.score(truth, segments + np.array([0, 40, 0, 40], np.float32))
    assert shifted["precision"] < perfect["precision"] and shifted["recall"] < perfect["recall"]
    nothing = fieldline.score(truth, np.zeros((0, 4)))
    assert math.isnan(nothing["precision"]) and nothing["f1"] == 0
    with pytest.raises(ValueError, match="N x 4"):
        fieldline.score(truth, np.zeros((3, 3)))


def test_score_against_the_torso21_mask(sample):
    from conftest import SOURCE_DIR
    mask = fieldline.read_image(str(SOURCE_DIR / "data" / "samples" / "torso21_1_mask.png"))
    # The mask's colours to grey with the library's integer BT.601 luma: lines are 127 (as tests/robust/test_torso21.cpp).
    r, g, b = (mask[..., i].astype(np.uint32) for i in range(3))
    grey = ((77 * r + 150 * g + 29 * b + 128) >> 8).astype(np.uint8)
    s = fieldline.score_against_mask(grey, 127, fieldline.detect(sample).segments)
    # The C++ test's figures for this sample: precision 0.96, recall 0.82.
    assert s["precision"] >= 0.93 and s["recall"] >= 0.78, s


def test_read_image_errors(tmp_path):
    with pytest.raises(ValueError, match="missing.png"):
        fieldline.read_image(str(tmp_path / "missing.png"))
