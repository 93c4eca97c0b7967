"""hopsim: the planar spring-mass (SLIP) model of running and hopping, from Python.

A point mass on a massless spring leg alternates stance and flight. This package calls the
compiled hopsim library (the same code as the ``hopsim`` command line) and returns numpy
arrays, dicts and lists:

- :func:`solve`: the stiffness ``K*`` and contact time ``T*`` of the symmetric stance (the
  boundary-value problem), with the paper's approximations;
- :func:`apex_map`, :func:`apex_map_failures`: the apex return map ``P_e(y)`` on arrays of
  apex heights, in parallel;
- :func:`fixed_points`: the fixed points of ``P_e`` and their stability;
- :func:`stability`: a stability chart over a grid of stiffness x angle of attack;
- :func:`simulate`, :func:`load_scenario`: scenarios (TOML files, TOML text or dicts);
- :func:`dimensionless`, :func:`si`: unit conversions for a body;
- :func:`bipedal_fixed_points`, :func:`bipedal_simulate`, :func:`bipedal_stability`: the
  bipedal spring-mass model (two legs: walking, grounded running and running).

Units are the paper's dimensionless ones unless a name says otherwise: lengths in units of
the leg length ``l0``, time in ``sqrt(l0/g)``, speeds in ``sqrt(g l0)`` (Froude numbers),
stiffness ``K = k l0 / (m g)``, energy in ``m g l0``. Angles of attack ``alpha`` are in
radians measured **from the vertical** (``alpha = 90 deg - alpha0`` for an ``alpha0`` from the
horizontal).

The long computations release the interpreter lock and run on the library's thread pool
(set ``RAYON_NUM_THREADS`` before the first call to choose the number of threads). Bad
arguments raise ``ValueError`` with the message the command line gives; a step that fails
(the runner stumbles, falls, bounces backwards, ...) is a result, reported by its failure name.
"""

from __future__ import annotations

import math
import operator
import os
import re
from collections.abc import Mapping
from typing import Any, Dict, List, Optional, Union

import numpy as np

from . import _hopsim

__version__: str = _hopsim.VERSION

#: The stance models, by name: ``numerical`` (the full equations), ``approximate`` (the
#: paper's linearised stance), ``geyer`` (Geyer et al. 2005), ``asymptotic`` (second order).
DYNAMICS: tuple = tuple(_hopsim.DYNAMICS)
#: What a stability chart computes per cell: ``steps``, ``fixed-points`` or ``both``.
CRITERIA: tuple = tuple(_hopsim.CRITERIA)
#: The names of the ways a step can fail.
FAILURES: tuple = tuple(_hopsim.FAILURES)
#: The leg force laws: ``linear`` (the paper's spring), ``segmented`` (two segments and a
#: knee spring), ``table`` (a measured force-length curve, from a scenario).
LAWS: tuple = tuple(_hopsim.LAWS)
#: The gaits of the bipedal model: ``walking`` (no flight, the body highest at the vertical
#: leg orientation), ``grounded_running`` (no flight, the body lowest there), ``running``.
GAITS: tuple = tuple(_hopsim.GAITS)

__all__ = [
    "CRITERIA",
    "DYNAMICS",
    "FAILURES",
    "GAITS",
    "apex_map",
    "apex_map_failures",
    "bipedal_fixed_points",
    "bipedal_simulate",
    "bipedal_stability",
    "dimensionless",
    "fixed_points",
    "load_scenario",
    "si",
    "simulate",
    "solve",
    "stability",
    "to_toml",
]

# Failure codes from the compiled module: 0 = no failure, i + 1 = FAILURES[i].
_FAILURE_NAMES = np.array(("",) + FAILURES)
# Gait codes from the compiled module: 0 = no gait, i + 1 = GAITS[i].
_GAIT_NAMES = np.array(("",) + GAITS)

ScenarioLike = Union[str, "os.PathLike[str]", Mapping]


def _number(name: str, value: Any) -> float:
    """``value`` as a float, or a ValueError naming the argument."""
    if isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name}: expected a number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number, got {value!r}") from None


def _text(name: str, value: Any) -> str:
    """``value`` as a str, or a ValueError naming the argument."""
    if not isinstance(value, str):
        raise ValueError(f"{name}: expected a name (str), got {value!r}")
    return value


def _array(name: str, value: Any, what: str) -> np.ndarray:
    """``value`` as a contiguous float64 array, or a ValueError naming the argument."""
    try:
        # order="C" keeps a number 0-d (np.ascontiguousarray would make it 1-d).
        return np.asarray(value, dtype=np.float64, order="C")
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected an array of {what}, got {value!r}") from None


def _axis(name: str, value: Any, what: str) -> np.ndarray:
    """A 1-D float64 axis (a scalar is an axis of one value)."""
    a = np.atleast_1d(_array(name, value, what))
    if a.ndim != 1:
        raise ValueError(f"{name}: expected a 1-D array of {what}, got shape {a.shape}")
    return a


