"""Stubs of the Rust extension module ``flexarm._native`` (crates/flex-py)."""

from typing import Any, Dict

__version__: str

def simulate_json(text: str) -> Dict[str, Any]:
    """Run a scenario written as JSON; raise ScenarioError or SimulationError."""

def simulate_toml(text: str) -> Dict[str, Any]:
    """Run a scenario written as TOML; raise ScenarioError or SimulationError."""
