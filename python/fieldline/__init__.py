"""fieldline: soccer field line detection and self-localization.

    import fieldline
    result = fieldline.detect(image)          # H x W x 3 uint8 RGB (or grey, BGR, YUYV)
    result.segments                           # N x 4 float32: x0, y0, x1, y1

Detectors (``RobustDetector``, ``PaperDetector``) read numpy uint8 arrays in place (no copy) and
release the GIL while they run; keep one detector per thread and per camera stream. Parameters are
a dict mirroring the command's YAML config, or the path of a YAML file; bad values raise ValueError
with the command's message.
"""

import json as _json
import threading as _threading

from ._core import (  # noqa: F401
    REJECT_REASONS,
    Camera,
    GroundTruth,
    Localizer,
    PaperDetector,
    PaperResult,
    PoseTracker,
    RobustDetector,
    RobustResult,
    __version__,
    field_presets,
    ground_observations,
    looks,
    random_scene,
    read_image,
    render,
    score,
    score_against_mask,
    visible_line_points,
)
from . import _core

__all__ = [
    "REJECT_REASONS", "Camera", "GroundTruth", "Localizer", "PaperDetector", "PaperResult", "PoseTracker",
    "RobustDetector", "RobustResult", "detect", "field_presets", "ground_observations", "looks",
    "random_scene", "read_image", "render", "score", "score_against_mask", "visible_line_points",
]

_MODES = {"robust": RobustDetector, "paper": PaperDetector}
# fieldline.detect's detectors, per thread (a detector is not shareable between threads) and per
# (mode, params), so that repeated calls reuse their buffers like a RobustDetector kept by the caller.
_cache = _threading.local()
_CACHE_SIZE = 8


def _params_key(params):
    if params is None:
        return None
    if isinstance(params, dict):
        return "dict:" + _json.dumps(params, sort_keys=True)
    return "file:" + str(params)


def detect(image, params=None, mode=None, format=None):
    """Detects field lines in one image with a cached detector; returns a RobustResult or PaperResult.

    image: uint8 numpy array: H x W grey, H x W x 3 RGB (format="bgr" for OpenCV's order),
    H x W x 4 RGBA (format="bgra"), or H x W x 2 YUYV (format="uyvy"); read in place (see RobustDetector.detect for the stride rules).
    params: None, a dict or a YAML file path (as RobustDetector). mode: "robust" or "paper"; None
    takes the params' `mode` (robust by default). Detectors are cached per thread and per
    (mode, params); a YAML file is read once, on first use (pass a dict to change it per call).
    """
    detectors = getattr(_cache, "detectors", None)
    if detectors is None:
        detectors = _cache.detectors = {}
    key = (mode, _params_key(params))
    detector = detectors.get(key)
    if detector is None:
        chosen = mode if mode is not None else _core.params_mode(params) if params is not None else "robust"
        if chosen not in _MODES:
            raise ValueError("mode must be 'robust' or 'paper', got %r" % (chosen,))
        detector = _MODES[chosen](params)
        if len(detectors) >= _CACHE_SIZE:
            detectors.pop(next(iter(detectors)))
        detectors[key] = detector
    return detector.detect(image, format)