def solve(
    vx: float,
    vy: float,
    alpha: float,
    dynamics: str = "numerical",
    law: str = "linear",
    knee_rest_deg: Optional[float] = None,
    force_table: Optional[Any] = None,
) -> Dict[str, Any]:
    """The boundary-value problem (15) of the symmetric stance for one touchdown.

    Finds the stiffness ``K*`` and the contact time ``T*`` with which a stance that starts
    at the touchdown ``(vx, vy, alpha)`` lifts off at ``theta = +alpha`` exactly when the leg
    regains its rest length (shooting on ``K`` with the secant method), and evaluates the
    paper's closed-form approximations. The same numbers as ``hopsim solve --json``.

    Args:
        vx: forward speed at touchdown, Froude number ``V_X = v_x / sqrt(g l0)`` (> 0).
        vy: downward speed at touchdown, Froude number ``V_Y`` (> 0 when falling).
        alpha: angle of attack in radians from the vertical, in (0, pi/2).
        dynamics: the stance model, one of :data:`DYNAMICS` (each has its own ``K*``).
        law: the leg force law, one of :data:`LAWS` (``K`` is its secant stiffness at 10 %
            compression; the closed forms apply to ``"linear"`` only).
        knee_rest_deg: with ``law="segmented"``, the knee angle at rest (default 170).
        force_table: with ``law="table"``, the points ``[(compression, force), ...]`` in leg
            lengths and body weights, from ``(0, 0)``, increasing in both, reaching 0.1; ``K``
            scales them to their secant stiffness at 10 % compression (the table's own
            ``F(0.1) / 0.1`` is the table as given).

    Returns:
        A dict with ``vx``, ``vy``, ``alpha_rad``, ``k_star``, ``t_star`` (dimensionless),
        ``k_tilde`` (approximation (22)), ``k_tilde_star`` (24), ``t_c_tilde`` (19) (these
        are ``None`` where undefined, i.e. ``theta_d <= alpha``), ``lift_off_vx``,
        ``lift_off_vy`` (the lift-off velocity at ``K*``), ``max_compression`` (units of
        ``l0``) and ``iterations`` (stance integrations).

    Raises:
        ValueError: a bad argument, or no symmetric stance exists for this touchdown.

    Example:
        >>> r = hopsim.solve(1.60, 0.245, 0.50)   # the paper's section 4 example
        >>> round(r["k_star"], 4), round(r["t_star"], 4)
        (15.4936, 0.6216)
    """
    return _hopsim.solve(
        _number("vx", vx),
        _number("vy", vy),
        _number("alpha", alpha),
        _text("dynamics", dynamics),
        *_law(law, knee_rest_deg, force_table),
    )


def _law(law: Any, knee_rest_deg: Any, force_table: Any = None):
    """The compiled module's ``law``, ``knee_rest_deg`` and ``force_table`` arguments."""
    knee = None if knee_rest_deg is None else _number("knee_rest_deg", knee_rest_deg)
    table = None
    if force_table is not None:
        t = _array("force_table", force_table, "(compression, force) points")
        if t.ndim != 2 or t.shape[1] != 2:
            raise ValueError(
                f"force_table: expected (compression, force) pairs, shape (n, 2), got {t.shape}"
            )
        table = [(float(c), float(f)) for c, f in t]
    return _text("law", law), knee, table


def _map(y, K, alpha, energy, dynamics, law, knee_rest_deg, force_table):
    ys = _array("y", y, "apex heights (units of l0)")
    values, codes = _hopsim.apex_map(
        ys.ravel(),
        _number("K", K),
        _number("alpha", alpha),
        _number("energy", energy),
        _text("dynamics", dynamics),
        *_law(law, knee_rest_deg, force_table),
    )
    return values.reshape(ys.shape), codes.reshape(ys.shape)


def apex_map(
    y: Any,
    *,
    K: float,
    alpha: float,
    energy: float,
    dynamics: str = "numerical",
    law: str = "linear",
    knee_rest_deg: Optional[float] = None,
    force_table: Optional[Any] = None,
) -> Union[np.ndarray, float]:
    """The apex return map ``P_e(y)``: the next apex height from an apex at height ``y``.

    The runner starts at an apex of height ``y`` on the energy level ``energy`` (so with
    forward speed ``sqrt(2 (energy - y))``), falls to touchdown with its leg at ``alpha``,
    goes through one stance with stiffness ``K`` and rises to the next apex; ``P_e(y)`` is
    that apex's height. ``P_e`` is defined on ``(cos(alpha), energy)`` at most. The points are
    computed in parallel with the interpreter lock released.

    Args:
        y: apex heights (units of ``l0``): a number or an array of any shape.
        K: dimensionless leg stiffness ``K = k l0 / (m g)`` (> 0).
        alpha: angle of attack in radians from the vertical, in (0, pi/2).
        energy: system energy ``e = y + v^2 / 2`` (units of ``m g l0``).
        dynamics: the stance model, one of :data:`DYNAMICS`.
        law, knee_rest_deg, force_table: the leg force law and its parameters, as in
            :func:`solve`.

    Returns:
        ``P_e(y)`` as a float array of the shape of ``y`` (a float for a number), NaN where
        the step fails; :func:`apex_map_failures` tells why.

    Raises:
        ValueError: a bad argument (``y`` not finite, ``K`` not positive, ...).

    Example:
        >>> y = np.linspace(0.93, 1.3, 10_000)   # Seyfarth et al. (2002): 20 kN/m, 68 deg
        >>> p = hopsim.apex_map(y, K=25.484, alpha=0.384, energy=2.274)
        >>> p.shape, round(hopsim.apex_map(1.0, K=25.484, alpha=0.384, energy=2.274), 4)
        ((10000,), 0.9558)
    """
    values, _ = _map(y, K, alpha, energy, dynamics, law, knee_rest_deg, force_table)
    return float(values) if values.ndim == 0 else values


