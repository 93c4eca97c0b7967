"""Shared set-up for the daslip peer checks (imports and calls vibly; copies none of its model code).

Run with VIBLY=path/to/a/checkout/of/sheim/vibly and PYTHONPATH=$VIBLY (numpy, scipy, numba).
"""

import functools
import os
import pickle

import numpy as np
import scipy.integrate

import models.daslip as model
import models.slip as slip

VIBLY = os.environ.get("VIBLY", "vibly")
PICKLE = os.path.join(VIBLY, "demos", "damping_study", "guineafowl_fit.pickle")

_ORIGINAL_SOLVE_IVP = scipy.integrate.solve_ivp
TIGHT = dict(rtol=1e-11, atol=1e-12)


def set_tolerance(mode):
    """'vibly': scipy's solve_ivp as vibly calls it (rtol=1e-3, atol=1e-6 defaults, max_step=0.001
    passed by vibly). 'tight': same call, but solve_ivp defaults to rtol=1e-11, atol=1e-12.

    Note: model.integrate and slip.integrate are both the scipy.integrate module object itself,
    so the patch applies to daslip's flight/stance AND slip's stance (the nominal SLIP trajectory
    used for the fit and the open-loop force)."""
    if mode == "vibly":
        model.integrate.solve_ivp = _ORIGINAL_SOLVE_IVP
    elif mode == "tight":
        model.integrate.solve_ivp = functools.partial(_ORIGINAL_SOLVE_IVP, **TIGHT)
    else:
        raise ValueError(mode)
    assert model.integrate is scipy.integrate and slip.integrate is scipy.integrate
    return model.integrate.solve_ivp


def check_tolerance_in_effect():
    """Integrate y' = -y on [0, 1] with the solve_ivp the daslip module will call; return the
    error at t=1 (about 1e-4..1e-6 with defaults, ~1e-12 with the tight patch)."""
    sol = model.integrate.solve_ivp(lambda t, y: -y, t_span=[0, 1], y0=[1.0])
    return abs(sol.y[0, -1] - np.exp(-1.0)), sol.nfev


def load_bird(bird_id=0):
    with open(PICKLE, "rb") as f:
        data = pickle.load(f)
    return data[bird_id]


def build_p_x0(bird):
    """p and x0 exactly as demos/damping_study/compute_measure_damping.py builds them."""
    p = {
        "mass": bird["mass"],
        "stiffness": 650,
        "resting_length": 0.9 * bird["virtual_leg_length"],
        "gravity": 9.81,
        "angle_of_attack": bird["angle_of_attack"],
        "actuator_resting_length": 0.1 * bird["virtual_leg_length"],
        "actuator_force": [],
        "actuator_force_period": 10,
        "activation_delay": 0.0,
        "activation_amplification": 1.0,
        "constant_normalized_damping": 0.0,
        "linear_normalized_damping": 0.0,
        "linear_minimum_normalized_damping": 0.015,
        "swing_velocity": 0,
        "angle_of_attack_offset": 0,
        "swing_extension_velocity": 0,
        "swing_leg_length_offset": 0,
    }
    x0 = np.array(
        [0, bird["height"], bird["velocity"], 0, 0, 0, p["actuator_resting_length"], 0, 0, 0]
    )
    x0 = model.reset_leg(x0, p)
    p["total_energy"] = model.compute_total_energy(x0, p)
    legStiffnessSearchWidth = p["stiffness"] * 0.5
    limit_cycle_options = {
        "search_initial_state": False,
        "state_index": 2,
        "state_search_width": 2.0,
        "search_parameter": True,
        "parameter_name": "stiffness",
        "parameter_search_width": legStiffnessSearchWidth,
    }
    return p, x0, limit_cycle_options


def fitted(mode, bird_id=0):
    """Set tolerance mode, then build and fit p, x0 as the damping study does."""
    set_tolerance(mode)
    bird = load_bird(bird_id)
    p, x0, opts = build_p_x0(bird)
    x0, p = model.create_open_loop_trajectories(x0, p, opts)
    p["x0"] = x0.copy()
    return bird, p, x0


def nominal_force_diagnostics(p, x0):
    """Re-run vibly's nominal SLIP step with the fitted p; report the touchdown/lift-off times and
    where the first non-zero force sample (the one sa2xp_y_xdot_timedaoa aligns with touchdown)
    lies."""
    sol = model.get_slip_trajectory(x0.copy(), p.copy())
    aft = model.create_force_trajectory(sol, p)
    same = np.array_equal(aft, p["actuator_force"])
    # t_events = [fall, touchdown] + [fall, liftoff, reversal] + [fall, apex]
    t_td = sol.t_events[1][0]
    t_lo = sol.t_events[3][0]
    t_apex = sol.t_events[6][0]
    start_idx = np.argwhere(~np.isclose(p["actuator_force"][1], 0))[0][0]
    t_first = p["actuator_force"][0, start_idx]
    return dict(
        force_trajectory_reproduced=same,
        n_samples=aft.shape[1],
        t_touchdown=t_td,
        t_liftoff=t_lo,
        t_apex=t_apex,
        contact_time=t_lo - t_td,
        t_first_nonzero=t_first,
        first_nonzero_minus_touchdown=t_first - t_td,
        force_at_first_nonzero=p["actuator_force"][1, start_idx],
        force_sample_before=p["actuator_force"][1, start_idx - 1],
        t_sample_before=p["actuator_force"][0, start_idx - 1],
        max_force=p["actuator_force"][1].max(),
        period=p["actuator_force_period"],
    )
