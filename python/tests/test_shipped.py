"""The scenarios travel inside the installed package: outside a checkout, with no
FLEXARM_SCENARIOS, `python -m flexarm list` lists them, validate finds them, and
`simulate` / `load_scenario` / `run` take a shipped scenario's name."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Dict

import pytest

import flexarm
from flexarm.__main__ import find_scenarios_dir, main

from conftest import REPO, shipped

NAME = "deluca_siciliano_eq30"


def outside(tmp_path: Path) -> Dict[str, str]:
    """The environment of a run in ``tmp_path`` that cannot find a checkout's scenarios/ (no
    FLEXARM_SCENARIOS, no scenarios/ in tmp_path or above), so only the package's own remain."""
    for folder in (tmp_path, *tmp_path.parents):
        assert not (folder / "scenarios").is_dir(), f"{folder}/scenarios would be found"
    return {k: v for k, v in os.environ.items() if k != "FLEXARM_SCENARIOS"}


def cli(tmp_path: Path, *args: str) -> "subprocess.CompletedProcess[str]":
    return subprocess.run([sys.executable, "-m", "flexarm", *args], capture_output=True,
                          text=True, cwd=tmp_path, env=outside(tmp_path))


def test_the_package_ships_every_scenario_of_the_checkout() -> None:
    files = flexarm.shipped_scenarios()
    # Non-empty: an unresolved scenarios/ link in the checkout must not pass as "both empty".
    assert list(files) == [p.stem for p in shipped()] and len(files) > 0
    for p in shipped():
        assert files[p.stem].read_bytes() == p.read_bytes(), f"{p.stem}: installed copy is stale"


def test_list_outside_a_checkout_shows_the_shipped_scenarios(tmp_path: Path) -> None:
    run = cli(tmp_path, "list")
    assert run.returncode == 0, run.stderr
    listed = [line.split()[0] for line in run.stdout.splitlines() if line.strip()]
    assert listed == [p.stem for p in shipped()]


def test_validate_outside_a_checkout_uses_the_shipped_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    outside(tmp_path)
    monkeypatch.delenv("FLEXARM_SCENARIOS", raising=False)
    monkeypatch.chdir(tmp_path)
    assert find_scenarios_dir() == flexarm.shipped_scenarios_dir()
    # The explicit choices still come first.
    assert find_scenarios_dir(str(REPO / "scenarios")) == REPO / "scenarios"
    monkeypatch.setenv("FLEXARM_SCENARIOS", str(tmp_path))
    assert find_scenarios_dir() == tmp_path


def test_a_shipped_scenario_runs_by_name_outside_a_checkout(tmp_path: Path) -> None:
    run = cli(tmp_path, "run", NAME, "--json", "m.json")
    assert run.returncode == 0, run.stderr
    data = json.loads((tmp_path / "m.json").read_text())
    by_path = flexarm.simulate(REPO / "scenarios" / f"{NAME}.toml")
    assert data["name"] == NAME
    assert data["metrics"] == by_path.metrics.to_dict()


def test_simulate_and_load_scenario_take_a_shipped_name(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    path = REPO / "scenarios" / f"{NAME}.toml"
    assert flexarm.load_scenario(NAME) == flexarm.load_scenario(path)
    by_name, by_path = flexarm.simulate(NAME), flexarm.simulate(path)
    assert by_name.name == by_path.name == NAME
    assert by_name.q.tobytes() == by_path.q.tobytes()
    assert by_name.metrics == by_path.metrics
    # A suffix-less file of that name in the working directory is still read as a file.
    (tmp_path / "mine").write_text(path.read_text().replace("duration_s = 4.0",
                                                            "duration_s = 0.5"))
    assert flexarm.load_scenario("mine")["duration_s"] == 0.5
    assert flexarm.simulate("mine").t[-1] == pytest.approx(0.5)


@pytest.mark.parametrize("unknown", ["deluca_siciliano_pd", "nope", "feliu-joint-pd"])
def test_an_unknown_name_names_the_value_and_the_known_names(unknown: str) -> None:
    for call in (flexarm.simulate, flexarm.load_scenario):
        with pytest.raises(flexarm.ScenarioError) as e:
            call(unknown)
        text = str(e.value)
        assert repr(unknown) in text
        assert NAME in text and "python -m flexarm list" in text


def test_run_with_an_unknown_name_fails_clearly(tmp_path: Path) -> None:
    run = cli(tmp_path, "run", "deluca_siciliano_pd")
    assert run.returncode == 2
    assert "unknown scenario name 'deluca_siciliano_pd'" in run.stderr
    assert NAME in run.stderr
    assert "Traceback" not in run.stderr
    assert main(["run", "nope"]) == 2


def test_list_into_a_closed_pipe_is_quiet(tmp_path: Path) -> None:
    # `python -m flexarm list | head -1`: the reader leaves after one line; the writer must
    # neither print a BrokenPipeError traceback nor fail.
    pipeline = subprocess.run(
        f"'{sys.executable}' -m flexarm list | head -1", shell=True, capture_output=True,
        text=True, cwd=tmp_path, env=outside(tmp_path))
    assert pipeline.returncode == 0
    assert len(pipeline.stdout.splitlines()) == 1
    assert "Traceback" not in pipeline.stderr and "BrokenPipe" not in pipeline.stderr, \
        pipeline.stderr
