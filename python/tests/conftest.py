"""Shared fixtures: the shipped scenarios, a small fast scenario, and the Rust CLI's results."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path
from typing import Any, Dict, List

import pytest

import flexarm

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"


def shipped() -> List[Path]:
    """Every shipped scenario file."""
    return sorted(SCENARIOS.glob("*.toml"))


def ids(paths: List[Path]) -> List[str]:
    return [p.stem for p in paths]


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def cli() -> Path:
    """The Rust CLI (`flexarm run`): $FLEXARM_CLI, else target/release/flexarm, built with
    cargo if missing (scripts/test.sh has just built it with `cargo test --release`)."""
    given = os.environ.get("FLEXARM_CLI")
    if given:
        return Path(given)
    binary = REPO / "target" / "release" / "flexarm"
    if shutil.which("cargo"):
        subprocess.run(
            ["cargo", "build", "--release", "--quiet", "--bin", "flexarm"],
            cwd=REPO, check=True,
        )
    if not binary.exists():
        pytest.skip("no Rust toolchain and no prebuilt target/release/flexarm")
    return binary


def run_cli(cli: Path, scenario: Path, out: Path) -> Dict[str, Any]:
    subprocess.run([str(cli), "run", str(scenario), "--out", str(out)], check=True,
                   stdout=subprocess.DEVNULL)
    data: Dict[str, Any] = json.loads(out.read_text())
    return data


def small(base: Dict[str, Any], duration_s: float = 0.05) -> Dict[str, Any]:
    """A copy of ``base`` cut to ``duration_s`` (fast to run many times)."""
    out: Dict[str, Any] = json.loads(json.dumps(base))
    out["duration_s"] = duration_s
    return out


@pytest.fixture(scope="session")
def base_scenario() -> Dict[str, Any]:
    """A shipped De Luca–Siciliano scenario as a dict, cut short."""
    candidates = [p for p in shipped() if "siciliano" in p.stem] or shipped()
    if not candidates:
        pytest.skip("no shipped scenarios")
    return small(flexarm.load_scenario(candidates[0]), 0.2)
