"""Detection from numpy arrays: the same segments as the C++ command, formats, strides, no copy."""

import numpy as np
import pytest

import fieldline
from conftest import SAMPLE, cli_json


def test_robust_segments_match_the_command(sample):
    # The command records the rejected candidates (their counts are in its JSON); the library only when asked.
    result = fieldline.detect(sample, params={"stripes": {"record_rejected": True}})
    expected = cli_json(SAMPLE)
    assert result.width == expected["width"] and result.height == expected["height"]
    assert result.trigger == expected["trigger"]
    # The command rounds coordinates and widths to 0.01 px and confidences to 1e-4.
    segments = np.array([s["start"] + s["end"] for s in expected["segments"]], dtype=np.float64).reshape(-1, 4)
    assert len(segments) >= 5
    assert result.segments.dtype == np.float32 and result.segments.shape == segments.shape
    np.testing.assert_allclose(result.segments, segments, atol=5.1e-3)
    np.testing.assert_allclose(result.widths, [s["width"] for s in expected["segments"]], atol=5.1e-3)
    np.testing.assert_array_equal(result.supports, [s["support"] for s in expected["segments"]])
    np.testing.assert_allclose(result.confidences, [s["confidence"] for s in expected["segments"]], atol=6e-5)
    np.testing.assert_allclose(result.field_boundary, np.array(expected["field_boundary"]).reshape(-1, 2), atol=5.1e-3)
    assert len(result.candidates) == expected["candidates"]
    assert result.rejected == expected["rejected"]
    assert sum(result.rejected.values()) == len(result.rejected_points) == len(result.rejected_reasons)
    assert set(result.timing_us) == {"scan", "candidates", "grouping", "features", "total"}
    # Every stage, by name in the order detect() runs them; the groups above are sums of them.
    assert list(result.stage_us) == [
        "read_columns", "field_boundary", "carpet_statistics", "read_rows", "candidates", "width_rule",
        "directions", "grouping", "merging", "clip_to_image", "features"]
    assert all(us >= 0 for us in result.stage_us.values())
    assert result.stage_us["features"] == result.timing_us["features"]
    assert sum(result.stage_us.values()) == pytest.approx(result.timing_us["total"], rel=0.05, abs=5)


def test_paper_segments_match_the_command(sample):
    result = fieldline.detect(sample, mode="paper")
    expected = cli_json(SAMPLE, "--mode", "paper")
    np.testing.assert_array_equal(result.segments, [s["start"] + s["end"] for s in expected["segments"]])
    np.testing.assert_array_equal(result.counts, [s["count"] for s in expected["segments"]])
    np.testing.assert_array_equal(result.points, [[p["x"], p["y"], p["ray"]] for p in expected["points"]])
    assert len(result.transitions) == expected["transitions"]
    assert len(result.ray_endpoints) == 64 and result.origin == (400, 599)


def test_reusable_detector_gives_the_same_result_every_frame(sample):
    detector = fieldline.RobustDetector()
    first = detector.detect(sample)
    second = detector.detect(sample)
    np.testing.assert_array_equal(first.segments, second.segments)
    # Results are fresh arrays, not views on the detector's buffers.
    assert not np.shares_memory(first.segments, second.segments)


def test_format_inference(sample):
    grey = np.ascontiguousarray(sample.mean(axis=2).astype(np.uint8))
    assert fieldline._core._input_view(grey)[4] == "grey"
    assert fieldline._core._input_view(grey[:, :, None])[4] == "grey"
    assert fieldline._core._input_view(sample)[4] == "rgb"
    assert fieldline._core._input_view(sample, "bgr")[4] == "bgr"
    assert fieldline._core._input_view(np.zeros((4, 8, 2), np.uint8))[4] == "yuyv"
    assert fieldline._core._input_view(np.zeros((4, 8, 4), np.uint8))[4] == "rgba"
    assert fieldline._core._input_view(np.zeros((4, 8, 2), np.uint8), "uyvy")[4] == "uyvy"
    # Both have a field boundary: colour from green, grey from its carpet's grey level; grey's
    # goes when the grey boundary is turned off.
    assert len(fieldline.detect(grey).field_boundary) > 0
    assert len(fieldline.detect(sample).field_boundary) > 0
    assert len(fieldline.RobustDetector({"boundary": {"grey": False}}).detect(grey).field_boundary) == 0
    # BGR of the reversed channels is the same image as RGB.
    bgr = np.ascontiguousarray(sample[:, :, ::-1])
    np.testing.assert_array_equal(fieldline.detect(bgr, format="bgr").segments, fieldline.detect(sample).segments)
    assert not np.array_equal(fieldline.detect(bgr).segments, fieldline.detect(sample).segments)


