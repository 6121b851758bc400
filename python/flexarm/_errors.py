"""The one exception tree of flexarm.

``FlexarmError`` is the base; ``ScenarioError`` (also a ``ValueError``) is raised for a scenario
that cannot be run as written and carries the dotted ``path`` of the offending field;
``SimulationError`` for a run that failed (divergence is not an error: it is a result).
The Rust extension instantiates these classes, so they are defined once, here.
"""

from __future__ import annotations

from typing import Any, Tuple


class FlexarmError(Exception):
    """Base class of every error raised by flexarm."""


class ScenarioError(FlexarmError, ValueError):
    """The scenario is invalid; ``path`` names the field (``plant.links[1].length_m``)."""

    path: str
    message: str

    def __init__(self, text: str, path: str = "", message: str | None = None) -> None:
        super().__init__(text)
        self.path = path
        self.message = text if message is None else message

    def __reduce__(self) -> Tuple[Any, ...]:
        # Survive pickling (process pools, Dask workers) with path and message intact.
        return (type(self), (str(self), self.path, self.message))


class SimulationError(FlexarmError):
    """A valid scenario failed to run (an internal error, never divergence)."""
