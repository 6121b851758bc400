"""flexarm.shapes and flexarm.animate: the arm's link shapes from the model's kinematics, and
animations of it (GIF through Pillow, MP4 through ffmpeg) for every shipped scenario."""

from __future__ import annotations

import json
import os
import stat
import subprocess
import sys
from pathlib import Path
from typing import Any, Dict, List, Tuple

import numpy as np
import pytest

import flexarm
from flexarm import animation

from conftest import ids, shipped, small

Image = pytest.importorskip("PIL.Image")
pytest.importorskip("matplotlib")

#: The issue's bound on |shape tip − recorded tip| (m).
TIP_TOLERANCE_M = 1e-12


def _short(name: str, duration_s: float) -> Dict[str, Any]:
    return small(flexarm.load_scenario(name), duration_s)


def _frames(path: Path) -> Tuple[int, Tuple[int, int], List[np.ndarray]]:
    """(frame count, size, [first, last] frames as RGB arrays) of a GIF."""
    with Image.open(path) as im:
        count = im.n_frames
        size = im.size
        im.seek(0)
        first = np.asarray(im.convert("RGB")).astype(int)
        im.seek(count - 1)
        last = np.asarray(im.convert("RGB")).astype(int)
    return count, size, [first, last]


# ----------------------------------------------------------------------------------- shapes


@pytest.mark.parametrize("name", ["cheong_chung_youm_tracking",
                                  "cheong_chung_youm_regulation_eps05"])
def test_the_last_point_is_the_recorded_tip(name: str) -> None:
    # The Cartesian law's output is the real tip position: the shapes end exactly there.
    r = flexarm.simulate(_short(name, 0.5))
    s = flexarm.shapes(r)
    assert s.shape == (len(r.t), 2, 21, 2)
    assert np.max(np.abs(s[:, -1, -1, :] - r.tip)) <= TIP_TOLERANCE_M
    # Each link is mounted on the tip of the one before; the first on the base.
    assert np.all(s[:, 0, 0, :] == 0.0)
    assert np.max(np.abs(s[:, 1, 0, :] - s[:, 0, -1, :])) <= 1e-15


def test_the_result_keeps_its_scenario() -> None:
    r = flexarm.simulate("deluca_siciliano_eq8")
    assert isinstance(r.scenario, dict)
    assert r.scenario["controller"]["kind"] == "deluca_siciliano"
    # A dict scenario is kept as given (a copy: editing the dict later changes nothing).
    d = _short("deluca_siciliano_eq8", 0.01)
    r2 = flexarm.simulate(d)
    d["duration_s"] = 5.0
    assert r2.scenario is not None and r2.scenario["duration_s"] == 0.01


def test_links_without_deflection_are_straight() -> None:
    r = flexarm.simulate(_short("deluca_siciliano_eq8", 0.01))
    theta = np.array([[-1.2, 0.7], [0.3, -0.4], [2.0, 1.0]])
    q = np.zeros((3, 6))
    q[:, :2] = theta
    s = flexarm.shapes(r, points_per_link=11, q=q)
    assert s.shape == (3, 2, 11, 2)
    x = np.linspace(0.0, 0.5, 11)
    for k, (t1, t2) in enumerate(theta):
        link1 = np.stack([x * np.cos(t1), x * np.sin(t1)], axis=-1)
        elbow = link1[-1]
        link2 = elbow + np.stack([x * np.cos(t1 + t2), x * np.sin(t1 + t2)], axis=-1)
        assert np.max(np.abs(s[k, 0] - link1)) <= 1e-15
        assert np.max(np.abs(s[k, 1] - link2)) <= 1e-15


# The one-link arm of the Feliu scenarios, written out (feliu_light_arm): its clamped-mass
# modes are derived below from the beam equation alone, not read from flexarm.
FELIU_LINK = {"length_m": 1.0, "density_kg_m": 0.1, "mass_kg": 0.1, "com_m": 0.5,
              "inertia_kg_m2": 0.1 / 3.0, "flexural_rigidity_nm2": 6.5, "hub_mass_kg": 0.0,
              "hub_inertia_kg_m2": 0.1}
