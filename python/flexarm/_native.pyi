"""Stubs of the Rust extension module ``flexarm._native`` (crates/flex-py)."""

from typing import Any, Dict, List, Optional, Tuple

import numpy as np
from typing_extensions import disjoint_base, final
from numpy.typing import NDArray

__all__ = ["Simulator", "simulate_json", "simulate_toml", "shapes", "__version__"]

__version__: str

def simulate_json(text: str) -> Dict[str, Any]:
    """Run a scenario written as JSON; raise ScenarioError or SimulationError."""

def simulate_toml(text: str) -> Dict[str, Any]:
    """Run a scenario written as TOML; raise ScenarioError or SimulationError."""

def shapes(scenario_json: str, q: NDArray[np.float64],
           points_per_link: int = 21) -> Dict[str, Any]:
    """The link centerlines of the scenario's plant at each row of ``q``: ``points``
    (samples × links × points × 2, m) and ``motor_direction`` (samples × links, rad, or None)."""

@final
@disjoint_base
class Simulator:
    """A scenario (JSON text) stepped one control period at a time."""

    def __new__(cls, json: str) -> "Simulator": ...
    def reset(self) -> None: ...
    def step(self, n: int) -> int: ...
    def step_with(self, u: List[float]) -> bool: ...
    def time_s(self) -> float: ...
    def q(self) -> NDArray[np.float64]: ...
    def qd(self) -> NDArray[np.float64]: ...
    def output(self) -> NDArray[np.float64]: ...
    def sensors(self) -> Dict[str, NDArray[np.float64]]: ...
    def actuators(self) -> int: ...
    def coordinate_names(self) -> List[str]: ...
    def divergence(self) -> Optional[Tuple[float, str]]: ...