def apex_map_failures(
    y: Any,
    *,
    K: float,
    alpha: float,
    energy: float,
    dynamics: str = "numerical",
    law: str = "linear",
    knee_rest_deg: Optional[float] = None,
    force_table: Optional[Any] = None,
) -> Union[np.ndarray, str]:
    """Why the apex return map ``P_e(y)`` is undefined at each apex height of ``y``.

    Takes the arguments of :func:`apex_map` and computes the same steps.

    Returns:
        A str array of the shape of ``y`` (a str for a number): ``""`` where ``P_e(y)`` is
        defined, else the failure's name (one of :data:`FAILURES`): ``stumble`` (the apex is
        not above the touchdown height ``cos(alpha)``), ``bounce_backwards`` (no forward speed
        at lift-off, or ``y >= energy``), ``no_flight``, ``fall``, ``no_lift_off``,
        ``integration_failed``, or for other legs ``knee_folded`` and ``beyond_force_table``.

    Example:
        >>> hopsim.apex_map_failures([0.9, 1.0], K=25.484, alpha=0.384, energy=2.274)
        array(['stumble', ''], dtype='<U18')
    """
    _, codes = _map(y, K, alpha, energy, dynamics, law, knee_rest_deg, force_table)
    names = _FAILURE_NAMES[codes]
    return str(names) if names.ndim == 0 else names


def fixed_points(
    *,
    K: float,
    alpha: float,
    energy: float,
    dynamics: str = "numerical",
    law: str = "linear",
    knee_rest_deg: Optional[float] = None,
    force_table: Optional[Any] = None,
) -> List[Dict[str, Any]]:
    """The fixed points ``y* = P_e(y*)`` of the apex return map and their stability.

    Scans 64 points of the admissible range ``(cos(alpha), energy)`` for sign changes of
    ``P_e(y) - y``, refines each by Brent's method and takes the slope ``P_e'(y*)`` by
    Richardson-extrapolated central differences (the default search of ``hopsim
    fixed-points``). The interpreter lock is released during the search.

    Args:
        K: dimensionless leg stiffness (> 0).
        alpha: angle of attack in radians from the vertical, in (0, pi/2).
        energy: system energy (units of ``m g l0``).
        dynamics: the stance model, one of :data:`DYNAMICS`.
        law, knee_rest_deg, force_table: the leg force law and its parameters, as in
            :func:`solve`.

    Returns:
        A list, in increasing height, of dicts with ``apex_height`` (units of ``l0``),
        ``slope`` (``P_e'(y*)``), ``slope_error`` (an error estimate of the slope),
        ``stable`` (``|slope| < 1``), ``loss_of_stability`` (``None``, ``"saddle-node (slope
        through +1)"`` or ``"flip (slope through -1)"``) and ``residual`` (``P_e(y*) - y*``).

    Example:
        >>> fps = hopsim.fixed_points(K=25.484, alpha=0.384, energy=2.274)
        >>> [(round(p["apex_height"], 3), p["stable"]) for p in fps]
        [(0.94, True), (1.337, False)]
    """
    return _hopsim.fixed_points(
        _number("K", K),
        _number("alpha", alpha),
        _number("energy", energy),
        _text("dynamics", dynamics),
        *_law(law, knee_rest_deg, force_table),
    )


