#!/usr/bin/env python3
"""Driver: apex-to-apex maps of vibly's segmented-leg SLIP (models/nslip.py).

Uses a checkout of sheim/vibly at $VIBLY (default ./vibly) whose models/nslip.py calls
solve_ivp with rtol = atol = 1e-12 and method DOP853 instead of its max_step arguments
(the only edit).  The peer code itself is imported, not copied. Writes the rows of
tests/data/nslip_peer.csv.

Convention check (from nslip.reset_leg):
    foot_x = x + sin(aoa) * L0,   foot_y = y - cos(aoa) * L0
so vibly's "angle_of_attack" is already measured from the vertical, foot ahead,
in radians; touchdown when y = L0 cos(aoa).  Conversion: aoa = alpha_deg * pi/180.

State vector: [x, y, vx, vy, foot_x, foot_y, ground_y].
"""
import os
import sys
import types
import json
import numpy as np
import scipy.integrate
from scipy.optimize import brentq

sys.path.insert(0, os.environ.get("VIBLY", "vibly"))
from models import nslip  # noqa: E402

# ---------------------------------------------------------------- parameters
MASS = 80.0
GRAVITY = 9.81
L0 = 1.0
BETA0 = np.deg2rad(170.0)
L1 = L0 / np.sqrt(2.0 * (1.0 - np.cos(BETA0)))
L2 = L1


def knee_angle(L):
    return np.arccos((L1**2 + L2**2 - L**2) / (2.0 * L1 * L2))


def leg_force(L, c):
    b = knee_angle(L)
    return c * (BETA0 - b) * L / (L1 * L2 * np.sin(b))


# c such that F(0.9 l0) = 0.1 * 20000 N/m * l0 = 2000 N
F_TARGET = 0.1 * 20000.0 * L0
BETA_09 = knee_angle(0.9 * L0)
C_KNEE = F_TARGET * L1 * L2 * np.sin(BETA_09) / (0.9 * L0 * (BETA0 - BETA_09))


def make_p(alpha_deg):
    return {
        "mass": MASS,
        "stiffness": C_KNEE,
        "resting_angle": BETA0,
        "gravity": GRAVITY,
        "angle_of_attack": np.deg2rad(alpha_deg),  # vibly: from vertical, rad
        "upper_leg": L1,
        "lower_leg": L2,
    }


# ------------------------------------------------ recording solve_ivp wrapper
# Does not alter any argument the peer passes; only asks scipy to keep the
# dense-output interpolant (dense_output=True) so the stance minimum can be
# located, and records each phase's solution object.
CALLS = []
DENSE = True


def _recording_solve_ivp(*args, **kwargs):
    if DENSE:
        kwargs = dict(kwargs, dense_output=True)
    s = scipy.integrate.solve_ivp(*args, **kwargs)
    CALLS.append(s)
    return s


nslip.integrate = types.SimpleNamespace(solve_ivp=_recording_solve_ivp)


# ------------------------------------------------------------------ one step
def run_case(y0, vx0, alpha_deg, want_min=False):
    p = make_p(alpha_deg)
    x0 = np.array([0.0, y0, vx0, 0.0, 0.0, 0.0, 0.0])
    x0 = nslip.reset_leg(x0, p)
    res = dict(y0=y0, vx0=vx0, alpha_deg=alpha_deg, failed=False, reason="",
               next_y=np.nan, next_vx=np.nan, contact_time=np.nan)
    if not nslip.feasible(x0, p):
        res.update(failed=True, reason="infeasible start (foot underground)")
        return res
    CALLS.clear()
    sol = nslip.step(x0, p)
    xf = sol.y[:, -1]
    peer_fail = bool(nslip.check_failure(xf))  # exactly what p_map reports
    phases = list(CALLS)
    reason = []
    # phase 1: flight to touchdown, events [fall, touchdown]
    f1 = phases[0]
    if f1.t_events[0].size:
        reason.append("fall in flight")
    if f1.t_events[1].size == 0:
        reason.append("no touchdown")
    if len(phases) >= 2:
        st = phases[1]  # stance, events [fall, liftoff, reversal]
        t_td = st.t[0]
        if st.t_events[0].size:
            reason.append("fall in stance (body hit ground)")
        if st.t_events[2].size:
            reason.append("reversal in stance (vx < -1e-5)")
        if st.t_events[1].size:
            res["contact_time"] = st.t_events[1][0] - t_td
        elif not reason:
            reason.append("no lift-off within MAX_TIME")
        if want_min:
            # minimum leg length: root of radial velocity on the dense output
            t_end = st.t[-1]
            tt = np.linspace(t_td, t_end, 4001)
            Y = st.sol(tt)
            Ls = np.hypot(Y[0] - Y[4], Y[1] - Y[5])
            i = int(np.argmin(Ls))

            def rdot(t):
                z = st.sol(t)
                return (z[0] - z[4]) * z[2] + (z[1] - z[5]) * z[3]

            tmin = brentq(rdot, tt[max(i - 1, 0)], tt[min(i + 1, len(tt) - 1)],
                          xtol=1e-15, rtol=4 * np.finfo(float).eps)
            z = st.sol(tmin)
            Lmin = float(np.hypot(z[0] - z[4], z[1] - z[5]))
            # cross-check against the integrator's own step points
            Lsteps = np.hypot(st.y[0] - st.y[4], st.y[1] - st.y[5])
            res.update(L_min=Lmin, t_Lmin_after_td=tmin - t_td,
                       beta_min_deg=float(np.rad2deg(knee_angle(Lmin))),
                       L_min_steppoints=float(Lsteps.min()),
                       peak_force_N=float(leg_force(Lmin, C_KNEE)))
    if len(phases) >= 3:
        f3 = phases[2]  # flight to apex, events [fall, apex]
        if f3.t_events[0].size:
            reason.append("fall after lift-off")
        if f3.t_events[1].size == 0 and not f3.t_events[0].size:
            reason.append("no apex")
    failed = peer_fail or bool(reason)
    if peer_fail and not reason:
        reason.append("peer check_failure on final state")
    res.update(failed=failed, reason="; ".join(reason), peer_fail=peer_fail)
    E0 = MASS * GRAVITY * y0 + 0.5 * MASS * vx0**2
    if not failed:
        res.update(next_y=float(xf[1]), next_vx=float(xf[2]),
                   next_vy=float(xf[3]),
                   energy_rel_err=float((MASS * GRAVITY * xf[1]
                                         + 0.5 * MASS * (xf[2]**2 + xf[3]**2)
                                         - E0) / E0))
    return res


