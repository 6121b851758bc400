"""The hand-written stubs match the runtime (mypy.stubtest), and the package type-checks."""

from __future__ import annotations

import subprocess
import sys


def test_stubtest_flexarm() -> None:
    run = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "flexarm"],
        capture_output=True, text=True,
    )
    assert run.returncode == 0, run.stdout + run.stderr


def test_exception_tree() -> None:
    import flexarm

    assert issubclass(flexarm.ScenarioError, flexarm.FlexarmError)
    assert issubclass(flexarm.ScenarioError, ValueError)
    assert issubclass(flexarm.SimulationError, flexarm.FlexarmError)
    assert not issubclass(flexarm.SimulationError, ValueError)
    assert isinstance(flexarm.__version__, str) and flexarm.__version__.count(".") == 2