def test_yuyv_input(sample):
    # Full-range BT.601 (JFIF) YUYV of the sample, made in numpy; the detector's colour tests run on it.
    rgb = sample.astype(np.float64)
    y = 0.299 * rgb[..., 0] + 0.587 * rgb[..., 1] + 0.114 * rgb[..., 2]
    u = 128 - 0.168736 * rgb[..., 0] - 0.331264 * rgb[..., 1] + 0.5 * rgb[..., 2]
    v = 128 + 0.5 * rgb[..., 0] - 0.418688 * rgb[..., 1] - 0.081312 * rgb[..., 2]
    yuyv = np.empty(sample.shape[:2] + (2,), np.uint8)
    yuyv[..., 0] = np.clip(np.round(y), 0, 255)
    yuyv[:, 0::2, 1] = np.clip(np.round((u[:, 0::2] + u[:, 1::2]) / 2), 0, 255)
    yuyv[:, 1::2, 1] = np.clip(np.round((v[:, 0::2] + v[:, 1::2]) / 2), 0, 255)
    result = fieldline.detect(yuyv)
    assert len(result.field_boundary) > 0  # read as colour, not grey
    score = len(result.segments)
    assert score >= 5
    with pytest.raises(ValueError, match="paper mode reads grey, rgb or bgr"):
        fieldline.detect(yuyv, mode="paper")


def test_no_copy_the_detector_reads_the_array_in_place(sample):
    address, width, height, stride, _ = fieldline._core._input_view(sample)
    assert address == sample.ctypes.data
    assert (width, height, stride) == (800, 600, 2400)
    # A crop of a wider image: rows padded, read in place with the parent's row stride.
    wide = np.zeros((600, 1000, 3), np.uint8)
    wide[:, 100:900] = sample
    crop = wide[:, 100:900]
    assert not crop.flags.c_contiguous
    address, width, _, stride, _ = fieldline._core._input_view(crop)
    assert address == crop.ctypes.data and stride == 3000 and width == 800
    np.testing.assert_array_equal(fieldline.detect(crop).segments, fieldline.detect(sample).segments)


def test_stride_and_dtype_errors(sample):
    with pytest.raises(ValueError, match=r"image pixels must be packed \(pixel stride 3 bytes, got 6\)"):
        fieldline.detect(sample[:, ::2])
    with pytest.raises(ValueError, match=r"image channels must be packed"):
        fieldline.detect(np.zeros((3, 480, 640), np.uint8).transpose(1, 2, 0))
    with pytest.raises(ValueError, match="row stride must be at least a row"):
        fieldline.detect(sample[::-1])
    with pytest.raises(ValueError, match="image must be a uint8 array, got dtype float32"):
        fieldline.detect(sample.astype(np.float32))
    with pytest.raises(ValueError, match="got 5 channels"):
        fieldline.detect(np.zeros((10, 10, 5), np.uint8))
    with pytest.raises(ValueError, match="format 'rgb' needs an H x W x 3 array, got 1 channels"):
        fieldline.detect(np.zeros((10, 10), np.uint8), format="rgb")
    with pytest.raises(ValueError, match="format must be 'grey', 'rgb', 'bgr', 'rgba', 'bgra', 'yuyv' or 'uyvy', got 'hsv'"):
        fieldline.detect(sample, format="hsv")
    with pytest.raises(ValueError, match="odd width|even"):
        fieldline.detect(np.zeros((10, 9, 2), np.uint8))


def test_small_and_empty_images():
    assert len(fieldline.detect(np.zeros((0, 0, 3), np.uint8)).segments) == 0
    assert fieldline.detect(np.zeros((4, 4), np.uint8)).segments.shape == (0, 4)


def test_camera_gives_the_commands_line_widths(sample):
    from conftest import SOURCE_DIR
    camera_file = SOURCE_DIR / "data" / "cameras" / "msl_front.yaml"
    expected = cli_json(SAMPLE, "--camera", camera_file)
    result = fieldline.RobustDetector(camera=str(camera_file)).detect(sample)
    segments = np.array([s["start"] + s["end"] for s in expected["segments"]], dtype=np.float64).reshape(-1, 4)
    np.testing.assert_allclose(result.segments, segments, atol=5.1e-3)
    camera = fieldline.Camera.load(str(camera_file))
    assert (camera.width, camera.height) == (640, 480)
    np.testing.assert_array_equal(fieldline.RobustDetector(camera=camera).detect(sample).segments, result.segments)
    # The camera changes the expected widths, hence the result (this sample: not the same segments).
    assert not np.array_equal(result.segments, fieldline.detect(sample).segments)


def test_read_only_and_foreign_buffers_are_read_in_place(sample):
    # A read-only array over bytes (a camera driver's buffer): nothing is written, nothing copied.
    frozen = np.frombuffer(sample.tobytes(), np.uint8).reshape(sample.shape)
    assert not frozen.flags.writeable
    assert fieldline._core._input_view(frozen)[0] == frozen.ctypes.data
    np.testing.assert_array_equal(fieldline.detect(frozen).segments, fieldline.detect(sample).segments)


def test_four_channel_input_gives_the_rgb_segments(sample):
    """rgba (the default for 4 channels) and bgra read the same pixels as rgb."""
    rgba = np.concatenate([sample, np.full(sample.shape[:2] + (1,), 255, np.uint8)], axis=2)
    bgra = np.ascontiguousarray(rgba[..., [2, 1, 0, 3]])
    expected = fieldline.detect(sample).segments
    np.testing.assert_array_equal(fieldline.detect(rgba).segments, expected)
    np.testing.assert_array_equal(fieldline.detect(bgra, format="bgra").segments, expected)
