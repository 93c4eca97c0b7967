"""hopsim.apex_map and apex_map_failures against the command line's return_map.csv."""

import math

import numpy as np
import pytest
from conftest import SCENARIOS, floats, read_csv, same

import hopsim


@pytest.fixture(scope="module")
def return_map(cli, tmp_path_factory):
    """`hopsim return-map` of the Seyfarth scenario for every dynamics: its JSON and CSV."""
    out = tmp_path_factory.mktemp("return_map")
    summary = cli.json(
        "return-map", SCENARIOS / "seyfarth2002.toml", "--dynamics", "all", "--points", "400",
        "--out", out, "--no-plots", "--json",
    )
    return summary, read_csv(out / "seyfarth2002" / "return_map.csv")


@pytest.mark.parametrize("dynamics", hopsim.DYNAMICS)
def test_agrees_with_return_map_csv(return_map, dynamics):
    summary, table = return_map
    rows = [i for i, d in enumerate(table["dynamics"]) if d == dynamics]
    assert len(rows) == 400
    y = floats([table["apex_height"][i] for i in rows])
    expected = floats([table["next_apex_height"][i] for i in rows])
    failures = [table["failure"][i] for i in rows]
    setting = dict(K=summary["K"], alpha=summary["alpha_rad"], energy=summary["energy"])
    got = hopsim.apex_map(y, dynamics=dynamics, **setting)
    assert np.array_equal(np.isnan(got), np.isnan(expected))
    defined = ~np.isnan(expected)
    assert defined.sum() > 100
    assert np.max(np.abs(got[defined] - expected[defined])) <= 1e-12
    assert list(hopsim.apex_map_failures(y, dynamics=dynamics, **setting)) == failures


def seyfarth():
    d = hopsim.dimensionless(mass_kg=80, leg_length_m=1, k_n_per_m=20e3, speed_m_s=5)
    return dict(K=d["K"], alpha=math.radians(22), energy=1 + d["speed"] ** 2 / 2)


def test_failures_are_data_not_exceptions():
    s = seyfarth()
    cos_a = math.cos(s["alpha"])
    y = [0.5, cos_a, 1.0, s["energy"], s["energy"] + 1]
    p = hopsim.apex_map(y, **s)
    assert np.isnan(p[[0, 1, 3, 4]]).all() and p[2] > cos_a
    assert list(hopsim.apex_map_failures(y, **s)) == [
        "stumble", "stumble", "", "bounce_backwards", "bounce_backwards"
    ]
    assert set(hopsim.FAILURES) >= {"stumble", "fall", "no_flight", "bounce_backwards"}


def test_shapes_and_scalars():
    s = seyfarth()
    y = np.linspace(0.95, 1.3, 12).reshape(3, 4)
    p = hopsim.apex_map(y, **s)
    assert p.shape == (3, 4) and p.dtype == np.float64
    assert hopsim.apex_map_failures(y, **s).shape == (3, 4)
    one = hopsim.apex_map(1.0, **s)
    assert isinstance(one, float) and one == hopsim.apex_map([1.0], **s)[0]
    assert hopsim.apex_map_failures(0.5, **s) == "stumble"
    assert hopsim.apex_map(np.array([]), **s).shape == (0,)
    # Non-contiguous input and any float type.
    big = np.linspace(0.95, 1.3, 40)
    assert same(hopsim.apex_map(big[::3], **s), hopsim.apex_map(big[::3].copy(), **s))
    assert same(hopsim.apex_map(big.astype(np.float32), **s),
                hopsim.apex_map(big.astype(np.float32).astype(float), **s))


def test_parallel_points_are_the_points_one_by_one():
    s = seyfarth()
    y = np.linspace(0.93, 1.35, 64)
    together = hopsim.apex_map(y, **s)
    alone = np.array([hopsim.apex_map(float(v), **s) for v in y])
    assert same(together, alone)


def test_map_crosses_the_diagonal_at_the_fixed_points():
    s = seyfarth()
    fps = hopsim.fixed_points(**s)
    for p in fps:
        y = p["apex_height"]
        assert abs(hopsim.apex_map(y, **s) - y) < 1e-10


@pytest.mark.parametrize(
    "change, message",
    [
        (dict(K=-1.0), "K: expected a positive finite dimensionless stiffness, got -1"),
        (dict(alpha=0.0), "alpha: expected an angle of attack in (0, pi/2) rad from the vertical, got 0"),
        (dict(energy=float("inf")), "energy: expected a finite dimensionless energy (units of m g l0), got inf"),
        (dict(dynamics="fast"), "dynamics: unknown dynamics 'fast': expected numerical, approximate, geyer or asymptotic"),
        (dict(y=[1.0, float("nan")]), "y: expected finite apex heights (units of l0), got NaN at index 1"),
        (dict(y="high"), "y: expected an array of apex heights (units of l0), got 'high'"),
    ],
)
def test_bad_input_raises_value_error(change, message):
    args = dict(y=[1.0], **seyfarth())
    args.update(change)
    y = args.pop("y")
    for f in (hopsim.apex_map, hopsim.apex_map_failures):
        with pytest.raises(ValueError) as e:
            f(y, **args)
        assert str(e.value) == message


def test_keyword_arguments_only():
    with pytest.raises(TypeError):
        hopsim.apex_map([1.0], 25.0, 0.4, 2.0)