FELIU_PAYLOAD_KG = 0.1


def _clamped_mass_modes(count: int) -> List[Tuple[float, float, float]]:
    """(β, A, B) of the first ``count`` modes φ(x) = A(sin βx − sinh βx) + B(cos βx − cosh βx)
    of a clamped beam with a tip mass (no tip inertia): φ''(ℓ) = 0, EI φ'''(ℓ) + M ω² φ(ℓ) = 0,
    ω² = EI β⁴/ρ; normalized to ∫ρφ² + M φ(ℓ)² = m, signed so that ∫ρφ > 0."""
    from scipy.integrate import quad
    from scipy.optimize import brentq

    ell, rho, m = FELIU_LINK["length_m"], FELIU_LINK["density_kg_m"], FELIU_LINK["mass_kg"]
    tip = FELIU_PAYLOAD_KG

    def rows(beta: float) -> np.ndarray:
        z = beta * ell
        s, c, sh, ch = np.sin(z), np.cos(z), np.sinh(z), np.cosh(z)
        moment = [-s - sh, -c - ch]  # φ''(ℓ) / β²
        shear = [(-c - ch) + tip * beta / rho * (s - sh),  # φ'''/β³ + (M β/ρ) φ
                 (s - sh) + tip * beta / rho * (c - ch)]
        return np.array([moment, shear])

    def det(beta: float) -> float:
        return float(np.linalg.det(rows(beta))) / np.cosh(beta * ell) ** 2

    grid = np.linspace(0.05, 4 * (count + 1), 4000)
    values = [det(b) for b in grid]
    modes = []
    for lo, hi, flo, fhi in zip(grid, grid[1:], values, values[1:]):
        if flo * fhi < 0 and len(modes) < count:
            beta = brentq(det, lo, hi, xtol=1e-15, rtol=1e-15)
            moment = rows(beta)[0]
            a0, b0 = moment[1], -moment[0]

            def phi(x: float, a: float = a0, b: float = b0, beta: float = beta) -> float:
                z = beta * x
                return float(a * (np.sin(z) - np.sinh(z)) + b * (np.cos(z) - np.cosh(z)))

            mass = quad(lambda x: rho * phi(x) ** 2, 0, ell, epsabs=1e-14)[0] + tip * phi(ell) ** 2
            sign = 1.0 if quad(lambda x: rho * phi(x), 0, ell)[0] > 0 else -1.0
            scale = sign * np.sqrt(m / mass)
            modes.append((beta, a0 * scale, b0 * scale))
    assert len(modes) == count
    return modes


def test_a_link_is_its_assumed_modes_evaluated_here() -> None:
    base = flexarm.load_scenario("feliu_nested_loops")
    base["plant"] = {"kind": "flexible_arm", "links": [FELIU_LINK],
                     "payload_mass_kg": FELIU_PAYLOAD_KG, "payload_inertia_kg_m2": 0.0,
                     "gravity_m_s2": 0.0, "damping": {"ratio": 0.01}}
    r = flexarm.simulate(small(base, 0.01))
    theta, d1, d2 = 0.4, 0.03, -0.006
    s = flexarm.shapes(r, points_per_link=41, q=np.array([[theta, d1, d2]]))
    x = np.linspace(0.0, 1.0, 41)
    w = np.zeros_like(x)
    for (beta, a, b), delta in zip(_clamped_mass_modes(2), (d1, d2)):
        z = beta * x
        w += delta * (a * (np.sin(z) - np.sinh(z)) + b * (np.cos(z) - np.cosh(z)))
    e = np.array([np.cos(theta), np.sin(theta)])
    n = np.array([-np.sin(theta), np.cos(theta)])
    want = x[:, None] * e + w[:, None] * n
    assert np.max(np.abs(w)) > 0.01  # a visibly bent link
    assert np.max(np.abs(s[0, 0] - want)) <= 1e-9


