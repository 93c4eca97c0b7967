"""The leg force laws from Python: ``law=`` and ``knee_rest_deg=`` arguments, scenarios with
``leg.law``, against the command line."""

import pytest
from conftest import SCENARIOS

import hopsim


def test_the_laws_are_named():
    assert hopsim.LAWS == ("linear", "segmented", "table", "daslip", "damped")
    assert "knee_folded" in hopsim.FAILURES and "beyond_force_table" in hopsim.FAILURES


def test_a_lossy_law_needs_its_scenario():
    # The damper-actuator and the damped leg take their parameters from a scenario's keys.
    with pytest.raises(ValueError, match="damping_n_s_per_m, which only a scenario gives"):
        hopsim.fixed_points(K=20.0, alpha=0.4, energy=2.0, law="damped")
    with pytest.raises(ValueError, match="damping_s, which only a scenario gives"):
        hopsim.fixed_points(K=20.0, alpha=0.4, energy=2.0, law="daslip")
    s = hopsim.load_scenario(SCENARIOS / "guineafowl_daslip.toml")
    assert s["law"] == "daslip"


def test_segmented_fixed_points_are_those_of_the_command_line(cli):
    expected = cli.json("fixed-points", SCENARIOS / "segmented_leg.toml", "--json")
    s = hopsim.load_scenario(SCENARIOS / "segmented_leg.toml")
    assert s["law"] == "segmented" and s["knee_rest_deg"] == pytest.approx(170.0, abs=1e-12)
    got = hopsim.fixed_points(
        K=s["K"], alpha=s["alpha_rad"], energy=s["energy"], law=s["law"],
        knee_rest_deg=s["knee_rest_deg"],
    )
    assert [p["apex_height"] for p in got] == [p["apex_height"] for p in expected["fixed_points"]]
    assert [p["stable"] for p in got] == [True, False]
    # The linear leg of the same secant stiffness has no stable fixed point at 62 deg.
    linear = hopsim.fixed_points(K=s["K"], alpha=s["alpha_rad"], energy=s["energy"])
    assert not any(p["stable"] for p in linear)


def test_a_segmented_run_has_the_knee_angle():
    r = hopsim.simulate(SCENARIOS / "segmented_leg.toml")
    knee = r["trajectory"]["knee_angle_deg"]
    assert knee[0] == 170.0
    assert 104.0 < min(knee) < 104.6  # vibly's nslip: 104.26 deg in the first stance


def test_a_table_scenario_dict_gives_the_linear_results():
    rows = [[0.02 * i, 400.0 * i] for i in range(21)]  # 20 kN/m to 40 cm
    base = {
        "body": {"mass_kg": 80.0, "leg_length_m": 1.0},
        "leg": {"k_kn_per_m": 20.0, "alpha0_deg": 68.0},
        "start": {"apex_height_m": 1.0, "apex_speed_m_s": 5.0},
    }
    table = {**base, "leg": {**base["leg"], "law": "table", "force_table": rows}}
    a, b = hopsim.simulate(base), hopsim.simulate(table)
    for x, y in zip(a["steps"]["apex_height_m"], b["steps"]["apex_height_m"]):
        assert abs(x - y) < 1e-6


def test_bad_law_arguments_say_which():
    with pytest.raises(ValueError, match="law: unknown"):
        hopsim.fixed_points(K=25.0, alpha=0.4, energy=2.3, law="springy")
    with pytest.raises(ValueError, match="knee_rest_deg: the knee must be bent at rest"):
        hopsim.fixed_points(K=25.0, alpha=0.4, energy=2.3, law="segmented", knee_rest_deg=180)
    with pytest.raises(ValueError, match="knee_rest_deg: applies only to law"):
        hopsim.fixed_points(K=25.0, alpha=0.4, energy=2.3, knee_rest_deg=150)
    with pytest.raises(ValueError, match="derived for the linear leg only"):
        hopsim.solve(1.6, 0.245, 0.5, dynamics="approximate", law="segmented")
    with pytest.raises(ValueError, match="force_table: law = \"table\" needs the points"):
        hopsim.solve(1.6, 0.245, 0.5, law="table")
    with pytest.raises(ValueError, match="force_table: applies only to law"):
        hopsim.solve(1.6, 0.245, 0.5, force_table=[(0, 0), (0.2, 3)])
    with pytest.raises(ValueError, match="force_table: point 3 must have a larger compression"):
        hopsim.solve(1.6, 0.245, 0.5, law="table", force_table=[(0, 0), (0.2, 3), (0.1, 4)])


def test_a_table_argument_of_the_linear_spring_gives_the_linear_results():
    k, alpha, e = 25.484, 0.384, 2.274
    table = [(0.02 * i, k * 0.02 * i) for i in range(21)]
    a = hopsim.fixed_points(K=k, alpha=alpha, energy=e)
    b = hopsim.fixed_points(K=k, alpha=alpha, energy=e, law="table", force_table=table)
    assert len(a) == len(b) == 2
    for p, q in zip(a, b):
        assert abs(p["apex_height"] - q["apex_height"]) < 1e-6
        assert abs(p["slope"] - q["slope"]) < 1e-6
    s = hopsim.solve(1.6, 0.245, 0.5, law="table", force_table=table)
    assert abs(s["k_star"] - 15.4936) < 1e-4 and s["k_tilde"] is None
