"""hopsim.stability against `hopsim stability ... --no-plots` on the same grid."""

import numpy as np
import pytest
from conftest import SCENARIOS, floats, read_csv, same

import hopsim

SCENARIO = SCENARIOS / "seyfarth2002.toml"


def cli_chart(cli, out, criterion, dynamics="numerical", k="10:40:7", alpha="0.3:0.5:6", steps=24):
    cli("stability", SCENARIO, "--K", k, "--alpha", alpha, "--steps", steps, "--criterion",
        criterion, "--dynamics", dynamics, "--no-plots", "--quiet", "--out", out)
    return read_csv(out / "seyfarth2002" / f"stability_{dynamics}.csv")


def axes(table):
    """The K and alpha axes of a stability CSV (rows: alpha outer, K inner)."""
    K = floats(table["K"])
    nk = int(np.argmax(K[1:] <= K[0])) + 1 if np.any(K[1:] <= K[0]) else len(K)
    alpha = floats(table["alpha_rad"])[::nk]
    assert np.array_equal(np.tile(K[:nk], len(alpha)), K)
    return K[:nk], alpha


@pytest.mark.parametrize(
    "criterion, dynamics",
    [("steps", "numerical"), ("fixed-points", "numerical"), ("both", "numerical"), ("both", "geyer")],
)
def test_same_as_the_command_line(cli, tmp_path, criterion, dynamics):
    table = cli_chart(cli, tmp_path, criterion, dynamics)
    K, alpha = axes(table)
    assert (len(K), len(alpha)) == (7, 6)
    s = hopsim.load_scenario(SCENARIO)
    chart = hopsim.stability(
        K=K, alpha=alpha, start_height=s["start_apex_height"], start_speed=s["start_apex_speed"],
        steps=24, criterion=criterion, dynamics=dynamics,
    )
    shape = (len(alpha), len(K))
    grid = lambda col: np.array(col).reshape(shape)
    mask = grid(table["in_stable_region"]) == "true"
    assert chart["stable_mask"].shape == shape and chart["stable_mask"].dtype == bool
    assert np.array_equal(chart["stable_mask"], mask)
    # The grid holds stable and unstable cells, so the masks are a real comparison.
    assert 0 < mask.sum() < mask.size
    if criterion in ("steps", "both"):
        assert chart["steps"].dtype.kind == "i"
        assert np.array_equal(chart["steps"], grid(table["steps"]).astype(int))
        assert np.array_equal(chart["survived"], grid(table["survived"]) == "true")
        assert np.array_equal(chart["failure"], grid(table["failure"]))
        assert (chart["failure"] != "").any() and (chart["steps"] == 24).any()
    else:
        assert "steps" not in chart and "failure" not in chart
    if criterion in ("fixed-points", "both"):
        assert np.array_equal(chart["stable"], grid(table["stable"]) == "true")
        assert same(chart["stable_apex_height"], floats(table["stable_apex_height"]).reshape(shape))
        assert same(chart["slope"], floats(table["slope"]).reshape(shape))
        assert np.array_equal(chart["fixed_points"], grid(table["fixed_points"]).astype(int))
    else:
        assert "stable" not in chart and "slope" not in chart
    assert np.array_equal(chart["K"], K) and np.array_equal(chart["alpha"], alpha)


def test_rule_steps_is_survival_and_both_is_fixed_points():
    K = np.linspace(15, 35, 5)
    alpha = np.linspace(0.3, 0.45, 4)
    start = dict(start_height=1.0, start_speed=1.5963771420352522)
    steps = hopsim.stability(K=K, alpha=alpha, **start, criterion="steps")
    both = hopsim.stability(K=K, alpha=alpha, **start, criterion="both")
    assert np.array_equal(steps["stable_mask"], steps["survived"])
    assert np.array_equal(both["stable_mask"], both["stable"])
    assert np.array_equal(both["steps"], steps["steps"])
    assert np.all(np.isnan(both["slope"]) == ~both["stable"])
    assert np.all(np.abs(both["slope"][both["stable"]]) < 1)


def test_one_value_axes_and_scalars():
    chart = hopsim.stability(K=25.484, alpha=0.384, start_height=1.0, start_speed=1.596)
    assert chart["steps"].shape == (1, 1) and chart["steps"][0, 0] == 24


@pytest.mark.parametrize(
    "change, message",
    [
        (dict(K=[[20.0]]), "K: expected a 1-D array of dimensionless stiffnesses, got shape (1, 1)"),
        (dict(K=[20.0, -1.0]), "K[1]: expected a positive finite dimensionless stiffness, got -1"),
        (dict(alpha=[0.3, 1.6]), "alpha[1]: expected an angle of attack in (0, pi/2) rad from the vertical, got 1.6"),
        (dict(steps=0), "steps: expected an integer in 1..=10000, got 0"),
        (dict(steps=2.5), "steps: expected an integer in 1..=10000, got 2.5"),
        (dict(criterion="stable"), "criterion: unknown criterion 'stable': expected steps, fixed-points, both, basin, min-speed, full-state or step-down"),
        (dict(start_speed=0.0), "start_speed: expected a positive finite dimensionless forward speed, got 0"),
    ],
)
def test_bad_input_raises_value_error(change, message):
    args = dict(K=[20.0, 25.0], alpha=[0.3, 0.4], start_height=1.0, start_speed=1.6)
    args.update(change)
    with pytest.raises(ValueError) as e:
        hopsim.stability(**args)
    assert str(e.value) == message


@pytest.mark.parametrize(
    "criterion, columns",
    [
        ("basin", ["basin_fraction", "basin_low_m", "basin_width_m"]),
        ("step-down", ["max_step_down_m", "max_step_up_m"]),
        ("full-state", ["full_state_spectral_radius", "full_state_fixed_points"]),
    ],
)
def test_each_criterion_gives_its_own_columns(cli, tmp_path, criterion, columns):
    # The Seyfarth scenario is a 1 m leg, so its lengths in m are the chart's, and the
    # command line's columns are the chart's arrays, read by name.
    table = cli_chart(cli, tmp_path, criterion, k="20:30:3", alpha="0.36:0.40:2", steps=6)
    K, alpha = axes(table)
    s = hopsim.load_scenario(SCENARIO)
    chart = hopsim.stability(
        K=K, alpha=alpha, start_height=s["start_apex_height"], start_speed=s["start_apex_speed"],
        steps=6, criterion=criterion,
    )
    shape = (len(alpha), len(K))
    for c in columns:
        want = floats(table[c]).reshape(shape)
        assert chart[c].shape == shape, c
        assert np.allclose(chart[c], want, rtol=1e-12, atol=1e-12, equal_nan=True), c
    assert np.isfinite(chart[columns[0]]).any(), columns[0]
    assert "steps" not in chart or criterion in ("steps", "both")
