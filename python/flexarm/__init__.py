"""flexarm — dynamics and control of flexible robot arms, from Python.

>>> import flexarm
>>> result = flexarm.simulate("scenarios/deluca_siciliano_pd.toml")   # doctest: +SKIP
>>> result.q.shape, result.metrics.max_error                           # doctest: +SKIP

The simulation runs in Rust (the ``flexarm`` crate) with the GIL released; results are numpy
arrays. See :func:`simulate`, :func:`simulate_many`, :func:`load_scenario`, :func:`plot` and
``python -m flexarm --help``.
"""

from __future__ import annotations

from . import _native
from ._core import Metrics, Result, Scenario, load_scenario, simulate, simulate_many
from ._errors import FlexarmError, ScenarioError, SimulationError
from .plotting import plot

__version__: str = _native.__version__

__all__ = [
    "FlexarmError",
    "Metrics",
    "Result",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "__version__",
    "load_scenario",
    "plot",
    "simulate",
    "simulate_many",
]