def test_shapes_errors() -> None:
    r = flexarm.simulate(_short("deluca_siciliano_eq8", 0.01))
    with pytest.raises(flexarm.ScenarioError, match="5 columns"):
        flexarm.shapes(r, q=np.zeros((2, 5)))
    with pytest.raises(flexarm.ScenarioError, match="points_per_link"):
        flexarm.shapes(r, points_per_link=1)
    r.scenario = None
    with pytest.raises(ValueError, match="scenario="):
        flexarm.shapes(r)
    # A scenario given by name stands in.
    assert flexarm.shapes(r, scenario="deluca_siciliano_eq8").shape == (len(r.t), 2, 21, 2)


# ---------------------------------------------------------------------------------- animate


def _arm_pixels(frame: np.ndarray, colour: str) -> np.ndarray:
    """Where ``frame`` has the colour of an arm (matplotlib's C0, C1, …), give or take."""
    from matplotlib.colors import to_rgb

    rgb = np.array(to_rgb(colour)) * 255
    return np.all(np.abs(frame - rgb) <= 12, axis=-1)  # type: ignore[no-any-return]


def test_animate_writes_the_expected_frames(tmp_path: Path) -> None:
    r = flexarm.simulate(_short("deluca_siciliano_eq8", 1.0))
    out = flexarm.animate(r, tmp_path / "arm.gif", fps=20, speed=0.5)
    assert out == tmp_path / "arm.gif"
    count, size, (first, last) = _frames(out)
    assert count == round(1.0 * 20 / 0.5) == animation.frame_count(r, 20, 0.5)
    assert size == animation.SIZE_PX
    # The arm swings from hanging straight down (θ₁ = −90°) towards −45°: its pixels move
    # right, and the first frame's arm is not where the last frame's is.
    arm0, arm1 = _arm_pixels(first, "C0"), _arm_pixels(last, "C0")
    assert arm0.sum() > 200 and arm1.sum() > 200
    assert (arm0 & ~arm1).sum() > 100 and (arm1 & ~arm0).sum() > 100
    columns = np.arange(first.shape[1])
    assert (arm1 * columns).sum() / arm1.sum() > (arm0 * columns).sum() / arm0.sum() + 20
    # Real-time playback: the delays add up to frames / fps (GIF delays are centiseconds).
    with Image.open(out) as im:
        delays = []
        for k in range(im.n_frames):
            im.seek(k)
            delays.append(im.info["duration"])
    assert sum(delays) == pytest.approx(count / 20 * 1000, abs=10)


def test_animate_size_speed_and_magnify(tmp_path: Path) -> None:
    r = flexarm.simulate(_short("deluca_siciliano_eq8", 2.0))
    out = flexarm.animate(r, tmp_path / "fast.gif", fps=10, speed=4.0, magnify=10,
                          size_px=(320, 240))
    count, size, _ = _frames(out)
    assert (count, size) == (5, (320, 240))


def test_magnify_bends_links_about_fixed_ends() -> None:
    r = flexarm.simulate(_short("deluca_siciliano_eq8", 0.5))
    s = flexarm.shapes(r)
    m, _ = animation._magnified(s, None, r.coordinate_names, 10.0)
    # Joints and tips stay; every point is ten times as far from its link's chord.
    assert np.max(np.abs(m[:, :, [0, -1]] - s[:, :, [0, -1]])) <= 1e-15
    f = np.linspace(0, 1, s.shape[2])[None, None, :, None]
    chord = s[:, :, :1] + f * (s[:, :, -1:] - s[:, :, :1])
    assert np.allclose(m - chord, 10 * (s - chord), rtol=0, atol=1e-14)
    # The two-segment arm: the kink, away from the line from the joint to the tip.
    r2 = flexarm.simulate(_short("deluca_lanari_ulivi_linear", 0.5))
    q = np.array([[0.2, 0.1]])
    s2 = flexarm.shapes(r2, points_per_link=3, q=q)
    m2, _ = animation._magnified(s2, None, r2.coordinate_names, 3.0)
    tip, kink = s2[0, 1, -1], s2[0, 0, -1]
    assert np.allclose(m2[0, 1, -1], tip, atol=1e-15)
    assert np.allclose(m2[0, 0, -1] - tip / 2, 3 * (kink - tip / 2), atol=1e-14)
    # Elastic joints: the motor tick turns away from its link.
    motor = np.array([[0.1]])
    one = np.array([[[[0.0, 0.0], [1.0, 0.0]]]])
    _, turned = animation._magnified(one, motor, ["link1", "motor1"], 5.0)
    assert turned is not None and turned[0, 0] == pytest.approx(0.5)


