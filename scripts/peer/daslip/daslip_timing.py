"""Time vibly's daslip poincare_map with vibly's own integration settings (no tolerance change),
D = 0.1, on 300 state-actions drawn with a fixed seed from the damping-study grid.
One process, one thread.

Run:  VIBLY=path/to/vibly PYTHONPATH=$VIBLY:. python3 daslip_timing.py
"""

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[_v] = "1"

import json  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

import models.daslip as model  # noqa: E402
import peer_setup as ps  # noqa: E402

N = 300
SEED = 12345
DAMPING = 0.1


def main():
    bird, p_fit, x0 = ps.fitted("vibly")  # untimed set-up, vibly's settings
    assert ps.model.integrate.solve_ivp is ps._ORIGINAL_SOLVE_IVP
    p = p_fit.copy()
    p["constant_normalized_damping"] = DAMPING
    p["x0"] = x0.copy()

    heights = np.linspace(0.05, 0.5, 91)
    speeds = np.linspace(0, 10.0, 101)
    aoas = np.linspace(0 / 180 * np.pi, 90 / 180 * np.pi, 91)
    rng = np.random.default_rng(SEED)
    idx = rng.integers(0, [91, 101, 91], size=(N, 3))
    sas = np.column_stack([heights[idx[:, 0]], speeds[idx[:, 1]], aoas[idx[:, 2]]])

    # warm-up (first-call overheads), not timed
    x, q = model.sa2xp_y_xdot_timedaoa(np.array([0.19611, 2.662274, 0.596013]), p)
    model.poincare_map(x, q)

    t_map = np.empty(N)
    t_total = np.empty(N)
    failed = np.empty(N, dtype=bool)
    infeasible = np.empty(N, dtype=bool)
    for i, sa in enumerate(sas):
        t0 = time.perf_counter()
        x, q = model.sa2xp_y_xdot_timedaoa(sa, p)
        t1 = time.perf_counter()
        _, f = model.poincare_map(x, q)
        t2 = time.perf_counter()
        t_map[i] = t2 - t1
        t_total[i] = t2 - t0
        failed[i] = bool(f)
        infeasible[i] = not model.feasible(x, q)

    grid = 91 * 101 * 91
    mean = float(t_map.mean())
    res = dict(
        n=N, seed=SEED, damping=DAMPING,
        mean_s=mean, median_s=float(np.median(t_map)), max_s=float(t_map.max()),
        mean_s_feasible_only=float(t_map[~infeasible].mean()),
        mean_s_incl_sa2xp=float(t_total.mean()),
        fraction_failed=float(failed.mean()),
        fraction_infeasible_start=float(infeasible.mean()),
        grid_transitions=grid,
        extrapolated_hours_1core=mean * grid / 3600,
        extrapolated_hours_2cores=mean * grid / 3600 / 2,
    )
    print(json.dumps(res, indent=1))
    with open("daslip_timing.json", "w") as f:
        json.dump(res, f, indent=1)


if __name__ == "__main__":
    main()