def stability(
    *,
    K: Any,
    alpha: Any,
    start_height: float,
    start_speed: float,
    steps: int = 24,
    criterion: str = "steps",
    dynamics: str = "numerical",
    law: str = "linear",
    knee_rest_deg: Optional[float] = None,
    force_table: Optional[Any] = None,
) -> Dict[str, Any]:
    """A stability chart: every (angle of attack, stiffness) cell of a grid, from one apex.

    Each cell runs the map from the start apex (height ``start_height``, forward speed
    ``start_speed``; their energy is the system energy of every cell) and, by ``criterion``:
    ``"steps"`` counts the apex-to-apex steps survived, at most ``steps`` (the criterion of
    Seyfarth et al. 2002: stable when all are survived); ``"fixed-points"`` looks for a stable
    fixed point of ``P_e`` (32 scan points per cell); ``"both"`` does both and judges by the
    fixed points. As ``hopsim stability``, in parallel with the interpreter lock released.

    Args:
        K: 1-D array of dimensionless stiffnesses (the columns).
        alpha: 1-D array of angles of attack, radians from the vertical (the rows).
        start_height: apex height of the start (units of ``l0``).
        start_speed: forward speed at the start apex (Froude number).
        steps: steps a run must survive (1 to 10000).
        criterion: one of :data:`CRITERIA`. Every criterion gives the arrays of its own
            measure too, named as the columns of ``hopsim stability --criterion ...``
            (``basin_fraction``, ``min_stable_speed_m_s``, ``full_state_spectral_radius``,
            ``max_step_down_m``, ...), for a leg of 1 m at standard gravity (so lengths in m
            are in units of ``l0``; speeds in m/s are ``sqrt(9.80665 m/s^2 * 1 m)`` times the
            Froude speed), and ``stable_mask`` by its own rule.
        dynamics: the stance model, one of :data:`DYNAMICS`.
        law, knee_rest_deg, force_table: the leg force law and its parameters, as in
            :func:`solve`.

    Returns:
        A dict of arrays of shape ``(len(alpha), len(K))`` (row ``i`` is ``alpha[i]``, column
        ``j`` is ``K[j]``, ready for ``imshow(..., origin="lower")``):

        - with steps (``"steps"``, ``"both"``): ``steps`` (int, survived steps),
          ``survived`` (bool), ``failure`` (str: the failure that ended the run, ``""`` if
          none);
        - with fixed points (``"fixed-points"``, ``"both"``): ``stable`` (bool: a stable
          fixed point exists), ``stable_apex_height`` (the stable fixed point nearest to the
          start height, NaN where none), ``slope`` (its slope, NaN where none),
          ``fixed_points`` (int, how many);
        - always: ``stable_mask`` (bool: the stable region by the criterion's rule, as the
          ``in_stable_region`` column of ``hopsim stability``);

        and ``K``, ``alpha`` (the axes), ``energy`` (the system energy), ``criterion`` and
        ``rule`` (the stable rule in words).

    Example:
        >>> K = np.linspace(10, 60, 201); alpha = np.linspace(0.17, 0.7, 201)
        >>> chart = hopsim.stability(K=K, alpha=alpha, start_height=1.0, start_speed=1.596)
        >>> chart["steps"].shape
        (201, 201)
    """
    ks = _axis("K", K, "dimensionless stiffnesses")
    alphas = _axis("alpha", alpha, "angles of attack (rad from the vertical)")
    if isinstance(steps, (bool, np.bool_)):
        raise ValueError(f"steps: expected an integer in 1..=10000, got {steps!r}")
    try:
        n = operator.index(steps)
    except TypeError:
        raise ValueError(f"steps: expected an integer in 1..=10000, got {steps!r}") from None
    if not 1 <= n <= 10000:
        raise ValueError(f"steps: expected an integer in 1..=10000, got {n}")
    out = _hopsim.stability(
        ks,
        alphas,
        _number("start_height", start_height),
        _number("start_speed", start_speed),
        n,
        _text("criterion", criterion),
        _text("dynamics", dynamics),
        *_law(law, knee_rest_deg, force_table),
    )
    if "failure_code" in out:
        out["failure"] = _FAILURE_NAMES[out.pop("failure_code")]
    out["K"] = ks.copy()
    out["alpha"] = alphas.copy()
    return out


def _steps(name: str, steps: Any, most: int) -> int:
    """``steps`` as an int in ``1..=most``, or a ValueError naming the argument."""
    message = f"{name}: expected an integer in 1..={most}, got {steps!r}"
    if isinstance(steps, (bool, np.bool_)):
        raise ValueError(message)
    try:
        n = operator.index(steps)
    except TypeError:
        raise ValueError(message) from None
    if not 1 <= n <= most:
        raise ValueError(f"{name}: expected an integer in 1..={most}, got {n}")
    return n


def bipedal_fixed_points(
    K: float,
    alpha: float,
    energy: float,
    *,
    law: str = "linear",
    knee_rest_deg: Optional[float] = None,
    force_table: Optional[Any] = None,
) -> List[Dict[str, Any]]:
    """The periodic gaits of the bipedal spring-mass model (Geyer, Seyfarth & Blickhan 2006).

    A point mass on two massless legs of the same law, stiffness ``K`` and rest length ``l0``:
    the swing leg lands at the angle of attack ``alpha`` when the body, moving down, reaches
    the height ``cos(alpha)``; a leg takes off when it regains its rest length. Walking,
    grounded running and running are fixed points of its return map. The search (the
    library's default, ``hopsim_analysis::bipedal::fixed_points``) scans the symmetric states
    ``(y, 0)`` of the vertical leg orientation (VLO: the single-support leg vertical) on the
    energy level from 0.7 to 1 leg length, refines each sign change by Newton's method and
    takes the Jacobian of the map by central differences, the model integrated at tolerance
    1e-12. A walking or grounded-running gait is given at the VLO; a running gait at the apex
    of its flight, where the map of ``(height, forward speed)`` keeps the energy, so that one
    eigenvalue is 1 (*neutral*, left out of the stability). The interpreter lock is released
    during the search.

    Args:
        K: dimensionless stiffness of each leg, ``K = k l0 / (m g)`` (> 0).
        alpha: angle of attack in radians from the vertical, in (0, pi/2) (``alpha0 = 90 deg -
            alpha`` from the horizontal).
        energy: system energy (units of ``m g l0``, > 0): ``y + v^2 / 2`` plus the energy of
            the compressed legs.
        law: the legs' force law: ``"linear"``, ``"segmented"`` or ``"table"`` (the lossy
            laws of :data:`LAWS` are refused: the model's legs are elastic).
        knee_rest_deg, force_table: the law's parameters, as in :func:`solve`.

    Returns:
        A list, in increasing VLO height, of dicts with

        - ``section`` (``"vlo"`` or ``"apex"``), ``height``, ``vertical_speed`` (0 at an apex),
          ``forward_speed``: the gait's state on its section; ``vlo``: its VLO state
          ``[height, vertical_speed]``;
        - ``jacobian`` (2 x 2 nested lists, in the section's state) and ``eigenvalues``
          (``[[re, im], [re, im]]``, largest modulus first), ``neutral`` (the index of the
          neutral eigenvalue, or ``None``), ``spectral_radius`` (the largest modulus of the
          others), ``stable`` (``spectral_radius < 1``);
        - ``gait`` (one of :data:`GAITS`), ``step_length`` (foot to foot, units of ``l0``),
          ``step_time``, ``single_support``, ``double_support``, ``flight`` (durations per
          step, units of ``sqrt(l0/g)``), ``mean_speed`` (Froude number), ``peak_force``
          (body weights: the largest leg force, its peak located inside the integrator's
          steps) and ``residual`` (``|N(x) - x|``).

    Raises:
        ValueError: a bad argument (``K`` not positive, ``alpha`` outside (0, pi/2), a lossy
            law, ...).

    Example:
        >>> K, alpha, e = 14000 / (80 * 9.81), np.radians(20), 820 / (80 * 9.81)
        >>> [(p["gait"], round(p["height"], 4), p["stable"])
        ...  for p in hopsim.bipedal_fixed_points(K, alpha, e)]
        [('walking', 0.9792, True)]
    """
    return _hopsim.bipedal_fixed_points(
        _number("K", K),
        _number("alpha", alpha),
        _number("energy", energy),
        *_law(law, knee_rest_deg, force_table),
    )


