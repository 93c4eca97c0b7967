"""The bipedal spring-mass model from Python: its periodic gaits (the values of the Rust
library), runs that conserve energy and classify their steps, charts, and bad arguments."""

import math

import numpy as np
import pytest

import hopsim

# 80 kg, l0 = 1 m, g = 9.81 m/s^2: 14 kN/m legs at alpha0 = 70 deg, 820 J (Geyer et al. 2006).
WALK_K = 14000 / (80 * 9.81)
WALK_ALPHA = math.radians(20)
WALK_ENERGY = 820 / (80 * 9.81)
# The walking gait of that setting, as the Rust library finds it
# (hopsim_analysis::bipedal::fixed_points with the default search).
WALK_HEIGHT = 0.9791905670148682
WALK_EIGENVALUE = (0.823199119711246, 0.22676872537384515)

# Running: 20 kN/m at alpha0 = 68 deg from an apex of 1 m at 5 m/s (the paper's setting).
RUN_K = 20000 / (80 * 9.81)
RUN_ALPHA = math.radians(22)
RUN_SPEED = 5 / math.sqrt(9.81)


def walking_point():
    (p,) = hopsim.bipedal_fixed_points(WALK_K, WALK_ALPHA, WALK_ENERGY)
    return p


def vlo_speed(height, energy=WALK_ENERGY, K=WALK_K):
    """The forward speed at the VLO at `height` (no vertical speed) on the energy level."""
    return math.sqrt(2 * (energy - height - 0.5 * K * (1 - height) ** 2))


def trajectory_energy(tr, K):
    """Height, kinetic and the linear legs' elastic energy at each sample."""
    e = tr["y"] + 0.5 * (tr["vx"] ** 2 + tr["vy"] ** 2)
    for foot in (tr["foot_0"], tr["foot_1"]):
        on = ~np.isnan(foot)
        length = np.hypot(tr["x"][on] - foot[on], tr["y"][on])
        e[on] += 0.5 * K * (1 - length) ** 2
    return e


def test_walking_fixed_point_has_the_values_of_the_library():
    p = walking_point()
    assert p["section"] == "vlo" and p["gait"] == "walking" and p["stable"]
    assert p["height"] == pytest.approx(WALK_HEIGHT, abs=1e-4)
    assert abs(p["vertical_speed"]) < 1e-8
    (re0, im0), (re1, im1) = p["eigenvalues"]
    assert re0 == pytest.approx(WALK_EIGENVALUE[0], abs=1e-4)
    assert re1 == pytest.approx(WALK_EIGENVALUE[0], abs=1e-4)
    assert sorted([im0, im1]) == pytest.approx(
        [-WALK_EIGENVALUE[1], WALK_EIGENVALUE[1]], abs=1e-4
    )
    assert p["spectral_radius"] == pytest.approx(math.hypot(*WALK_EIGENVALUE), abs=1e-4)
    assert p["neutral"] is None and p["residual"] < 1e-10
    # The eigenvalues are those of the Jacobian.
    j = np.array(p["jacobian"])
    assert np.trace(j) == pytest.approx(2 * WALK_EIGENVALUE[0], abs=1e-6)
    assert np.linalg.det(j) == pytest.approx(math.hypot(*WALK_EIGENVALUE) ** 2, abs=1e-6)
    # The energy level holds the gait: its VLO speed is the energy's.
    assert p["forward_speed"] == pytest.approx(vlo_speed(p["height"]), rel=1e-9)
    # A walking step: no flight, double support, its phases adding up to the step.
    assert p["flight"] == 0.0 and p["double_support"] > 0.3
    assert p["single_support"] + p["double_support"] == pytest.approx(p["step_time"], rel=1e-9)
    assert p["mean_speed"] == pytest.approx(p["step_length"] / p["step_time"], rel=1e-6)
    assert 1.0 < p["peak_force"] < 2.0


def test_keys_of_a_fixed_point():
    p = walking_point()
    for key in (
        "section", "height", "vertical_speed", "forward_speed", "eigenvalues", "stable",
        "gait", "step_length", "step_time", "mean_speed", "single_support",
        "double_support", "flight", "spectral_radius",
    ):
        assert key in p, key
    assert all(len(e) == 2 for e in p["eigenvalues"])
    assert isinstance(p["stable"], bool) and p["gait"] in hopsim.GAITS


