"""Speed of the Python binding against the same work in Rust and in SciPy.

At the Seyfarth et al. (2002) setting (80 kg, l0 1 m, k 20 kN/m, alpha0 68 deg, start apex
1 m at 5 m/s), measures

1. ``hopsim.apex_map`` on 10,000 apex heights evenly spaced inside ``(cos(alpha), e)``;
2. ``hopsim.stability`` on a 201 x 201 grid (k 5-50 kN/m x alpha0 50-80 deg, 24 steps);
3. the same two computations by the library alone (``python/benchmarks/rust``, run with
   ``cargo run --release -p hopsim-timing``), for the binding's overhead;
4. the same 10,000 apex maps with SciPy's ``solve_ivp(method="DOP853", rtol=1e-12,
   atol=1e-12)`` on the Cartesian stance equations with a lift-off event, and how far its
   apex heights are from hopsim's.

Each time is the best of ``--repeat`` rounds, as wall-clock time and as process CPU time (all
threads; less sensitive to other work on the machine). A round runs the Rust timing, then the
same two calls from Python, so that both sides see the same load; both use every core. Needs
``numpy`` and ``scipy`` (``pip install ./python scipy``) and a Rust toolchain. Run from
anywhere:

    python python/benchmarks/bench.py            # about a minute or two, most of it SciPy
    python python/benchmarks/bench.py --scipy-points 1000   # SciPy on a subset (scaled)
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pathlib
import subprocess
import sys
import time

import numpy as np

import hopsim

ROOT = pathlib.Path(__file__).resolve().parents[2]


def best(repeat, f):
    """The best of ``repeat`` wall-clock times of ``f()`` and the best of their process CPU
    times (all threads), in s, and the last result."""
    wall, cpu, out = [], [], None
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        out = f()
        wall.append(time.perf_counter() - t)
        cpu.append(time.process_time() - c)
    return (min(wall), min(cpu)), out


def seyfarth():
    d = hopsim.dimensionless(mass_kg=80.0, leg_length_m=1.0, k_n_per_m=20e3, speed_m_s=5.0)
    alpha = math.radians(90.0 - 68.0)
    energy = 1.0 + 0.5 * d["speed"] ** 2
    return d["K"], alpha, energy, d["speed"]


def rust_timing_command():
    """Builds the Rust timing and returns the command that runs it."""
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "hopsim-timing"],
                   cwd=ROOT, check=True)
    out = subprocess.run(["cargo", "metadata", "--format-version", "1", "--no-deps"],
                         cwd=ROOT, check=True, capture_output=True, text=True)
    target = json.loads(out.stdout)["target_directory"]
    return [os.path.join(target, "release", "hopsim-timing")]


def rust_timing(command, points, grid):
    """One run of the Rust timing: its wall-clock and CPU times."""
    out = subprocess.run(command + [str(points), str(grid), "1"], check=True,
                         capture_output=True, text=True)
    return json.loads(out.stdout)


def scipy_apex_map(ys, K, alpha, energy):
    """P_e(y) by solve_ivp(DOP853) on the Cartesian stance (6); NaN where a step fails."""
    from scipy.integrate import solve_ivp  # imported before the timing starts

    def rhs(t, s):
        x, y, vx, vy = s
        f = K * (1.0 / math.sqrt(x * x + y * y) - 1.0)
        return [vx, vy, f * x, f * y - 1.0]

    def lift_off(t, s):
        return s[0] * s[0] + s[1] * s[1] - 1.0

    lift_off.terminal = True
    lift_off.direction = 1.0

    def ground(t, s):
        return s[1]

    ground.terminal = True
    ground.direction = -1.0

    out = np.full(len(ys), np.nan)
    for i, y in enumerate(ys):
        if y <= math.cos(alpha) or y >= energy:
            continue
        vx0 = math.sqrt(2.0 * (energy - y))
        vy0 = math.sqrt(2.0 * (y - math.cos(alpha)))
        s0 = [-math.sin(alpha), math.cos(alpha), vx0, -vy0]
        r = solve_ivp(rhs, (0.0, 10.0), s0, method="DOP853", rtol=1e-12, atol=1e-12,
                      events=(lift_off, ground))
        if len(r.t_events[0]) == 0:
            continue
        _, yl, vxl, vyl = r.y_events[0][0]
        if vxl > 0.0 and vyl > 0.0:
            out[i] = yl + 0.5 * vyl * vyl
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--points", type=int, default=10_000)
    p.add_argument("--grid", type=int, default=201)
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--scipy-points", type=int, default=None,
                   help="apex maps done by SciPy (default: all); the time is scaled to --points")
    a = p.parse_args()

    K, alpha, energy, speed = seyfarth()
    lo, hi = math.cos(alpha), energy
    ys = np.linspace(lo, hi, a.points + 2)[1:-1]
    hopsim.apex_map(ys[:100], K=K, alpha=alpha, energy=energy)  # start the thread pool

    kg = hopsim.dimensionless(mass_kg=80.0, leg_length_m=1.0,
                              k_n_per_m=np.linspace(5e3, 50e3, a.grid))["K"]
    alphas = np.radians(90.0 - np.linspace(50.0, 80.0, a.grid))
    command = rust_timing_command()
    rust, py_map, py_chart = [], [], []
    for _ in range(a.repeat):
        rust.append(rust_timing(command, a.points, a.grid))
        t, p_e = best(1, lambda: hopsim.apex_map(ys, K=K, alpha=alpha, energy=energy))
        py_map.append(t)
        t, chart = best(1, lambda: hopsim.stability(
            K=kg, alpha=alphas, start_height=1.0, start_speed=speed, steps=24))
        py_chart.append(t)
    low = lambda ts: tuple(min(t[i] for t in ts) for i in range(2))
    t_map, t_chart = low(py_map), low(py_chart)
    r_map = tuple(min(r[k] for r in rust) for k in ("apex_map_s", "apex_map_cpu_s"))
    r_chart = tuple(min(r[k] for r in rust) for k in ("stability_s", "stability_cpu_s"))

    n_sp = a.scipy_points or a.points
    idx = np.linspace(0, a.points - 1, n_sp).round().astype(int)
    import scipy.integrate  # noqa: F401  (the import is not timed)

    t0, c0 = time.perf_counter(), time.process_time()
    p_sp = scipy_apex_map(ys[idx], K, alpha, energy)
    scale = a.points / n_sp
    t_sp = ((time.perf_counter() - t0) * scale, (time.process_time() - c0) * scale)
    both = ~np.isnan(p_sp) & ~np.isnan(p_e[idx])
    agree = np.isnan(p_sp) == np.isnan(p_e[idx])

    threads = os.environ.get("RAYON_NUM_THREADS", str(os.cpu_count()))
    rows = [
        (f"apex_map, {a.points} points", t_map, r_map),
        (f"stability, {a.grid} x {a.grid} (24 steps)", t_chart, r_chart),
    ]
    print(f"hopsim {hopsim.__version__}, {threads} threads, best of {a.repeat}; "
          f"load average {os.getloadavg()[0]:.2f}")
    print(f"{'what':<34} {'time':<5} {'Python (s)':>11} {'Rust (s)':>10} {'Python / Rust':>14}")
    for name, tp, tr in rows:
        for i, kind in enumerate(("wall", "cpu")):
            print(f"{name if i == 0 else '':<34} {kind:<5} {tp[i]:>11.4f} {tr[i]:>10.4f} "
                  f"{tp[i] / tr[i]:>14.3f}")
    print(f"scipy solve_ivp DOP853 rtol 1e-12, {a.points} apex maps"
          f"{'' if n_sp == a.points else f' (scaled from {n_sp})'}: {t_sp[0]:.2f} s wall, "
          f"{t_sp[1]:.2f} s cpu; {t_sp[0] / t_map[0]:.0f} x hopsim.apex_map's wall time, "
          f"{t_sp[1] / t_map[1]:.0f} x its cpu time")
    print(f"  scipy vs hopsim P_e: same defined points {agree.mean() * 100:.2f} %, "
          f"largest |difference| {np.max(np.abs(p_sp[both] - p_e[idx][both])):.2e} "
          f"over {both.sum()} points")
    print(f"  stable cells of the chart: {int(chart['stable_mask'].sum())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
