"""The example of the README's "Python" section runs (with matplotlib's non-interactive
backend) and computes what the section says of it."""

import re

import pytest
from conftest import ROOT


def python_section() -> str:
    text = (ROOT / "README.md").read_text()
    start = text.index("\n## Python\n")
    end = text.index("\n## ", start + 1)
    return text[start:end]


def test_readme_example_runs(monkeypatch):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    blocks = re.findall(r"```python\n(.*?)```", python_section(), re.S)
    assert len(blocks) == 1
    monkeypatch.chdir(ROOT)
    scope: dict = {}
    exec(compile(blocks[0], "README.md", "exec"), scope)
    chart, web = scope["chart"], scope["web"]
    assert chart["steps"].shape == (201, 201)
    assert 0 < chart["stable_mask"].sum() < chart["stable_mask"].size
    fps = [round(p["apex_height"], 4) for p in scope["hopsim"].fixed_points(**scope["setting"])]
    assert fps == [0.9403, 1.3377]
    # The cobweb from 1.2 descends towards the stable fixed point.
    assert web[0] > web[-1] and abs(web[-1] - 0.9403) < abs(web[0] - 0.9403)
    scope["plt"].close("all")


def test_readme_install_and_test_commands():
    section = python_section()
    assert "pip install ./python\n" in section
    assert ".ci/run" in section
