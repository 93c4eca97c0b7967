#!/usr/bin/env python3
"""The stable landing angles over speed of the linear and the segmented leg (Rummel & Seyfarth
2008), side by side: two `hopsim sweep` runs of scenarios/segmented_leg.toml (speed 1-8 m/s
from a 1 m apex, landing angle 40-85 deg from the horizontal, criterion fixed-points), the
linear leg of the same secant stiffness by `--set leg.law=linear`, drawn with matplotlib.

Run from the repository root after `cargo build --release`:
    python3 scripts/figures/segmented_leg.py [--out docs/figures/segmented_leg]
"""
import argparse
import csv
import pathlib
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

SPEEDS = "1:8:57"
ANGLES = "30:88:233"


def sweep(hopsim, scenario, out, sets):
    """The cells of one sweep: {(speed, angle): stable}."""
    cmd = [hopsim, "sweep", scenario, "--axis", f"start.apex_speed_m_s={SPEEDS}",
           "--axis", f"leg.alpha0_deg={ANGLES}", "--criterion", "fixed-points",
           "--out", out, "--quiet"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    name = "segmented_leg"
    rows = csv.DictReader(open(pathlib.Path(out) / name / "sweep_numerical.csv"))
    return {(float(r["start.apex_speed_m_s"]), float(r["leg.alpha0_deg"])): r["stable"] == "true"
            for r in rows}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--hopsim", default="target/release/hopsim")
    p.add_argument("--scenario", default="scenarios/segmented_leg.toml")
    p.add_argument("--out", default="docs/figures/segmented_leg")
    args = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        seg = sweep(args.hopsim, args.scenario, tmp + "/seg", [])
        lin = sweep(args.hopsim, args.scenario, tmp + "/lin", ["leg.law=linear"])
    plt.rcParams.update({"font.size": 8, "axes.titlesize": 8, "axes.labelsize": 8})
    fig, axes = plt.subplots(1, 2, figsize=(170 / 25.4, 70 / 25.4), sharey=True,
                             constrained_layout=True)
    for ax, cells, title in [(axes[0], lin, "linear leg"),
                             (axes[1], seg, "segmented leg (knee at rest 170 deg)")]:
        bands = {}
        for (v, angle), stable in cells.items():
            if stable:
                bands.setdefault(v, []).append(angle)
        vs = sorted(bands)
        lo = [min(bands[v]) for v in vs]
        hi = [max(bands[v]) for v in vs]
        ax.fill_between(vs, lo, hi, color="#1f5fa8", alpha=0.35, lw=0, step=None,
                        label="stable landing angles")
        ax.plot(vs, lo, color="#1f5fa8", lw=0.8)
        ax.plot(vs, hi, color="#1f5fa8", lw=0.8)
        ax.set_title(title)
        ax.set_xlabel("speed at the 1 m apex (m/s)")
        ax.set_xlim(0.8, 8.2)
        ax.set_ylim(30, 88)
        ax.grid(True, lw=0.3, alpha=0.5)
        ax.axvline(5.0, color="0.4", lw=0.6, ls="--")
        band = sorted(bands.get(5.0, []))
        if band:
            ax.annotate(f"5 m/s: {band[0]:g}-{band[-1]:g} deg", (5.0, band[-1]),
                        xytext=(5.4, 80), fontsize=7,
                        arrowprops={"arrowstyle": "-", "lw": 0.5, "color": "0.3"})
    axes[0].set_ylabel("landing angle from the horizontal (deg)")
    fig.suptitle("Self-stable running (a stable fixed point of the apex map), 80 kg, l0 = 1 m, "
                 "secant stiffness 20 kN/m at 10 % compression", fontsize=8)
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out.with_suffix(".png"), dpi=200)
    fig.savefig(out.with_suffix(".svg"))
    print(f"wrote {out}.png and {out}.svg")


if __name__ == "__main__":
    sys.exit(main())