def bipedal_simulate(
    K: float,
    alpha: float,
    steps: int,
    *,
    start: str = "vlo",
    height: float,
    speed: float,
    vertical_speed: float = 0.0,
    sample_interval: Optional[float] = None,
    law: str = "linear",
    knee_rest_deg: Optional[float] = None,
    force_table: Optional[Any] = None,
) -> Dict[str, Any]:
    """Runs the bipedal spring-mass model for ``steps`` steps, each to the next vertical leg
    orientation (VLO), from a VLO or an apex.

    The model of :func:`bipedal_fixed_points`, integrated at tolerance 1e-10. A step that
    fails (the body falls, stumbles, reverses, ...) ends the run and is reported by its
    failure name, not raised. The interpreter lock is released during the run.

    Args:
        K: dimensionless stiffness of each leg (> 0).
        alpha: angle of attack in radians from the vertical, in (0, pi/2).
        steps: steps to take, 1 to 100000.
        start: ``"vlo"``: at the VLO on leg 0 (its foot at ``x = 0``, leg 1 swinging) at
            ``height`` (in (0, 1]) with forward speed ``speed`` and vertical speed
            ``vertical_speed``; ``"apex"``: at the apex of a flight at ``height`` with forward
            speed ``speed`` (``vertical_speed`` must be 0), leg 0 to land first.
        height: start height (units of ``l0``).
        speed: start forward speed (Froude number, > 0).
        vertical_speed: start vertical speed at a VLO (Froude number, up is positive).
        sample_interval: sample the trajectory every ``sample_interval`` (units of
            ``sqrt(l0/g)``), or ``None`` for no trajectory. A run may have at most 2,000,000
            samples (as ``hopsim run``); more raise ValueError before the samples are taken.
        law, knee_rest_deg, force_table: the legs' force law and its parameters, as in
            :func:`bipedal_fixed_points`.

    Returns:
        A dict with

        - ``steps``: a dict of arrays, one value per step taken: ``step`` (1-based),
          ``gait`` (str array, one of :data:`GAITS`), ``t_start``, ``t_end``,
          ``single_support``, ``double_support``, ``flight`` (durations), ``touchdowns``,
          ``step_length`` (foot to foot, NaN before the second foot), ``distance`` (of the
          body), ``mean_speed``, ``peak_force_0``, ``peak_force_1`` (each leg's largest
          force, body weights, and ``peak_vertical_force``, the ground's: each peak located
          inside the integrator's steps), ``vlo_height``,
          ``vlo_vertical_speed``, ``vlo_forward_speed``, ``vlo_force`` (the step's end, at
          the VLO), ``apex_height``, ``apex_forward_speed`` (the step's flight apex, NaN
          without flight) and ``energy_drift`` (``|e_end - e_start| / e_start``);
        - ``outcome``: ``"completed"`` or the failure's name (one of :data:`FAILURES`),
          ``failed_step`` (the 1-based step that failed, or ``None``), ``steps_completed``,
          ``energy`` (the start's energy) and ``max_energy_drift``;
        - with ``sample_interval``, ``trajectory``: a dict of arrays ``t``, ``x``, ``y``,
          ``vx``, ``vy`` (the body), ``phase`` (str array: ``flight``, ``single_support``,
          ``double_support``), ``force_0``, ``force_1`` (each leg's force, body weights),
          ``grf_x``, ``grf_y`` (the ground reaction force on the body) and ``foot_0``,
          ``foot_1`` (each foot's position on the ground, NaN while the leg swings).

    Raises:
        ValueError: a bad argument, or a trajectory over the sample limit.

    Example:
        >>> K, alpha = 14000 / (80 * 9.81), np.radians(20)
        >>> run = hopsim.bipedal_simulate(K, alpha, 10, height=0.97919, speed=0.35157,
        ...                               sample_interval=0.01)
        >>> run["outcome"], run["steps"]["gait"][:2].tolist(), len(run["trajectory"]["t"])
        ('completed', ['walking', 'walking'], 1315)
        >>> round(float(run["steps"]["vlo_height"][-1]), 4), run["max_energy_drift"] < 1e-9
        (0.9792, True)
    """
    out = _hopsim.bipedal_simulate(
        _number("K", K),
        _number("alpha", alpha),
        _steps("steps", steps, 100_000),
        _text("start", start),
        _number("height", height),
        _number("speed", speed),
        _number("vertical_speed", vertical_speed),
        None if sample_interval is None else _number("sample_interval", sample_interval),
        *_law(law, knee_rest_deg, force_table),
    )
    out["steps"] = _columns(out["steps"])
    if "trajectory" in out:
        out["trajectory"] = _columns(out["trajectory"])
    return out


