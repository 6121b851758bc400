"""python -m flexarm linearize / bode (issue 12)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path
from typing import List

import numpy as np
import pytest

import flexarm
from flexarm.__main__ import main

SCENARIO = "deluca_siciliano_eq8"


def errors(capsys: pytest.CaptureFixture[str]) -> List[str]:
    err = capsys.readouterr().err
    return [line for line in err.splitlines() if line.startswith("error:")]


@pytest.mark.parametrize("argv, option", [
    (["linearize", SCENARIO, "--at", "{not json"], "--at {not json"),
    (["linearize", SCENARIO, "--at", "3.5"], "--at 3.5"),
    (["linearize", SCENARIO, "--outputs", "tip_x,,tip_y"], "--outputs tip_x,,tip_y"),
    (["linearize", SCENARIO, "--json", "no/such/folder/m.json"], "--json no/such/folder"),
    (["bode", SCENARIO, "--fmin", "0"], "--fmin 0"),
    (["bode", SCENARIO, "--fmin", "nan"], "--fmin nan"),
    (["bode", SCENARIO, "--fmin", "10", "--fmax", "5"], "--fmax 5"),
    (["bode", SCENARIO, "--points", "1"], "--points 1"),
    (["bode", SCENARIO, "--plot", "bode"], "--plot bode"),
    (["bode", SCENARIO, "--plot", "b.png", "--json", "b.png"], "the same file as --json"),
    (["bode", SCENARIO, "--at", "[0, "], "--at [0, "),
])
def test_bad_options_are_one_error_line_and_write_nothing(
        argv: List[str], option: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    lines = errors(capsys)
    assert len(lines) == 1 and option in lines[0], lines
    assert list(tmp_path.iterdir()) == []


def test_the_commands_are_listed_in_the_help() -> None:
    run = subprocess.run([sys.executable, "-m", "flexarm", "--help"], capture_output=True,
                         text=True)
    assert run.returncode == 0 and "linearize" in run.stdout and "bode" in run.stdout
    run = subprocess.run([sys.executable, "-m", "flexarm", "bode", "--help"],
                         capture_output=True, text=True)
    for option in ("--input", "--output", "--closed-loop", "--at", "--plot", "--fmin",
                   "--fmax", "--json"):
        assert option in run.stdout


def test_linearize_writes_the_model_and_prints_the_poles(tmp_path: Path) -> None:
    out = tmp_path / "model.json"
    run = subprocess.run(
        [sys.executable, "-m", "flexarm", "linearize", SCENARIO, "--at", "final",
         "--closed-loop", "--json", str(out)],
        capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    data = json.loads(out.read_text())  # strict JSON (json.loads would take NaN too)
    assert "NaN" not in out.read_text() and "Infinity" not in out.read_text()
    model = flexarm.linearize(SCENARIO, at="final", closed_loop=True)
    assert data["kind"] == "closed_loop" and data["dt"] == pytest.approx(model.dt)
    for key in "abcd":
        assert np.allclose(np.array(data[key]), getattr(model, key), rtol=1e-12, atol=0)
    assert data["state_names"] == list(model.state_names)
    assert data["output_names"] == list(model.output_names)
    assert data["stable"] is True
    assert len(data["poles"]) == model.n_states
    assert all(p["magnitude"] < 1 for p in data["poles"])
    assert data["operating_point"]["time_s"] == pytest.approx(6.0)
    # The summary: the states and one line per pole, with Hz and ζ.
    assert "closed loop" in run.stdout and "stable" in run.stdout
    assert f"{model.n_states} states" in run.stdout
    pole_lines = [line for line in run.stdout.splitlines()[6:] if line.strip()]
    assert len(pole_lines) == model.n_states
    first = data["poles"][0]
    assert f"{first['frequency_hz']:.6g}" in pole_lines[0]


def test_linearize_takes_outputs_and_a_pose(tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "m.json"
    assert main(["linearize", SCENARIO, "--at", "[-0.7853981633974483, 0.5]",
                 "--outputs", "tip_y,theta2", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["output_names"] == ["tip_y", "theta2"] and data["dt"] is None
    assert data["operating_point"]["q"][:2] == pytest.approx([-math.pi / 4, 0.5])
    same = flexarm.linearize(SCENARIO, at={"q": [-math.pi / 4, 0.5]},
                             outputs=["tip_y", "theta2"])
    assert np.allclose(np.array(data["c"]), same.c)
    assert main(["linearize", SCENARIO, "--outputs", "tip_y,bogus"]) == 2
    lines = errors(capsys)
    assert len(lines) == 1 and "--outputs tip_y,bogus" in lines[0] and "bogus" in lines[0]
    assert main(["linearize", SCENARIO, "--at", "middle"]) == 2
    assert "--at middle" in errors(capsys)[0]
    assert main(["linearize", "no_such_scenario"]) == 2
    assert "unknown scenario name" in errors(capsys)[0]


def test_bode_writes_the_response_and_the_plot(tmp_path: Path) -> None:
    out, png = tmp_path / "bode.json", tmp_path / "bode.png"
    run = subprocess.run(
        [sys.executable, "-m", "flexarm", "bode", SCENARIO, "--input", "0", "--output",
         "tip_y", "--fmin", "0.2", "--fmax", "50", "--points", "300", "--json", str(out),
         "--plot", str(png)],
        capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert png.stat().st_size > 10_000
    data = json.loads(out.read_text())
    f = np.array(data["frequency_hz"])
    assert len(f) == 300 and f[0] == pytest.approx(0.2) and f[-1] == pytest.approx(50)
    model = flexarm.linearize(SCENARIO, outputs=["tip_y"])
    mag, phase = model.frequency_response(f, 0, "tip_y")
    assert np.allclose(data["magnitude_db"], mag, atol=1e-9)
    assert np.allclose(data["phase_deg"], phase, atol=1e-7)
    assert data["output"] == "tip_y"
    # Each printed peak is a local maximum of the magnitude.
    peaks = [line for line in run.stdout.splitlines() if line.strip().endswith("deg")]
    assert peaks, run.stdout
    for line in peaks:
        hz = float(line.split()[0])
        k = int(np.argmin(np.abs(f - hz)))
        assert mag[k] >= mag[k - 1] and mag[k] >= mag[k + 1]


def test_bode_of_the_closed_loop_stays_below_nyquist(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]
                                                     ) -> None:
    out = tmp_path / "cl.json"
    assert main(["bode", SCENARIO, "--closed-loop", "--at", "final", "--output", "theta1",
                 "--fmax", "400", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["kind"] == "closed_loop" and max(data["frequency_hz"]) == pytest.approx(400)
    capsys.readouterr()
    assert main(["bode", SCENARIO, "--closed-loop", "--fmax", "600"]) == 2
    assert "Nyquist" in errors(capsys)[0]
    assert main(["bode", SCENARIO, "--output", "bogus"]) == 2
    assert "--output bogus" in errors(capsys)[0]
    assert main(["bode", SCENARIO, "--input", "7"]) == 2
    assert "--input 7" in errors(capsys)[0]