def test_the_walking_gait_repeats_and_conserves_energy():
    p = walking_point()
    run = hopsim.bipedal_simulate(
        WALK_K, WALK_ALPHA, 6, height=p["height"], speed=p["forward_speed"],
        vertical_speed=p["vertical_speed"], sample_interval=0.005,
    )
    assert run["outcome"] == "completed" and run["failed_step"] is None
    assert run["steps_completed"] == 6
    assert run["energy"] == pytest.approx(WALK_ENERGY, abs=1e-9)
    s = run["steps"]
    assert list(s["step"]) == [1, 2, 3, 4, 5, 6]
    assert list(s["gait"]) == ["walking"] * 6
    assert np.allclose(s["vlo_height"], p["height"], atol=1e-8)
    assert np.allclose(s["vlo_vertical_speed"], 0.0, atol=1e-7)
    assert np.allclose(s["double_support"], p["double_support"], atol=1e-7)
    assert np.allclose(s["mean_speed"], p["mean_speed"], atol=1e-7)
    assert np.all(s["flight"] == 0.0) and np.all(s["energy_drift"] < 1e-9)
    # The start's foot (leg 0) is at x = 0: the first step's length is leg 1's foot.
    assert np.allclose(s["step_length"], p["step_length"], atol=1e-7)
    # The legs alternate: the stance leg of odd steps is leg 0, of even steps leg 1.
    assert np.allclose(s["peak_force_0"][0::2], s["peak_force_1"][1::2], atol=1e-4)
    assert np.allclose(s["peak_force_1"][0::2], s["peak_force_0"][1::2], atol=1e-4)

    tr = run["trajectory"]
    assert tr["t"][0] == 0.0 and tr["t"][-1] == pytest.approx(s["t_end"][-1], abs=1e-12)
    assert np.all(np.diff(tr["t"]) > 0)
    assert set(tr["phase"]) == {"single_support", "double_support"}
    # The energy from the trajectory (body and the compressed legs) stays the start's.
    assert np.abs(trajectory_energy(tr, WALK_K) - run["energy"]).max() < 1e-9
    # The phase is the number of feet on the ground; the forces are the legs'.
    feet = (~np.isnan(tr["foot_0"])).astype(int) + (~np.isnan(tr["foot_1"])).astype(int)
    assert np.all((feet == 2) == (tr["phase"] == "double_support"))
    grf_y = np.zeros_like(tr["t"])
    for i in (0, 1):
        foot, force = tr[f"foot_{i}"], tr[f"force_{i}"]
        on = ~np.isnan(foot)
        assert np.all(force[~on] == 0.0)
        length = np.hypot(tr["x"][on] - foot[on], tr["y"][on])
        assert np.allclose(force[on], WALK_K * (1 - length), atol=1e-12)
        grf_y[on] += force[on] * tr["y"][on] / length
    assert np.allclose(grf_y, tr["grf_y"], atol=1e-12)
    # The peaks are located inside the integrator's steps: the sampled curve's largest value
    # (a double hump of about 1.133 body weights) is at most the located peak and close to it.
    for i in (0, 1):
        peaks, curve = s[f"peak_force_{i}"], tr[f"force_{i}"].max()
        assert curve == pytest.approx(1.1332, abs=1e-3)
        assert peaks.max() >= curve - 1e-12 and peaks.max() - curve < 1e-4
    assert np.all(s["vlo_force"] < 1.0)  # walking: the body highest at the VLO
    # The body walks forward; from VLO to VLO the vertical impulse of the ground is the weight's.
    assert np.all(np.diff(tr["x"]) > 0)
    impulse = np.sum(0.5 * (tr["grf_y"][1:] + tr["grf_y"][:-1]) * np.diff(tr["t"]))
    assert impulse == pytest.approx(tr["t"][-1], rel=1e-4)


