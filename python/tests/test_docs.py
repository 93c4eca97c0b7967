"""Every public function is documented, and the examples of the docstrings give what they
show (run as doctests from the repository root)."""

import doctest
import os

import numpy as np
import pytest
from conftest import ROOT

import hopsim


@pytest.mark.parametrize("name", hopsim.__all__)
def test_documented(name):
    obj = getattr(hopsim, name)
    if callable(obj):
        assert obj.__doc__ and len(obj.__doc__) > 200, name
        assert "Example" in obj.__doc__, name


@pytest.mark.parametrize("name", [n for n in hopsim.__all__ if callable(getattr(hopsim, n))])
def test_examples(name, monkeypatch):
    monkeypatch.chdir(ROOT)
    tests = doctest.DocTestFinder().find(getattr(hopsim, name), name, globs={"hopsim": hopsim, "np": np})
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    for t in tests:
        runner.run(t)
    result = runner.summarize(verbose=False)
    assert result.attempted > 0 and result.failed == 0, name


def test_module_doc_and_version():
    assert "dimensionless" in hopsim.__doc__ and hopsim.__version__ == "0.1.0"
    assert hopsim.DYNAMICS == ("numerical", "approximate", "geyer", "asymptotic")
    assert hopsim.CRITERIA == (
        "steps", "fixed-points", "both", "basin", "min-speed", "full-state", "step-down"
    )
    assert os.path.exists(os.path.join(os.path.dirname(hopsim.__file__), "py.typed"))
