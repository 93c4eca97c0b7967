"""Type stubs of the compiled module hopsim._hopsim (see hopsim/__init__.py for the documented
API, which calls these functions)."""

from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import numpy.typing as npt

DYNAMICS: List[str]
CRITERIA: List[str]
FAILURES: List[str]
LAWS: List[str]
GAITS: List[str]
VERSION: str

def solve(
    vx: float,
    vy: float,
    alpha: float,
    dynamics: str = "numerical",
    law: str = "linear",
    knee_rest_deg: Optional[float] = None,
    force_table: Optional[List[Tuple[float, float]]] = None,
) -> Dict[str, Any]: ...
def apex_map(
    y: npt.NDArray[np.float64],
    k: float,
    alpha: float,
    energy: float,
    dynamics: str = "numerical",
    law: str = "linear",
    knee_rest_deg: Optional[float] = None,
    force_table: Optional[List[Tuple[float, float]]] = None,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.uint8]]: ...
def fixed_points(
    k: float,
    alpha: float,
    energy: float,
    dynamics: str = "numerical",
    law: str = "linear",
    knee_rest_deg: Optional[float] = None,
    force_table: Optional[List[Tuple[float, float]]] = None,
) -> List[Dict[str, Any]]: ...
def stability(
    k: npt.NDArray[np.float64],
    alpha: npt.NDArray[np.float64],
    start_height: float,
    start_speed: float,
    steps: int = 24,
    criterion: str = "steps",
    dynamics: str = "numerical",
    law: str = "linear",
    knee_rest_deg: Optional[float] = None,
    force_table: Optional[List[Tuple[float, float]]] = None,
) -> Dict[str, Any]: ...
def simulate(
    path: Optional[str] = None,
    text: Optional[str] = None,
    source: str = "scenario.toml",
    dynamics: Optional[str] = None,
) -> Dict[str, Any]: ...
def load_scenario(
    path: Optional[str] = None,
    text: Optional[str] = None,
    source: str = "scenario.toml",
    dynamics: Optional[str] = None,
) -> Dict[str, Any]: ...
def body_scales(
    mass_kg: float, leg_length_m: float, gravity_m_s2: float = 9.81
) -> Dict[str, float]: ...
def bipedal_fixed_points(
    k: float,
    alpha: float,
    energy: float,
    law: str = "linear",
    knee_rest_deg: Optional[float] = None,
    force_table: Optional[List[Tuple[float, float]]] = None,
) -> List[Dict[str, Any]]: ...
def bipedal_simulate(
    k: float,
    alpha: float,
    steps: int,
    start: str,
    height: float,
    speed: float,
    vertical_speed: float = 0.0,
    sample_interval: Optional[float] = None,
    law: str = "linear",
    knee_rest_deg: Optional[float] = None,
    force_table: Optional[List[Tuple[float, float]]] = None,
) -> Dict[str, Any]: ...
def bipedal_stability(
    k: npt.NDArray[np.float64],
    alpha: npt.NDArray[np.float64],
    energy: float,
    law: str = "linear",
    knee_rest_deg: Optional[float] = None,
    force_table: Optional[List[Tuple[float, float]]] = None,
) -> Dict[str, Any]: ...