def bipedal_stability(
    K: Any,
    alpha: Any,
    energy: float,
    *,
    law: str = "linear",
    knee_rest_deg: Optional[float] = None,
    force_table: Optional[Any] = None,
) -> Dict[str, Any]:
    """A chart of the bipedal model's periodic gaits over a grid of stiffness x angle of attack.

    Each cell is the search of :func:`bipedal_fixed_points` at the energy ``energy``, run in
    parallel with the interpreter lock released (``hopsim_analysis::bipedal::chart``); the
    cell describes the gait of least spectral radius (the stable one, if one is).

    Args:
        K: 1-D array of dimensionless leg stiffnesses (the columns).
        alpha: 1-D array of angles of attack, radians from the vertical (the rows).
        energy: system energy (units of ``m g l0``, > 0).
        law, knee_rest_deg, force_table: the legs' force law and its parameters, as in
            :func:`bipedal_fixed_points`.

    Returns:
        A dict of arrays of shape ``(len(alpha), len(K))`` (row ``i`` is ``alpha[i]``, column
        ``j`` is ``K[j]``): ``stable`` (bool: a stable gait exists), ``gait`` (str: the gait
        of the least unstable fixed point, ``""`` where there is none), ``spectral_radius``,
        ``mean_speed``, ``step_length`` (of that gait; NaN where none) and ``fixed_points``
        (int: the gaits found); and ``K``, ``alpha`` (the axes) and ``energy``.

    Raises:
        ValueError: a bad argument, or a grid of more than 1,000,000 cells.

    Example:
        >>> chart = hopsim.bipedal_stability([14000 / (80 * 9.81)], [np.radians(20)],
        ...                                  820 / (80 * 9.81))
        >>> chart["stable"], chart["gait"]
        (array([[ True]]), array([['walking']], dtype='<U16'))
    """
    ks = _axis("K", K, "dimensionless stiffnesses")
    alphas = _axis("alpha", alpha, "angles of attack (rad from the vertical)")
    out = _hopsim.bipedal_stability(
        ks, alphas, _number("energy", energy), *_law(law, knee_rest_deg, force_table)
    )
    out["gait"] = _GAIT_NAMES[out.pop("gait_code")]
    out["K"] = ks.copy()
    out["alpha"] = alphas.copy()
    return out


def _scenario_args(scenario: Any, source: Optional[str]) -> Dict[str, Any]:
    """The compiled module's ``path``/``text``/``source`` arguments for a scenario."""
    if isinstance(scenario, Mapping):
        return {"text": to_toml(scenario), "source": source or "<dict>"}
    if isinstance(scenario, os.PathLike):
        return {"path": os.fspath(scenario)}
    if isinstance(scenario, str):
        looks_like_text = "\n" in scenario or ("=" in scenario and not os.path.exists(scenario))
        if looks_like_text:
            return {"text": scenario, "source": source or "<string>"}
        return {"path": scenario}
    raise ValueError(
        f"scenario: expected a path, TOML text or a dict, got {type(scenario).__name__}"
    )


def _columns(table: Dict[str, Any]) -> Dict[str, np.ndarray]:
    """Text columns (lists) as str arrays; the numeric ones are arrays already."""
    return {k: (np.array(v, dtype=str) if isinstance(v, list) else v) for k, v in table.items()}


def simulate(
    scenario: ScenarioLike, *, dynamics: Optional[str] = None, source: Optional[str] = None
) -> Dict[str, Any]:
    """Runs a scenario: its consecutive hops from its start state, as ``hopsim run`` does.

    Args:
        scenario: a path to a TOML scenario file (str or ``os.PathLike``), TOML text (a str
            with a newline or an ``=``), or a dict with the structure of the TOML file
            (``{"body": {"mass_kg": 80.0, ...}, "leg": {...}, "start": {...}, ...}``), which is
            written as TOML (see :func:`to_toml`) and read like a file.
        dynamics: the stance model (one of :data:`DYNAMICS`), overriding the scenario's
            ``simulation.dynamics``.
        source: for TOML text or a dict, the file name used in error messages and as the
            default scenario name (default ``"<string>"`` or ``"<dict>"``).

    Returns:
        A dict with

        - ``summary``: the content of ``summary.json`` (scenario, dynamics, body, ``K``,
          ``k_kn_per_m``, ``alpha_rad``, ``alpha0_deg``, start apex, ``outcome``
          (``"completed"`` or the failure's name), ``failed_step``, ``steps_completed``, ...
          and ``steps``, the rows of ``steps.csv`` as dicts), SI units;
        - ``steps``: the columns of ``steps.csv`` as numpy arrays (``step``,
          ``apex_height_m``, ``contact_time_s``, ...; NaN where a value is empty);
        - ``trajectory``: the columns of ``trajectory.csv`` (``t_s``, ``x_m``, ``y_m``, ...,
          ``phase`` as a str array).

    Raises:
        ValueError: the scenario cannot be read or is invalid (the message names the file,
            the key and what was expected), or its symmetric stiffness has no solution.

    Example:
        >>> run = hopsim.simulate("scenarios/seyfarth2002.toml")
        >>> run["summary"]["outcome"], round(float(run["steps"]["apex_height_m"][-1]), 4)
        ('completed', 0.9403)
    """
    args = _scenario_args(scenario, source)
    if dynamics is not None:
        args["dynamics"] = _text("dynamics", dynamics)
    out = _hopsim.simulate(**args)
    out["steps"] = _columns(out["steps"])
    out["trajectory"] = _columns(out["trajectory"])
    return out


