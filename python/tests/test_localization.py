"""Localization from Python: refinement, global search and the tracker converge on synthetic views."""

import math

import numpy as np
import pytest

import fieldline


def angle_difference(a, b):
    return abs((a - b + math.pi) % (2 * math.pi) - math.pi)


@pytest.fixture(scope="module")
def localizer():
    return fieldline.Localizer("msl")


def test_refine_converges_from_an_offset_start(localizer):
    truth = (-3.2, 1.7, 0.4)
    points = fieldline.visible_line_points(truth, half_fov=math.pi, sigma=0.02, seed=5)
    assert points.shape[1] == 2 and len(points) > 50
    estimate = localizer.refine(points, start=(-3.0, 1.45, 0.3), sigma=0.05)
    assert estimate["updated"]
    x, y, theta = estimate["pose"]
    assert math.hypot(x - truth[0], y - truth[1]) < 0.05
    assert angle_difference(theta, truth[2]) < 0.02
    assert estimate["quality"] > 0.8
    assert np.asarray(estimate["covariance"]).shape == (3, 3)


def test_global_search_finds_the_pose_or_its_mirror(localizer):
    truth = (2.5, -2.0, -1.1)
    points = fieldline.visible_line_points(truth, half_fov=math.pi, seed=2)
    hypotheses = localizer.search(points)
    assert hypotheses
    best = hypotheses[0]["pose"]
    mirror = (-truth[0], -truth[1], truth[2] + math.pi)
    close = [math.hypot(best[0] - p[0], best[1] - p[1]) < 0.1 and angle_difference(best[2], p[2]) < 0.05
             for p in (truth, mirror)]
    assert any(close), best
    own = fieldline.Localizer("msl", side="opponent_half").search(points)
    assert own[0]["pose"][0] == pytest.approx(truth[0], abs=0.1)


def test_tracker_follows_a_rendered_drive():
    camera = fieldline.Camera()
    tracker = fieldline.PoseTracker("msl", side="own_half")
    pose = np.array([-5.0, -1.0, 0.3])
    step = np.array([0.1, 0.0, 0.02])  # robot frame per frame
    update = None
    for frame in range(12):
        image, _ = fieldline.render(tuple(pose), look="clean", seed=frame, supersampling=1)
        points, sigmas = fieldline.ground_observations(fieldline.detect(image).segments, camera)
        update = tracker.add_observations(frame * 0.1, points, sigmas)
        # Move, and report the motion as odometry.
        c, s = math.cos(pose[2]), math.sin(pose[2])
        pose = pose + np.array([c * step[0] - s * step[1], s * step[0] + c * step[1], step[2]])
        tracker.add_odometry(frame * 0.1 + 0.1, *step)
    final = (pose - np.array([c * step[0] - s * step[1], s * step[0] + c * step[1], step[2]]))
    assert update["status"] in ("tracking", "searching")
    x, y, theta = update["pose"]
    assert math.hypot(x - final[0], y - final[1]) < 0.3, (update["pose"], final)
    assert angle_difference(theta, final[2]) < 0.1


def test_observation_errors(localizer):
    with pytest.raises(ValueError, match="N x 2"):
        localizer.refine(np.zeros((5, 3)), start=(0, 0, 0))
    with pytest.raises(ValueError, match="pose must be"):
        localizer.refine(np.zeros((5, 2)), start=(0, 0))
