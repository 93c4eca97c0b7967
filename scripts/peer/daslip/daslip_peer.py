"""Peer transitions of vibly's damper-actuator SLIP (models/daslip.py), computed with vibly itself.

Run:  VIBLY=path/to/vibly PYTHONPATH=$VIBLY:. python3 daslip_peer.py

Writes
  daslip_peer.csv          task 2: transitions, tolerance in {vibly, tight}
  daslip_peer_rounded.csv  extra: same state-actions, tight, but p fitted from the 6-digit
                           rounded bird-0 values (m, l0, aoa, apex height, speed) the Rust side uses
  daslip_force_table.csv   vibly's nominal open-loop force samples (t since apex, N) per tolerance
  daslip_peer_report.json  task 1 fit, force-replay offsets, tolerance check, task 3 returns
"""

import json
import os

import numpy as np

import models.daslip as model
import peer_setup as ps

HERE = os.getcwd()  # outputs go to the current folder
DAMPINGS = [0.01, 0.1]
NOMINAL = (0.19611, 2.662274, 0.596013)
RETURN_DAMPINGS = [0.001, 0.01, 0.1, 0.19]


def state_actions():
    """Nominal first, then 29 seeded-uniform draws (rounded to 3/3/4 decimals so they can be typed)."""
    rng = np.random.default_rng(20240607)
    sas = [NOMINAL]
    for _ in range(29):
        y = round(float(rng.uniform(0.12, 0.40)), 3)
        v = round(float(rng.uniform(1.0, 5.0)), 3)
        a = round(float(rng.uniform(0.35, 0.85)), 4)
        sas.append((y, v, a))
    return sas


def transition(p_fit, x0, damping, sa):
    p = p_fit.copy()
    p["constant_normalized_damping"] = damping
    p["x0"] = x0.copy()
    x, p_sa = model.sa2xp_y_xdot_timedaoa(np.array(sa, dtype=float), p)
    x_next, failed = model.poincare_map(x, p_sa)
    return x_next, bool(failed), np.asarray(p_sa.get("activation_delay", np.nan)).item()  # vibly stores a shape-(1,) array


def run_rows(p_fit, x0, label):
    rows = []
    for damping in DAMPINGS:
        for sa in state_actions():
            x_next, failed, _ = transition(p_fit, x0, damping, sa)
            rows.append((damping, sa[0], sa[1], sa[2], float(x_next[1]), float(x_next[2]),
                         failed, label))
    return rows


def write_csv(path, rows):
    with open(path, "w") as f:
        f.write("damping_s,height_m,speed_m_s,aoa_rad,next_height_m,next_speed_m_s,failed,tolerance\n")
        for r in rows:
            f.write(",".join([repr(float(v)) for v in r[:6]] + [str(int(r[6])), r[7]]) + "\n")


def fit_report(bird, p, x0):
    rep = {k: repr(bird[k]) for k in ["mass", "virtual_leg_length", "angle_of_attack", "height", "velocity"]}
    rep["stiffness_N_per_m"] = repr(float(p["stiffness"]))
    rep["K_dimensionless"] = repr(float(p["stiffness"] * bird["virtual_leg_length"] / (bird["mass"] * p["gravity"])))
    rep["force"] = {k: (repr(float(v)) if not isinstance(v, (bool, np.bool_)) else bool(v))
                    for k, v in ps.nominal_force_diagnostics(p, x0).items()}
    return rep


def nominal_returns(p, x0):
    out = {}
    for damping in RETURN_DAMPINGS:
        res = {}
        for name, sa in [("rounded_nominal", NOMINAL),
                         ("pickle_nominal", (x0[1], x0[2], p["angle_of_attack"]))]:
            x_next, failed, delay = transition(p, x0, damping, sa)
            res[name] = dict(start=[repr(float(s)) for s in sa],
                             next_height=repr(float(x_next[1])), next_speed=repr(float(x_next[2])),
                             d_height_m=repr(float(x_next[1] - sa[0])),
                             d_speed_m_s=repr(float(x_next[2] - sa[1])),
                             failed=failed, activation_delay=repr(float(delay)))
        out[repr(damping)] = res
    return out


def main():
    report = {}
    rows = []
    forces = []
    for mode in ["vibly", "tight"]:
        bird, p, x0 = ps.fitted(mode)
        err, nfev = ps.check_tolerance_in_effect()
        report[mode] = dict(solve_ivp=repr(ps.model.integrate.solve_ivp),
                            check_expdecay_err=repr(float(err)), check_nfev=int(nfev),
                            fit=fit_report(bird, p, x0),
                            nominal_return=nominal_returns(p, x0))
        rows += run_rows(p, x0, mode)
        forces.append((mode, p["actuator_force"]))
    write_csv(os.path.join(HERE, "daslip_peer.csv"), rows)
    # vibly's open-loop actuator force table (time since apex, N), as replayed by np.interp
    with open(os.path.join(HERE, "daslip_force_table.csv"), "w") as f:
        f.write("tolerance,t_s,force_N\n")
        for mode, aft in forces:
            for t, F in aft.T:
                f.write("%s,%r,%r\n" % (mode, float(t), float(F)))

    # extra: tight, p fitted from the rounded values quoted by the other side
    ps.set_tolerance("tight")
    bird = dict(ps.load_bird(0), virtual_leg_length=0.215689, angle_of_attack=0.596013,
                height=0.19611, velocity=2.662274)
    p, x0, opts = ps.build_p_x0(bird)
    x0, p = model.create_open_loop_trajectories(x0, p, opts)
    report["tight_rounded_inputs"] = dict(fit=fit_report(bird, p, x0),
                                          nominal_return=nominal_returns(p, x0))
    write_csv(os.path.join(HERE, "daslip_peer_rounded.csv"), run_rows(p, x0, "tight_rounded"))
    ps.set_tolerance("vibly")

    with open(os.path.join(HERE, "daslip_peer_report.json"), "w") as f:
        json.dump(report, f, indent=1)
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
