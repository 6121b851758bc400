"""python -m flexarm run / list / validate."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import flexarm
from flexarm.__main__ import main

from conftest import REPO, shipped


def test_run_writes_plot_and_metrics(tmp_path: Path) -> None:
    scenario = shipped()[0]
    png, metrics, npz = tmp_path / "out.png", tmp_path / "m.json", tmp_path / "r.npz"
    run = subprocess.run(
        [sys.executable, "-m", "flexarm", "run", str(scenario), "--plot", str(png),
         "--json", str(metrics), "--out", str(npz)],
        capture_output=True, text=True, cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    assert png.stat().st_size > 10_000
    data = json.loads(metrics.read_text())
    assert data["metrics"] == flexarm.simulate(scenario).metrics.to_dict()
    assert npz.exists()


def test_run_reports_a_bad_scenario(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(shipped()[0].read_text().replace("duration_s =", "duration_s = -1.0 #"))
    assert main(["run", str(bad)]) == 2


def test_list_shows_every_scenario(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["list", "--dir", str(REPO / "scenarios")]) == 0
    out = capsys.readouterr().out
    for p in shipped():
        assert p.stem in out


def test_validate_reports_every_experiment_and_fails_exactly_on_a_failed_row(
        tmp_path: Path) -> None:
    report, rows_json = tmp_path / "docs" / "validation.md", tmp_path / "validation.json"
    code = main(["validate", "--dir", str(REPO / "scenarios"), "--report", str(report),
                 "--json", str(rows_json)])
    rows = json.loads(rows_json.read_text())
    keys = {"experiment", "source", "quantity", "paper", "ours", "tolerance", "status"}
    assert all(keys <= set(r) for r in rows)
    assert {r["status"] for r in rows} <= {"pass", "fail", "reported", "contradicts"}
    failed = [r for r in rows if r["status"] == "fail"]
    assert code == (1 if failed else 0), json.dumps(failed, indent=1)
    assert {r["experiment"] for r in rows} == {p.stem for p in shipped()}
    text = report.read_text()
    assert "| experiment | source paper |" in text
    for p in shipped():
        assert (report.parent / "validation" / f"{p.stem}.png").exists()
