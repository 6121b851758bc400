"""``flexarm.Simulator``: a scenario stepped from Python one control period at a time.

The MuJoCo ``MjData`` / ``mj_step`` habit: build it from a scenario (a dict, a path or a
shipped name, as :func:`flexarm.simulate`), then

- ``step(n)`` runs ``n`` periods of the scenario's own law (the GIL is released meanwhile);
  stepped one period at a time it gives the numbers ``simulate`` records, bit for bit;
- ``step(u=[...])`` drives the plant for one period with the torque ``u`` (N m per actuator)
  held instead of the law's — a Python controller, an RL agent, hardware in the loop; the
  scenario's ``disturbance`` is still added at the integrator's stage times;
- ``t``, ``q``, ``qd``, ``output`` and ``sensors()`` read the current sample (``sensors()``
  is what the scenario's law reads there, with the scenario's noise: the law stepped next
  reads the same values).

A run that diverges stops stepping: ``diverged`` turns True and ``diverged_at`` /
``diverged_reason`` say when and why; ``reset()`` starts again.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Union, cast

import numpy as np

from . import _native
from ._errors import ScenarioError


def _scenario_dict(scenario: Any) -> Dict[str, Any]:
    if isinstance(scenario, Mapping):
        return dict(scenario)
    if isinstance(scenario, (str, os.PathLike, Path)):
        from ._core import load_scenario

        return cast(Dict[str, Any], load_scenario(scenario))
    raise ScenarioError(
        f"scenario: expected a dict, a path or a shipped scenario name, got "
        f"{type(scenario).__name__}", "", f"expected a dict, a path or a name, got "
        f"{type(scenario).__name__}")


class Simulator:
    """A scenario stepped one control period at a time (see the module docs)."""

    def __init__(self, scenario: Union[Mapping[str, Any], str, "os.PathLike[str]"]) -> None:
        data = _scenario_dict(scenario)
        try:
            text = json.dumps(data, allow_nan=False)
        except (TypeError, ValueError) as e:
            raise ScenarioError(f"scenario: {e}", "", str(e)) from None
        self._sim = _native.Simulator(text)
        self.coordinate_names: List[str] = list(self._sim.coordinate_names())
        self.actuators: int = int(self._sim.actuators())

    def reset(self) -> None:
        """Back to the start state at t = 0 (law, noise and divergence reset)."""
        self._sim.reset()

    def step(self, n: int = 1, u: Optional[Sequence[float]] = None) -> int:
        """Run ``n`` periods of the scenario's law, or, with ``u``, ``n`` periods with the
        torque ``u`` held. Returns the periods done (fewer once the run diverges)."""
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
            raise ValueError(f"step: n must be an integer >= 0, got {n!r}")
        if u is None:
            return int(self._sim.step(int(n)))
        torque = [float(x) for x in np.asarray(u, dtype=np.float64).ravel()]
        done = 0
        for _ in range(int(n)):
            if not self._sim.step_with(torque):
                break
            done += 1
        return done

    @property
    def t(self) -> float:
        """Time of the current sample (s)."""
        return float(self._sim.time_s())

    @property
    def q(self) -> np.ndarray:
        """Coordinates now (named by ``coordinate_names``)."""
        return np.asarray(self._sim.q())

    @property
    def qd(self) -> np.ndarray:
        """Rates now."""
        return np.asarray(self._sim.qd())

    @property
    def output(self) -> np.ndarray:
        """The controlled output now (``Result.tip`` of the same scenario)."""
        return np.asarray(self._sim.output())

    def sensors(self) -> Dict[str, np.ndarray]:
        """The law's sensor readings at the current sample, by channel."""
        return {str(k): np.asarray(v) for k, v in self._sim.sensors().items()}

    @property
    def diverged(self) -> bool:
        """True once the run has diverged (it then stops stepping until ``reset``)."""
        return self._sim.divergence() is not None

    @property
    def diverged_at(self) -> Optional[float]:
        """Time of the last good sample of a diverged run."""
        d = self._sim.divergence()
        return None if d is None else float(d[0])

    @property
    def diverged_reason(self) -> Optional[str]:
        """Why the run diverged."""
        d = self._sim.divergence()
        return None if d is None else str(d[1])

    def __repr__(self) -> str:
        state = f"diverged at {self.diverged_at} s" if self.diverged else "running"
        return f"<flexarm.Simulator t={self.t:g} s, q {len(self.coordinate_names)} columns, {state}>"
