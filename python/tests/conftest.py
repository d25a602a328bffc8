"""Shared fixtures: the repository's data and the command built beside the module (ctest sets
FIELDLINE_EXE and FIELDLINE_SOURCE_DIR; run by hand, the defaults are build/fieldline and the checkout)."""

import functools
import json
import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("FIELDLINE_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SAMPLE = SOURCE_DIR / "data" / "samples" / "torso21_1.png"


def fieldline_exe():
    return os.environ.get("FIELDLINE_EXE", str(SOURCE_DIR / "build" / "fieldline"))


def run_cli(*args, check=True):
    """Runs the command; returns (exit code, stdout, stderr)."""
    process = subprocess.run([fieldline_exe(), *map(str, args)], capture_output=True, text=True, timeout=120)
    if check and process.returncode != 0:
        raise AssertionError("fieldline %s failed: %s" % (" ".join(map(str, args)), process.stderr))
    return process.returncode, process.stdout, process.stderr


def cli_json(*args):
    return json.loads(run_cli("detect", *args, "--json", "-")[1].splitlines()[0])


@pytest.fixture(scope="session")
def sample():
    import fieldline
    return fieldline.read_image(str(SAMPLE))


@functools.lru_cache(maxsize=None)
def suite_scene(look, seed):
    """fieldline.random_scene(look, seed), rendered once per session (rendering is the tests' main cost)."""
    import fieldline
    image, truth = fieldline.random_scene(look, seed)
    image.setflags(write=False)
    return image, truth