def test_a_perturbed_walker_returns_to_its_gait():
    p = walking_point()
    h0 = 0.975
    run = hopsim.bipedal_simulate(WALK_K, WALK_ALPHA, 40, height=h0, speed=vlo_speed(h0))
    assert run["outcome"] == "completed" and "trajectory" not in run
    assert run["energy"] == pytest.approx(WALK_ENERGY, rel=1e-12)
    err = np.abs(run["steps"]["vlo_height"] - p["height"])
    # Contracting at about the spectral radius (0.854) per step.
    assert err[0] > 1e-3 and err[19] < 1e-4 and err[39] < 1e-5
    assert err[39] < err[19] < err[9] < err[0]
    assert set(run["steps"]["gait"]) == {"walking"}


def test_running_steps_are_running_and_match_the_one_leg_model():
    run = hopsim.bipedal_simulate(
        RUN_K, RUN_ALPHA, 10, start="apex", height=1.0, speed=RUN_SPEED, sample_interval=0.01
    )
    assert run["outcome"] == "completed" and run["failed_step"] is None
    s = run["steps"]
    assert len(s["step"]) == 10 and set(s["gait"]) == {"running"}
    assert np.all(s["flight"] > 0) and np.all(s["double_support"] == 0)
    assert np.all(s["touchdowns"] == 1) and np.all(s["energy_drift"] < 1e-9)
    assert run["energy"] == pytest.approx(1.0 + 0.5 * RUN_SPEED**2, rel=1e-12)
    # The first step starts at an apex: its flight is the fall from it, no apex inside.
    assert np.isnan(s["apex_height"][0]) and np.isnan(s["step_length"][0])
    assert s["flight"][0] == pytest.approx(math.sqrt(2 * (1.0 - math.cos(RUN_ALPHA))), rel=1e-12)
    # Without double support the legs take turns as the one leg of the spring-mass runner: the
    # apexes are the iterates of its apex return map.
    y, expected = 1.0, []
    for _ in range(9):
        y = hopsim.apex_map(y, K=RUN_K, alpha=RUN_ALPHA, energy=run["energy"])
        expected.append(y)
    assert s["apex_height"][1:] == pytest.approx(expected, abs=1e-7)
    # ... converging to its stable fixed point, 0.9403.
    assert s["apex_height"][-1] == pytest.approx(0.94027, abs=1e-5)
    phases = set(run["trajectory"]["phase"])
    assert phases == {"flight", "single_support"}
    flight = run["trajectory"]["phase"] == "flight"
    assert np.all(run["trajectory"]["grf_y"][flight] == 0.0)


def test_running_gaits_are_the_one_leg_fixed_points():
    energy = 1.0 + 0.5 * RUN_SPEED**2
    points = hopsim.bipedal_fixed_points(RUN_K, RUN_ALPHA, energy)
    one_leg = hopsim.fixed_points(K=RUN_K, alpha=RUN_ALPHA, energy=energy)
    assert len(points) == len(one_leg) == 2
    # The biped's points in increasing VLO height: the higher VLO is the lower apex.
    points = sorted(points, key=lambda p: p["height"])
    for p, q in zip(points, one_leg):
        assert p["gait"] == "running" and p["section"] == "apex"
        assert p["vertical_speed"] == 0.0 and p["double_support"] == 0.0 and p["flight"] > 0
        assert p["height"] == pytest.approx(q["apex_height"], abs=1e-8)
        assert p["forward_speed"] == pytest.approx(math.sqrt(2 * (energy - p["height"])), rel=1e-9)
        # On the apex section the energy is kept: one eigenvalue is 1 (neutral); the other is
        # the slope of the one-leg apex map.
        n = p["neutral"]
        assert n is not None and p["eigenvalues"][n] == pytest.approx([1.0, 0.0], abs=1e-6)
        other = p["eigenvalues"][1 - n]
        assert other[1] == 0.0 and other[0] == pytest.approx(q["slope"], abs=1e-4)
        assert p["spectral_radius"] == pytest.approx(abs(q["slope"]), abs=1e-4)
        assert p["stable"] == q["stable"]
    assert [p["stable"] for p in points] == [True, False]


def test_failures_are_outcomes():
    # An apex below the landing height cos(alpha): the swing leg cannot land.
    run = hopsim.bipedal_simulate(WALK_K, WALK_ALPHA, 3, start="apex", height=0.5, speed=1.0)
    assert run["outcome"] == "stumble" and run["failed_step"] == 1
    assert run["steps_completed"] == 0 and len(run["steps"]["step"]) == 0
    assert run["outcome"] in hopsim.FAILURES