def load_scenario(
    scenario: ScenarioLike, *, dynamics: Optional[str] = None, source: Optional[str] = None
) -> Dict[str, Any]:
    """Reads and validates a scenario and returns its resolved setting.

    Takes the arguments of :func:`simulate`. A symmetric stiffness (``leg.stiffness =
    "symmetric"``) is solved with the scenario's dynamics or ``dynamics``.

    Returns:
        A dict with ``name``, ``description``, ``source``, ``body`` (``mass_kg``,
        ``leg_length_m``, ``gravity_m_s2``), ``K`` (dimensionless), ``k_kn_per_m``,
        ``stiffness_source``, ``alpha_rad`` (from the vertical), ``alpha0_deg`` (from the
        horizontal), ``start`` (the start keys as given), ``start_apex_height``,
        ``start_apex_speed`` (dimensionless; also ``_m`` and ``_m_s``), ``touchdown_vx``,
        ``touchdown_vy`` (Froude numbers), ``energy`` (dimensionless) and ``energy_j``,
        ``steps``, ``dynamics``, ``integrator``, ``rtol``, ``atol``, ``max_stance_time``,
        ``sample_rate_hz``, ``plots``, ``stability`` (``None``, or the grid of its
        ``[stability]`` table: ``K``, ``alpha_rad``, ``k_kn_per_m``, ``alpha0_deg`` arrays,
        ``steps``, ``criterion``), ``law`` (the leg force law, one of :data:`LAWS`) and
        ``knee_rest_deg`` (the segmented leg's, else ``None``). ``K``, ``alpha_rad`` and ``energy`` are the arguments of
        :func:`apex_map` and :func:`fixed_points`; ``start_apex_height`` and
        ``start_apex_speed`` those of :func:`stability`.

    Raises:
        ValueError: as :func:`simulate`.

    Example:
        >>> s = hopsim.load_scenario("scenarios/seyfarth2002.toml")
        >>> round(s["K"], 3), s["alpha0_deg"], round(s["energy"], 4)
        (25.484, 68.0, 2.2742)
        >>> fps = hopsim.fixed_points(K=s["K"], alpha=s["alpha_rad"], energy=s["energy"])
    """
    args = _scenario_args(scenario, source)
    if dynamics is not None:
        args["dynamics"] = _text("dynamics", dynamics)
    out = _hopsim.load_scenario(**args)
    grid = out.get("stability")
    if grid is not None:
        for k in ("K", "alpha_rad", "k_kn_per_m", "alpha0_deg"):
            grid[k] = np.asarray(grid[k], dtype=np.float64)
    return out


def _scaled(value: Any, op) -> Any:
    """``op(value)`` for a number (a float) or an array (an array)."""
    if value is None:
        return None
    a = _array("value", value, "numbers")
    r = op(a)
    return float(r) if np.ndim(r) == 0 else r


def dimensionless(
    *,
    mass_kg: float,
    leg_length_m: float,
    k_n_per_m: Any = None,
    speed_m_s: Any = None,
    height_m: Any = None,
    time_s: Any = None,
    energy_j: Any = None,
    force_n: Any = None,
    gravity_m_s2: float = 9.81,
) -> Dict[str, Any]:
    """Physical values of a body to the model's dimensionless units.

    The units (as ``hopsim::model::Body``): lengths in ``l0``, time in ``sqrt(l0 / g)``,
    speeds in ``sqrt(g l0)`` (Froude numbers), forces in ``m g``, energies in ``m g l0``, and
    the stiffness ``K = k l0 / (m g)``.

    Args:
        mass_kg: body mass ``m`` (kg).
        leg_length_m: leg rest length ``l0`` (m).
        k_n_per_m: leg stiffness ``k`` (N/m; 20 kN/m is ``20e3``).
        speed_m_s: a speed (m/s).
        height_m: a height or length (m).
        time_s: a time (s).
        energy_j: an energy (J).
        force_n: a force (N).
        gravity_m_s2: gravitational acceleration ``g`` (m/s^2).

    Each of the values may be a number or an array; only those given are converted.

    Returns:
        A dict with, for each value given, ``K``, ``speed``, ``height``, ``time``, ``energy``
        or ``force``.

    Example:
        >>> hopsim.dimensionless(mass_kg=80, leg_length_m=1, k_n_per_m=20e3, speed_m_s=5)
        {'K': 25.4841997961264, 'speed': 1.5963771420352522}
    """
    s = _hopsim.body_scales(
        _number("mass_kg", mass_kg),
        _number("leg_length_m", leg_length_m),
        _number("gravity_m_s2", gravity_m_s2),
    )
    out = {
        "K": _scaled(k_n_per_m, lambda k: k * s["length_m"] / s["force_n"]),
        "speed": _scaled(speed_m_s, lambda v: v / s["speed_m_s"]),
        "height": _scaled(height_m, lambda h: h / s["length_m"]),
        "time": _scaled(time_s, lambda t: t / s["time_s"]),
        "energy": _scaled(energy_j, lambda e: e / s["energy_j"]),
        "force": _scaled(force_n, lambda f: f / s["force_n"]),
    }
    return {k: v for k, v in out.items() if v is not None}