def test_animate_two_runs_side_by_side(tmp_path: Path) -> None:
    a = flexarm.simulate(_short("deluca_siciliano_eq8", 1.0))
    b = flexarm.simulate(_short("deluca_siciliano_eq30", 1.5))
    out = flexarm.animate([a, b], tmp_path / "pair.gif", fps=4, labels=["eq. 8", "eq. 30"])
    count, _, _ = _frames(out)
    assert count == 6  # the longer run's 1.5 s at 4 frames per second
    with Image.open(out) as im:
        im.seek(2)  # t = 0.6 s: both arms on their way, apart
        middle = np.asarray(im.convert("RGB")).astype(int)
    assert _arm_pixels(middle, "C0").sum() > 100 and _arm_pixels(middle, "C1").sum() > 100
    with pytest.raises(ValueError, match="labels"):
        flexarm.animate([a, b], tmp_path / "x.gif", labels=["one"])


@pytest.mark.parametrize("path", shipped(), ids=ids(shipped()))
def test_every_shipped_scenario_animates(path: Path, tmp_path: Path) -> None:
    s = small(flexarm.load_scenario(path), 0.5)
    r = flexarm.simulate(s)
    span = float(r.t[-1] - r.t[0])
    out = flexarm.animate(r, tmp_path / "arm.gif", fps=3, speed=span, magnify=3)
    count, size, _ = _frames(out)
    assert (count, size) == (3, animation.SIZE_PX)
    shapes = flexarm.shapes(r, points_per_link=5)
    assert shapes.shape[0] == len(r.t) and np.all(np.isfinite(shapes))


def test_mp4_needs_ffmpeg(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    r = flexarm.simulate(_short("deluca_siciliano_eq8", 0.2))
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(RuntimeError, match="needs ffmpeg.*write a .gif"):
        flexarm.animate(r, tmp_path / "arm.mp4")
    assert not (tmp_path / "arm.mp4").exists()
    with pytest.raises(ValueError, match="use .gif or .mp4"):
        flexarm.animate(r, tmp_path / "arm.avi")


def test_mp4_frames_go_to_ffmpeg(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # A stand-in ffmpeg that records its arguments and the bytes it was fed.
    fake = tmp_path / "ffmpeg"
    fake.write_text(
        f"#!{sys.executable}\n"
        "import json, sys\n"
        "data = sys.stdin.buffer.read()\n"
        "json.dump({'args': sys.argv[1:], 'bytes': len(data)}, open(sys.argv[-1], 'w'))\n")
    fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setenv("PATH", f"{tmp_path}{os.pathsep}{os.environ.get('PATH', '')}")
    r = flexarm.simulate(_short("deluca_siciliano_eq8", 1.0))
    out = flexarm.animate(r, tmp_path / "arm.mp4", fps=10, size_px=(200, 160))
    record = json.loads(out.read_text())
    assert record["bytes"] == 10 * 200 * 160 * 4
    args = record["args"]
    assert args[args.index("-s") + 1] == "200x160"
    assert args[args.index("-framerate") + 1] == "10"


def test_animate_without_matplotlib_names_the_extra(monkeypatch: pytest.MonkeyPatch,
                                                    tmp_path: Path) -> None:
    r = flexarm.simulate(_short("deluca_siciliano_eq8", 0.1))
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(ImportError, match=r"flexarm\[plot\]"):
        flexarm.animate(r, tmp_path / "arm.gif")


def test_cli_run_animate(tmp_path: Path) -> None:
    scenario = tmp_path / "short.json"
    scenario.write_text(json.dumps(_short("deluca_siciliano_eq8", 0.5)))
    out = tmp_path / "arm.gif"
    run = subprocess.run(
        [sys.executable, "-m", "flexarm", "run", str(scenario), "--animate", str(out),
         "--fps", "10", "--magnify", "5"],
        capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    count, _, _ = _frames(out)
    assert count == 5
    assert "arm.gif" in run.stderr
