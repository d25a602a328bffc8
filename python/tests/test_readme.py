"""The README's Python example runs as written (matplotlib with the Agg backend)."""

import os
import re

import matplotlib

from conftest import SOURCE_DIR

matplotlib.use("Agg")


def readme_python_blocks():
    text = (SOURCE_DIR / "README.md").read_text()
    section = text.split("\n## Python", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", section, re.S)


def test_readme_example_runs(tmp_path):
    blocks = readme_python_blocks()
    assert blocks, "the README's Python section has no python block"
    cwd = os.getcwd()
    os.chdir(SOURCE_DIR)
    try:
        namespace = {}
        for block in blocks:
            exec(compile(block, "README.md", "exec"), namespace)
    finally:
        os.chdir(cwd)
    assert len(namespace["result"].segments) > 0
    namespace["fig"].savefig(tmp_path / "example.png")
    assert (tmp_path / "example.png").stat().st_size > 10000