Y0S = [1.00, 1.05]
VX0S = [3.0, 5.0, 7.0]
ALPHAS = [20.0, 24.0, 28.0, 32.0]
CASES = [(y, v, a) for y in Y0S for v in VX0S for a in ALPHAS]


def set_tol(tol):
    nslip.RTOL = tol
    nslip.ATOL = tol


def g12(v):
    return "" if (v is None or not np.isfinite(v)) else "{:.12g}".format(v)


def main():
    print("l1 = l2 = %.15g m, resting length check = %.17g m" %
          (L1, np.sqrt(L1**2 + L2**2 - 2 * L1 * L2 * np.cos(BETA0))))
    print("beta(0.9 l0) = %.12g deg" % np.rad2deg(BETA_09))
    print("c = %.15g N m/rad ; F(0.9) check = %.15g N" %
          (C_KNEE, leg_force(0.9 * L0, C_KNEE)))

    set_tol(1e-12)
    results = [run_case(*c) for c in CASES]
    with open("nslip_peer.csv", "w") as f:
        f.write("y0_m,vx0_m_s,alpha_deg,next_y_m,next_vx_m_s,contact_time_s,failed\n")
        for r in results:
            f.write(",".join([g12(r["y0"]), g12(r["vx0"]), g12(r["alpha_deg"]),
                              g12(r["next_y"]), g12(r["next_vx"]),
                              g12(r["contact_time"]), str(int(r["failed"]))]) + "\n")
    for r in results:
        print("y0=%.2f vx0=%.1f a=%2.0f  ny=%s nvx=%s tc=%s fail=%d %s  dE/E=%s" % (
            r["y0"], r["vx0"], r["alpha_deg"], g12(r["next_y"]), g12(r["next_vx"]),
            g12(r["contact_time"]), r["failed"], r["reason"],
            g12(r.get("energy_rel_err", np.nan))))

    rmin = run_case(1.0, 5.0, 28.0, want_min=True)
    print("case y0=1.0 vx0=5.0 alpha=28:",
          json.dumps({k: rmin[k] for k in ("L_min", "beta_min_deg", "t_Lmin_after_td",
                                           "L_min_steppoints", "peak_force_N")}))

    # accuracy: first 4 cases at 1e-10 vs 1e-12
    def maxdiff(tol, cases):
        set_tol(tol)
        rr = [run_case(*c) for c in cases]
        set_tol(1e-12)
        d = {}
        for key in ("next_y", "next_vx", "contact_time"):
            vals = [abs(a[key] - b[key]) for a, b in zip(rr, results[:len(cases)])
                    if np.isfinite(a[key]) and np.isfinite(b[key])]
            d[key] = max(vals) if vals else np.nan
        fails_same = all(a["failed"] == b["failed"] for a, b in zip(rr, results))
        return d, fails_same

    d4, same4 = maxdiff(1e-10, CASES[:4])
    print("1e-10 vs 1e-12, first 4 cases: max |diff| =", d4, "fail flags same:", same4)
    dall, sameall = maxdiff(1e-10, CASES)
    print("1e-10 vs 1e-12, all 24 cases: max |diff| =", dall, "fail flags same:", sameall)

    # the dense-output wrapper must not change results
    global DENSE
    DENSE = False
    rnd = [run_case(*c) for c in CASES]
    DENSE = True
    ident = all((a["failed"] == b["failed"]) and all(
        (a[k] == b[k]) or (np.isnan(a[k]) and np.isnan(b[k]))
        for k in ("next_y", "next_vx", "contact_time")) for a, b in zip(rnd, results))
    print("results bitwise identical without dense_output:", ident)


if __name__ == "__main__":
    main()
