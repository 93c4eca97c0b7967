#!/usr/bin/env python3
"""Fails if a crate of the workspace depends on a crate of its own floor or above.

The floors, from the bottom up: hopsim-core; hopsim-analysis; hopsim-io; hopsim-plot and
hopsim-paper; the hopsim command line and facade, and what is built on it (the Python
binding, its timing counterpart). A crate may depend only on crates of lower floors; the
compiler then keeps the floors apart. Reads `cargo metadata`; run from anywhere in the
repository: scripts/check-floors.py
"""
import json
import subprocess
import sys

FLOORS = {
    "hopsim-core": 0,
    "hopsim-analysis": 1,
    "hopsim-io": 2,
    "hopsim-plot": 3,
    "hopsim-paper": 3,
    "hopsim": 4,
    "hopsim-python": 5,
    "hopsim-timing": 5,
}

meta = json.loads(
    subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--no-deps"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
)
members = {p["name"]: p for p in meta["packages"]}
errors = []
for name in members:
    if name not in FLOORS:
        errors.append(f"{name}: a workspace crate without a floor (add it to FLOORS)")
for name, package in sorted(members.items()):
    floor = FLOORS.get(name)
    for dep in package["dependencies"]:
        if dep["name"] not in members or dep.get("kind") == "dev":
            continue
        if floor is not None and FLOORS.get(dep["name"], 99) >= floor:
            errors.append(
                f"{name} (floor {floor}) depends on {dep['name']} "
                f"(floor {FLOORS.get(dep['name'])}): a crate may depend only on lower floors"
            )
for e in errors:
    print(f"error: {e}", file=sys.stderr)
if errors:
    sys.exit(1)
print(f"floors: {len(members)} crates, every dependency downward")
