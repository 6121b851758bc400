"""Stubs of the Rust extension module ``flexarm._native`` (crates/flex-py)."""

from typing import Any, Dict

__all__ = ["simulate_json", "simulate_toml", "__version__"]

__version__: str

def simulate_json(text: str) -> Dict[str, Any]:
    """Run a scenario written as JSON; raise ScenarioError or SimulationError."""

def simulate_toml(text: str) -> Dict[str, Any]:
    """Run a scenario written as TOML; raise ScenarioError or SimulationError."""
