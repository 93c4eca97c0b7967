"""hopsim.dimensionless and hopsim.si: the library's conversions of a body."""

import numpy as np
import pytest
from conftest import SCENARIOS

import hopsim


def test_seyfarth_stiffness_and_speed_match_the_library():
    d = hopsim.dimensionless(mass_kg=80.0, leg_length_m=1.0, k_n_per_m=20e3, speed_m_s=5.0)
    s = hopsim.load_scenario(SCENARIOS / "seyfarth2002.toml")
    # Bit for bit what the library computes (model::Body).
    assert d["K"] == s["K"] and d["speed"] == s["start_apex_speed"]
    assert abs(d["K"] - 25.48) < 0.01


def test_round_trip_and_arrays():
    body = dict(mass_kg=76.0, leg_length_m=1.08, gravity_m_s2=9.81)
    k = np.array([10e3, 20e3, 30e3])
    d = hopsim.dimensionless(**body, k_n_per_m=k, speed_m_s=9.54, height_m=1.1, time_s=0.2,
                             energy_j=1000.0, force_n=2000.0)
    assert d["K"].shape == (3,) and isinstance(d["speed"], float)
    back = hopsim.si(**body, K=d["K"], speed=d["speed"], height=d["height"], time=d["time"],
                     energy=d["energy"], force=d["force"])
    assert np.allclose(back["k_n_per_m"], k, rtol=1e-15)
    assert np.allclose(back["k_kn_per_m"], k / 1000, rtol=1e-15)
    for key, v in [("speed_m_s", 9.54), ("height_m", 1.1), ("time_s", 0.2), ("energy_j", 1000.0),
                   ("force_n", 2000.0)]:
        assert abs(back[key] / v - 1) < 1e-15, key
    # Units: time sqrt(l0/g), force m g.
    assert abs(d["time"] - 0.2 / np.sqrt(1.08 / 9.81)) < 1e-15
    assert abs(d["force"] - 2000.0 / (76.0 * 9.81)) < 1e-15
    assert hopsim.dimensionless(**body) == {}


@pytest.mark.parametrize(
    "change, message",
    [
        (dict(mass_kg=-1), "mass_kg: expected a positive finite number of kilograms, got -1"),
        (dict(leg_length_m=0), "leg_length_m: expected a positive finite number of metres, got 0"),
        (dict(gravity_m_s2=float("nan")), "gravity_m_s2: expected a positive finite number of m/s^2, got NaN"),
    ],
)
def test_bad_body(change, message):
    body = dict(mass_kg=80.0, leg_length_m=1.0)
    body.update(change)
    for f in (hopsim.dimensionless, hopsim.si):
        with pytest.raises(ValueError) as e:
            f(**body)
        assert str(e.value) == message