def test_stability_chart_cells_are_the_fixed_points():
    ks = np.array([10.0, WALK_K])
    alphas = np.array([WALK_ALPHA, math.radians(22)])
    chart = hopsim.bipedal_stability(ks, alphas, WALK_ENERGY)
    assert chart["stable"].shape == (2, 2) and chart["stable"].dtype == bool
    assert chart["gait"].shape == (2, 2) and chart["spectral_radius"].dtype == np.float64
    assert list(chart["K"]) == list(ks) and list(chart["alpha"]) == list(alphas)
    for i, a in enumerate(alphas):
        for j, k in enumerate(ks):
            points = hopsim.bipedal_fixed_points(k, a, WALK_ENERGY)
            assert chart["fixed_points"][i, j] == len(points)
            if not points:
                assert chart["gait"][i, j] == "" and not chart["stable"][i, j]
                assert np.isnan(chart["spectral_radius"][i, j])
                continue
            best = min(points, key=lambda p: p["spectral_radius"])
            assert chart["gait"][i, j] == best["gait"]
            assert chart["stable"][i, j] == best["stable"]
            assert chart["spectral_radius"][i, j] == best["spectral_radius"]
            assert chart["mean_speed"][i, j] == best["mean_speed"]
    # The walking setting: stable walking; K = 10 at this energy: no gait.
    assert chart["stable"][0, 1] and chart["gait"][0, 1] == "walking"
    assert chart["spectral_radius"][0, 1] == pytest.approx(math.hypot(*WALK_EIGENVALUE), abs=1e-4)
    assert chart["gait"][0, 0] == "" and chart["fixed_points"][0, 0] == 0


def test_chart_releases_the_gil():
    from test_gil import progress_during, sized

    def run(n):
        ks = np.linspace(14, 30, n)
        return hopsim.bipedal_stability(ks, np.radians(np.linspace(18, 24, n)), WALK_ENERGY)

    n = int(math.sqrt(sized(lambda m: run(int(math.sqrt(m))), 64)))
    ticks, duration = progress_during(lambda: run(n))
    assert duration > 0.1
    assert ticks >= 5, f"{ticks} ticks of the other thread during a {duration:.2f} s call"


@pytest.mark.parametrize("law", ["damped", "daslip"])
def test_lossy_laws_are_refused(law):
    with pytest.raises(ValueError, match="elastic leg law"):
        hopsim.bipedal_fixed_points(WALK_K, WALK_ALPHA, WALK_ENERGY, law=law)
    with pytest.raises(ValueError, match="elastic leg law"):
        hopsim.bipedal_simulate(WALK_K, WALK_ALPHA, 3, height=0.98, speed=0.35, law=law)
    with pytest.raises(ValueError, match="elastic leg law"):
        hopsim.bipedal_stability([WALK_K], [WALK_ALPHA], WALK_ENERGY, law=law)


@pytest.mark.parametrize(
    "args, match",
    [
        ((math.nan, WALK_ALPHA, WALK_ENERGY), "K: expected a positive finite"),
        ((-1.0, WALK_ALPHA, WALK_ENERGY), "K: expected a positive finite"),
        ((WALK_K, 0.0, WALK_ENERGY), r"alpha: expected an angle of attack in \(0, pi/2\)"),
        ((WALK_K, math.pi / 2, WALK_ENERGY), "alpha: expected an angle"),
        ((WALK_K, -0.3, WALK_ENERGY), "alpha: expected an angle"),
        ((WALK_K, math.nan, WALK_ENERGY), "alpha: expected an angle"),
        ((WALK_K, WALK_ALPHA, -1.0), "energy: expected a positive finite"),
        ((WALK_K, WALK_ALPHA, math.nan), "energy: expected a positive finite"),
        ((WALK_K, WALK_ALPHA, "x"), "energy: expected a number"),
    ],
)
def test_bad_fixed_point_arguments(args, match):
    with pytest.raises(ValueError, match=match):
        hopsim.bipedal_fixed_points(*args)


