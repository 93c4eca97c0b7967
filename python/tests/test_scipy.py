"""apex_map against an independent integration: SciPy's DOP853 on the Cartesian stance
equations with a lift-off event (skipped where SciPy is not installed)."""

import math

import numpy as np
import pytest

import hopsim


def test_apex_map_agrees_with_scipy():
    solve_ivp = pytest.importorskip("scipy.integrate").solve_ivp
    K, alpha = 25.4841997961264, math.radians(22)
    energy = 1 + 0.5 * 1.5963771420352522**2

    def rhs(t, s):
        f = K * (1 / math.hypot(s[0], s[1]) - 1)
        return [s[2], s[3], f * s[0], f * s[1] - 1]

    def lift_off(t, s):
        return s[0] ** 2 + s[1] ** 2 - 1

    lift_off.terminal, lift_off.direction = True, 1
    ys = np.linspace(math.cos(alpha), energy, 42)[1:-1]
    p = hopsim.apex_map(ys, K=K, alpha=alpha, energy=energy)
    defined = 0
    for y, expected in zip(ys, p):
        vx, vy = math.sqrt(2 * (energy - y)), math.sqrt(2 * (y - math.cos(alpha)))
        r = solve_ivp(rhs, (0, 10), [-math.sin(alpha), math.cos(alpha), vx, -vy],
                      method="DOP853", rtol=1e-12, atol=1e-12, events=lift_off)
        _, yl, vxl, vyl = r.y_events[0][0]
        if vxl > 0 and vyl > 0:
            assert abs(yl + vyl**2 / 2 - expected) < 1e-9
            defined += 1
        else:
            assert np.isnan(expected)
    assert defined > 20
