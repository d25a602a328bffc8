"""Parameters from a dict or a YAML file, validated by the command's loader with its messages."""

import numpy as np
import pytest

import fieldline
from conftest import SAMPLE, run_cli


def test_dict_params_are_applied():
    detector = fieldline.RobustDetector({"stripes": {"noise_factor": 3.5}, "grouping": {"min_support": 6}})
    assert detector.params["stripes"]["noise_factor"] == 3.5
    assert detector.params["grouping"]["min_support"] == 6
    assert fieldline.RobustDetector().params["stripes"]["noise_factor"] == 2.5


def test_dict_params_change_the_result_as_the_command_does(sample, tmp_path):
    config = tmp_path / "strict.yaml"
    config.write_text("grouping: {min_support: 12}\n")
    import json
    expected = json.loads(run_cli("detect", SAMPLE, "--config", config, "--json", "-")[1])
    result = fieldline.detect(sample, params={"grouping": {"min_support": 12}})
    assert len(result.segments) == len(expected["segments"]) < len(fieldline.detect(sample).segments)
    assert result.supports.min() >= 12


def cli_message(tmp_path, yaml_text):
    config = tmp_path / "bad.yaml"
    config.write_text(yaml_text)
    code, _, err = run_cli("detect", SAMPLE, "--config", config, check=False)
    assert code != 0
    prefix = "fieldline: %s: " % config
    line = err.strip().splitlines()[0]
    assert line.startswith(prefix), line
    return config, line[len(prefix):]


@pytest.mark.parametrize("params, yaml_text", [
    ({"stripes": {"noise_factor": -1}}, "stripes: {noise_factor: -1}\n"),
    ({"grouping": {"min_suport": 4}}, "grouping: {min_suport: 4}\n"),
    ({"stripes": {"trigger_min": "ten"}}, "stripes: {trigger_min: ten}\n"),
    ({"mode": "fast"}, "mode: fast\n"),
])
def test_invalid_params_raise_the_commands_message(tmp_path, params, yaml_text):
    config, message = cli_message(tmp_path, yaml_text)
    with pytest.raises(ValueError) as dict_error:
        fieldline.RobustDetector(params)
    assert str(dict_error.value) == "params: " + message
    assert "\n" not in str(dict_error.value)
    # A YAML file gives the command's message exactly, source included.
    with pytest.raises(ValueError) as file_error:
        fieldline.RobustDetector(str(config))
    assert str(file_error.value) == "%s: %s" % (config, message)
    with pytest.raises(ValueError):
        fieldline.detect(np.zeros((8, 8), np.uint8), params=params)


def test_yaml_file_and_pathlike(tmp_path, sample):
    config = tmp_path / "paper.yaml"
    config.write_text("mode: paper\ntransitions: {trigger: 30}\n")
    assert fieldline.PaperDetector(config).params["transitions"]["trigger"] == 30
    result = fieldline.detect(sample, params=str(config))  # the file's mode selects the paper mode
    assert isinstance(result, fieldline.PaperResult)
    with pytest.raises(FileNotFoundError):
        fieldline.RobustDetector(str(tmp_path / "missing.yaml"))
    with pytest.raises(TypeError, match="params must be None, a dict or the path of a YAML file, got int"):
        fieldline.RobustDetector(3)