def test_bad_law_arguments():
    with pytest.raises(ValueError, match="law: unknown"):
        hopsim.bipedal_fixed_points(WALK_K, WALK_ALPHA, WALK_ENERGY, law="spring")
    with pytest.raises(ValueError, match="knee_rest_deg: applies only"):
        hopsim.bipedal_fixed_points(WALK_K, WALK_ALPHA, WALK_ENERGY, knee_rest_deg=160)
    with pytest.raises(ValueError, match="force_table"):
        hopsim.bipedal_fixed_points(WALK_K, WALK_ALPHA, WALK_ENERGY, law="table")


@pytest.mark.parametrize(
    "change, match",
    [
        (dict(steps=0), r"steps: expected an integer in 1..=100000"),
        (dict(steps=100_001), r"steps: expected an integer in 1..=100000"),
        (dict(steps=2.5), "steps: expected an integer"),
        (dict(start="touchdown"), "start: unknown"),
        (dict(height=1.2), r"height: .*\(0, 1\]"),
        (dict(height=-0.5), "height: expected a positive finite"),
        (dict(height=math.nan), "height: expected a positive finite"),
        (dict(speed=0.0), "speed: expected a positive finite"),
        (dict(speed=math.inf), "speed: expected a positive finite"),
        (dict(vertical_speed=math.nan), "vertical_speed: expected a finite"),
        (dict(start="apex", height=1.0, vertical_speed=0.1), "vertical_speed: an apex"),
        (dict(sample_interval=0.0), "sample_interval: expected a positive finite"),
        (dict(sample_interval=-0.01), "sample_interval: expected a positive finite"),
        (dict(K=0.0), "K: expected a positive finite"),
        (dict(alpha=2.0), "alpha: expected an angle"),
        (dict(start="apex", height=1e13), "energy"),
    ],
)
def test_bad_simulate_arguments(change, match):
    args = dict(K=WALK_K, alpha=WALK_ALPHA, steps=3, height=0.98, speed=0.35)
    args.update(change)
    with pytest.raises(ValueError, match=match):
        hopsim.bipedal_simulate(**args)


def test_sample_limit_is_an_error_before_the_samples():
    with pytest.raises(ValueError, match="over the limit of 2000000"):
        hopsim.bipedal_simulate(
            WALK_K, WALK_ALPHA, 10, height=WALK_HEIGHT, speed=vlo_speed(WALK_HEIGHT),
            sample_interval=1e-9,
        )
    # Just below it: taken.
    run = hopsim.bipedal_simulate(
        WALK_K, WALK_ALPHA, 1, height=WALK_HEIGHT, speed=vlo_speed(WALK_HEIGHT),
        sample_interval=1e-3,
    )
    assert len(run["trajectory"]["t"]) == math.ceil(run["steps"]["t_end"][0] / 1e-3) + 1


def test_bad_chart_arguments():
    with pytest.raises(ValueError, match=r"K\[1\]: expected a positive finite"):
        hopsim.bipedal_stability([WALK_K, -1.0], [WALK_ALPHA], WALK_ENERGY)
    with pytest.raises(ValueError, match=r"alpha\[1\]: expected an angle"):
        hopsim.bipedal_stability([WALK_K], [WALK_ALPHA, math.nan], WALK_ENERGY)
    with pytest.raises(ValueError, match="energy: expected a positive finite"):
        hopsim.bipedal_stability([WALK_K], [WALK_ALPHA], 0.0)
    with pytest.raises(ValueError, match="K: expected a 1-D array"):
        hopsim.bipedal_stability([[WALK_K]], [WALK_ALPHA], WALK_ENERGY)
    with pytest.raises(ValueError, match="cells"):
        hopsim.bipedal_stability(np.full(1001, WALK_K), np.full(1001, WALK_ALPHA), WALK_ENERGY)


def test_a_bipedal_scenario_is_not_run_as_the_one_leg_model():
    walking = {
        "body": {"mass_kg": 80.0, "leg_length_m": 1.0},
        "leg": {"k_kn_per_m": 14.0, "alpha0_deg": 70.0},
        "start": {"vlo_height_m": 0.98, "vlo_speed_m_s": 1.09},
        "simulation": {"model": "bipedal"},
    }
    with pytest.raises(ValueError, match='simulation.model = "bipedal": this is the one-leg'):
        hopsim.simulate(walking)