def si(
    *,
    mass_kg: float,
    leg_length_m: float,
    K: Any = None,
    speed: Any = None,
    height: Any = None,
    time: Any = None,
    energy: Any = None,
    force: Any = None,
    gravity_m_s2: float = 9.81,
) -> Dict[str, Any]:
    """Dimensionless values of the model to physical units of a body: the inverse of
    :func:`dimensionless`.

    Args:
        mass_kg: body mass ``m`` (kg).
        leg_length_m: leg rest length ``l0`` (m).
        K: dimensionless stiffness ``K = k l0 / (m g)``.
        speed: a Froude number (units of ``sqrt(g l0)``).
        height: a height or length (units of ``l0``).
        time: a time (units of ``sqrt(l0 / g)``).
        energy: an energy (units of ``m g l0``).
        force: a force (units of ``m g``, body weights).
        gravity_m_s2: gravitational acceleration ``g`` (m/s^2).

    Each of the values may be a number or an array; only those given are converted.

    Returns:
        A dict with, for each value given, ``k_n_per_m`` and ``k_kn_per_m``, ``speed_m_s``,
        ``height_m``, ``time_s``, ``energy_j`` or ``force_n``.

    Example:
        >>> hopsim.si(mass_kg=80, leg_length_m=1, K=25.4841997961264)["k_kn_per_m"]
        20.0
    """
    s = _hopsim.body_scales(
        _number("mass_kg", mass_kg),
        _number("leg_length_m", leg_length_m),
        _number("gravity_m_s2", gravity_m_s2),
    )
    k = _scaled(K, lambda k: k * s["force_n"] / s["length_m"])
    out = {
        "k_n_per_m": k,
        "k_kn_per_m": None if k is None else _scaled(k, lambda k: k / 1000.0),
        "speed_m_s": _scaled(speed, lambda v: v * s["speed_m_s"]),
        "height_m": _scaled(height, lambda h: h * s["length_m"]),
        "time_s": _scaled(time, lambda t: t * s["time_s"]),
        "energy_j": _scaled(energy, lambda e: e * s["energy_j"]),
        "force_n": _scaled(force, lambda f: f * s["force_n"]),
    }
    return {k: v for k, v in out.items() if v is not None}


_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _toml_key(key: Any) -> str:
    if not isinstance(key, str):
        raise ValueError(f"scenario: expected str keys, got {key!r}")
    return key if _BARE_KEY.match(key) else _toml_string(key)


def _toml_string(s: str) -> str:
    out = ['"']
    for ch in s:
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04X}")
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def _toml_value(path: str, v: Any) -> str:
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        x = float(v)
        if math.isnan(x):
            return "nan"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        return repr(x)
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(path, x) for x in v) + "]"
    raise ValueError(
        f"scenario: {path}: cannot write a value of type {type(v).__name__} as TOML "
        "(expected a number, bool, str, list or dict)"
    )


def to_toml(scenario: Mapping) -> str:
    """A dict of scenario tables as TOML text, as :func:`simulate` reads a dict.

    Top-level keys with plain values come first, then one ``[table]`` per nested dict (and
    ``[table.sub]`` for deeper ones). Values may be numbers, bools, strings and lists of them.

    Example:
        >>> print(hopsim.to_toml({"name": "x", "body": {"mass_kg": 80.0}}))
        name = "x"
        <BLANKLINE>
        [body]
        mass_kg = 80.0
        <BLANKLINE>
    """
    lines: List[str] = []

    def table(prefix: str, d: Mapping) -> None:
        plain = [(k, v) for k, v in d.items() if not isinstance(v, Mapping)]
        nested = [(k, v) for k, v in d.items() if isinstance(v, Mapping)]
        if prefix and (plain or not nested):
            if lines:
                lines.append("")
            lines.append(f"[{prefix}]")
        for k, v in plain:
            key = _toml_key(k)
            lines.append(f"{key} = {_toml_value(f'{prefix}.{k}' if prefix else k, v)}")
        for k, v in nested:
            key = _toml_key(k)
            table(f"{prefix}.{key}" if prefix else key, v)

    if not isinstance(scenario, Mapping):
        raise ValueError(f"scenario: expected a dict, got {type(scenario).__name__}")
    table("", scenario)
    return "\n".join(lines) + "\n"
