"""hopsim.fixed_points against `hopsim fixed-points --json`."""

import pytest
from conftest import SCENARIOS

import hopsim


@pytest.mark.parametrize("dynamics", ["numerical", "geyer", "asymptotic"])
def test_same_as_the_command_line(cli, dynamics):
    expected = cli.json(
        "fixed-points", SCENARIOS / "seyfarth2002.toml", "--dynamics", dynamics, "--json"
    )
    got = hopsim.fixed_points(
        K=expected["K"], alpha=expected["alpha_rad"], energy=expected["energy"], dynamics=dynamics
    )
    assert len(got) == len(expected["fixed_points"])
    for g, e in zip(got, expected["fixed_points"]):
        for key in ("apex_height", "slope", "slope_error", "stable", "loss_of_stability", "residual"):
            assert g[key] == e[key], key


def test_seyfarth_fixed_points():
    s = hopsim.load_scenario(SCENARIOS / "seyfarth2002.toml")
    fps = hopsim.fixed_points(K=s["K"], alpha=s["alpha_rad"], energy=s["energy"])
    # The README: stable at 0.9403 m (slope -0.161), unstable at 1.3377 m (slope +1.687).
    assert [round(p["apex_height"], 4) for p in fps] == [0.9403, 1.3377]
    assert [p["stable"] for p in fps] == [True, False]
    assert abs(fps[0]["slope"] + 0.161) < 1e-3 and abs(fps[1]["slope"] - 1.687) < 1e-3
    assert fps[0]["loss_of_stability"] is None
    assert fps[1]["loss_of_stability"] == "saddle-node (slope through +1)"
    assert all(p["slope_error"] < 1e-4 for p in fps)


def test_no_admissible_range_gives_no_fixed_point():
    # Energy below the touchdown height: P_e is defined nowhere.
    assert hopsim.fixed_points(K=25.0, alpha=0.4, energy=0.5) == []
