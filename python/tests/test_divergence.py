"""A scenario that goes unstable returns diverged=True, the time, and finite data up to it."""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any, Dict, List

import numpy as np
import pytest

import flexarm

from conftest import shipped


def unstable_cases(base: Dict[str, Any]) -> List[Any]:
    cases: List[Any] = [
        p for p in shipped()
        if flexarm.load_scenario(p).get("controller", {}).get("kind") == "inversion"
    ]
    # Sampled-data instability: a joint PD 10^5 times too stiff for a 1 kHz loop, no limit.
    stiff = copy.deepcopy(base)
    stiff["duration_s"] = 2.0
    stiff["controller"]["kp"] = [1e7] * len(stiff["controller"]["kp"])
    stiff.pop("actuator", None)
    cases.append(stiff)
    return cases


def check_diverged(r: flexarm.Result, duration: float) -> None:
    assert r.diverged is True
    assert isinstance(r.diverged_at, float)
    assert 0.0 <= r.diverged_at < duration
    assert len(r.t) >= 1 and r.t[-1] == r.diverged_at
    for key in ("t", "q", "qd", "u", "tip", "reference", "error", "energy"):
        array = getattr(r, key)
        assert array.shape[0] == len(r.t), key
        assert np.isfinite(array).all(), f"{key} has non-finite values before the divergence"
    assert np.isfinite(list(v for v in r.metrics.to_dict().values() if v is not None)).all()


def test_unstable_scenarios_report_divergence(base_scenario: Dict[str, Any]) -> None:
    for case in unstable_cases(base_scenario):
        scenario = flexarm.load_scenario(case) if isinstance(case, Path) else case
        r = flexarm.simulate(case)
        check_diverged(r, float(scenario["duration_s"]))


def test_stable_scenario_is_not_diverged(base_scenario: Dict[str, Any]) -> None:
    r = flexarm.simulate(base_scenario)
    assert r.diverged is False and r.diverged_at is None


def test_divergence_is_a_result_not_an_error_in_batches(base_scenario: Dict[str, Any]) -> None:
    cases = unstable_cases(base_scenario)[-1:] + [base_scenario]
    results = flexarm.simulate_many(cases, workers=2, progress=False)
    assert [r.diverged for r in results] == [True, False]


def divergence_lines(fig: "object", at: float) -> int:
    """How many axes carry the red dotted line plot() draws at the divergence time."""
    count = 0
    for ax in fig.axes:  # type: ignore[attr-defined]
        for line in ax.get_lines():
            x = np.asarray(line.get_xdata(), dtype=float)
            if (x.size == 2 and np.all(x == at) and line.get_linestyle() == ":"
                    and line.get_color() == "red"):
                count += 1
    return count


@pytest.mark.parametrize("fmt", ["png"])
def test_plot_of_a_diverged_run(base_scenario: Dict[str, Any], tmp_path: Path, fmt: str) -> None:
    r = flexarm.simulate(unstable_cases(base_scenario)[-1])
    assert r.diverged and r.diverged_at is not None
    fig = flexarm.plot(r, tmp_path / f"d.{fmt}")
    assert (tmp_path / f"d.{fmt}").stat().st_size > 1000
    assert fig.get_suptitle().endswith(f" — diverged at {r.diverged_at:.4g} s")
    assert divergence_lines(fig, r.diverged_at) >= 5


def test_plot_of_a_stable_run_says_nothing_of_divergence(base_scenario: Dict[str, Any]) -> None:
    r = flexarm.simulate(base_scenario)
    fig = flexarm.plot(r)
    assert "diverged" not in fig.get_suptitle()
    assert divergence_lines(fig, float(r.t[-1])) == 0
