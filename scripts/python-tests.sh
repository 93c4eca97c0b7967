#!/usr/bin/env bash
# The Python package's tests: installs python/ (the binding, built by maturin in an isolated
# build that fetches maturin itself) with pytest and numpy into a fresh virtual environment,
# then runs python/tests. The tests compare with the `hopsim` command line, which they build
# with `cargo build --release` (or take from HOPSIM_BIN). Arguments go to pytest.
# PYTHON chooses the interpreter (default python3, 3.9 or newer).
set -euo pipefail
cd "$(dirname "$0")/.."
python=${PYTHON:-python3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$python" --version
"$python" -m venv "$tmp/venv"
# matplotlib: for the README example that the tests run; pyarrow: to read the Parquet output.
"$tmp/venv/bin/python" -m pip install --quiet --disable-pip-version-check ./python pytest numpy matplotlib pyarrow
"$tmp/venv/bin/python" -c 'import hopsim; print("hopsim", hopsim.__version__, "from", hopsim.__file__)'
# From the repository root, so that the installed package (not python/hopsim) is imported.
"$tmp/venv/bin/pytest" -q -p no:cacheprovider python/tests "$@"
