"""Stubs of the Rust extension module ``flexarm._native`` (crates/flex-py)."""

from typing import Any, Dict

import numpy as np
from numpy.typing import NDArray

__all__ = ["simulate_json", "simulate_toml", "shapes", "__version__"]

__version__: str

def simulate_json(text: str) -> Dict[str, Any]:
    """Run a scenario written as JSON; raise ScenarioError or SimulationError."""

def simulate_toml(text: str) -> Dict[str, Any]:
    """Run a scenario written as TOML; raise ScenarioError or SimulationError."""

def shapes(scenario_json: str, q: NDArray[np.float64],
           points_per_link: int = 21) -> Dict[str, Any]:
    """The link centerlines of the scenario's plant at each row of ``q``: ``points``
    (samples × links × points × 2, m) and ``motor_direction`` (samples × links, rad, or None)."""
