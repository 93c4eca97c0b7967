"""Shared fixtures: the repository, the `hopsim` command line (built once per session with
`cargo build --release`, or taken from `HOPSIM_BIN`) and CSV reading."""

from __future__ import annotations

import csv
import json
import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"


@pytest.fixture(scope="session")
def hopsim_bin() -> str:
    """Path of the `hopsim` binary of this checkout."""
    given = os.environ.get("HOPSIM_BIN")
    if given:
        return given
    cargo = shutil.which("cargo")
    if cargo:
        subprocess.run(
            [cargo, "build", "--release", "--quiet", "--bin", "hopsim"], cwd=ROOT, check=True
        )
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    path = target / "release" / "hopsim"
    if not path.exists():
        pytest.fail(f"no hopsim binary at {path}: build it with `cargo build --release`")
    return str(path)


class Cli:
    """Runs the command line and returns its completed process."""

    def __init__(self, binary: str):
        self.binary = binary

    def __call__(self, *args, check: bool = True) -> subprocess.CompletedProcess:
        p = subprocess.run(
            [self.binary, *map(str, args)], cwd=ROOT, capture_output=True, text=True
        )
        if check and p.returncode != 0:
            raise AssertionError(f"hopsim {' '.join(map(str, args))} failed:\n{p.stderr}")
        return p

    def json(self, *args):
        return json.loads(self(*args).stdout)

    def error(self, *args) -> str:
        """The message of a failing command (what follows `error: `)."""
        p = self(*args, check=False)
        assert p.returncode == 2, (p.returncode, p.stderr)
        line = p.stderr.strip()
        assert line.startswith("error: "), line
        return line[len("error: "):]


@pytest.fixture(scope="session")
def cli(hopsim_bin) -> Cli:
    return Cli(hopsim_bin)


def read_csv(path) -> dict:
    """The columns of a CSV file as lists of strings."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: [r[k] for r in rows] for k in (rows[0].keys() if rows else [])}


def floats(column) -> np.ndarray:
    """A CSV column as floats (empty fields are NaN): hopsim writes the shortest text that
    reads back to the same double, so these are the computed values exactly."""
    return np.array([float(v) if v != "" else np.nan for v in column])


def same(a, b) -> bool:
    """Equal arrays, NaN where NaN."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))
