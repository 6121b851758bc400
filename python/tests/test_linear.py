"""Linear analysis from Python (issue 12): LinearModel, linearize, modes, modes_sweep, the H1
estimate and identify, the linear plots.

The hand-built models are checked against closed forms and scipy; the scenario-backed ones
against what the linearization must show (stable closed loops, positive ascending modes, errors
naming their paths).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path
from typing import Any, Dict, List, Tuple

import numpy as np
import pytest

import flexarm
from flexarm import LinearModel, ScenarioError
from flexarm.identification import FrequencyData, result_output

signal = pytest.importorskip("scipy.signal")  # the test extra installs scipy


# ------------------------------------------------------------------------------ hand models


def mass_spring(m: float = 2.0, k: float = 800.0, c: float = 4.0) -> LinearModel:
    """m x'' + c x' + k x = F: states (x, v), input F, outputs x, v and the spring force."""
    a = np.array([[0.0, 1.0], [-k / m, -c / m]])
    b = np.array([[0.0], [1.0 / m]])
    cc = np.array([[1.0, 0.0], [0.0, 1.0], [k, 0.0]])
    d = np.zeros((3, 1))
    return LinearModel(a, b, cc, d, state_names=("x", "x_rate"), input_names=("force",),
                       output_names=("x", "x_rate", "spring"), coordinate_names=("x",))


def two_masses() -> Tuple[LinearModel, np.ndarray, np.ndarray]:
    """Two masses in a chain (wall–k1–m1–k2–m2), undamped: the model and its M, K."""
    m = np.diag([1.0, 0.5])
    k = np.array([[300.0 + 200.0, -200.0], [-200.0, 200.0]])
    minv = np.linalg.inv(m)
    a = np.block([[np.zeros((2, 2)), np.eye(2)], [-minv @ k, np.zeros((2, 2))]])
    b = np.vstack([np.zeros((2, 1)), minv @ np.array([[1.0], [0.0]])])
    c = np.hstack([np.eye(2), np.zeros((2, 2))])
    model = LinearModel(a, b, c, np.zeros((2, 1)),
                        state_names=("q1", "q2", "q1_rate", "q2_rate"),
                        output_names=("q1", "q2"), coordinate_names=("q1", "q2"))
    return model, m, k


def test_frequency_response_of_a_mass_spring_matches_the_closed_form() -> None:
    m, k, c = 2.0, 800.0, 4.0
    model = mass_spring(m, k, c)
    f = np.logspace(-1, 2, 400)
    w = 2 * np.pi * f
    exact = 1.0 / (k - m * w ** 2 + 1j * c * w)
    for output, scale in (("x", 1.0), (1, 1j * w), ("spring", k)):
        mag, phase = model.frequency_response(f, "force", output)
        h = exact * scale
        assert np.allclose(mag, 20 * np.log10(np.abs(h)), atol=1e-9)
        # Unwrapped: continuous through the resonance (x goes 0 → −180°, no jump to +180°).
        assert np.allclose(phase, np.degrees(np.unwrap(np.angle(h))), atol=1e-7)
    mag, phase = model.frequency_response(f, 0, 0)
    assert phase[0] == pytest.approx(0.0, abs=0.5) and phase[-1] == pytest.approx(-180, abs=1)
    assert np.all(np.abs(np.diff(phase)) < 90)  # no ±360° jumps
    # The peak sits at the damped resonance sqrt(k/m - c²/2m²) / 2π.
    fine = np.linspace(2, 5, 30001)
    peak = fine[np.argmax(model.frequency_response(fine, 0, 0)[0])]
    assert peak == pytest.approx(math.sqrt(k / m - c ** 2 / (2 * m ** 2)) / (2 * np.pi),
                                 rel=1e-4)
    # D passes straight through.
    with_d = LinearModel(model.a, model.b, model.c, np.array([[0.0], [0.0], [5.0]]))
    h = with_d.response(f, [0], [2])[:, 0, 0]
    assert np.allclose(h, k * exact + 5.0)


def test_discrete_frequency_response_matches_scipy() -> None:
    dt = 0.004
    model = mass_spring()
    ad, bd, cd, dd, _ = signal.cont2discrete((model.a, model.b, model.c, model.d), dt,
                                             method="zoh")
    discrete = LinearModel(ad, bd, cd, dd, dt=dt)
    f = np.logspace(-1, math.log10(0.49 / dt), 300)
    for j in range(3):
        with warnings.catch_warnings():  # scipy goes through a transfer function
            warnings.simplefilter("ignore", signal.BadCoefficients)
            _, h = signal.dfreqresp((ad, bd, cd[j:j + 1], dd[j:j + 1], dt),
                                    w=2 * np.pi * f * dt)
        h = np.asarray(h).ravel()
        mag, phase = discrete.frequency_response(f, 0, j)
        assert np.allclose(mag, 20 * np.log10(np.abs(h)), atol=1e-8)
        assert np.allclose(phase, np.degrees(np.unwrap(np.angle(h))), atol=1e-6)
    full = discrete.response(f)
    assert full.shape == (len(f), 3, 1)


def test_poles_and_the_pole_table_of_a_known_model() -> None:
    m, k, c = 2.0, 800.0, 4.0
    model = mass_spring(m, k, c)
    wn, zeta = math.sqrt(k / m), c / (2 * math.sqrt(k * m))
    expected = -zeta * wn + 1j * wn * math.sqrt(1 - zeta ** 2)
    p = np.sort_complex(model.poles())
    assert np.allclose(p, [np.conj(expected), expected])
    rows = model.pole_table()
    assert len(rows) == 2
    for row in rows:
        assert row["frequency_hz"] == pytest.approx(wn / (2 * np.pi), rel=1e-12)
        assert row["damping_ratio"] == pytest.approx(zeta, rel=1e-12)
        assert row["magnitude"] == pytest.approx(wn, rel=1e-12)
    assert model.is_stable()
    # Discrete: s = ln(z)/dt recovers the continuous poles (ZOH maps s to e^{s dt}).
    dt = 0.01
    ad, bd, _, _, _ = signal.cont2discrete((model.a, model.b, model.c, model.d), dt)
    discrete = LinearModel(ad, bd, model.c, model.d, dt=dt)
    assert np.allclose(np.sort_complex(discrete.poles()), np.sort_complex(np.exp(p * dt)))
    assert np.allclose(np.sort_complex(discrete.continuous_poles()), p)
    for row in discrete.pole_table():
        assert row["frequency_hz"] == pytest.approx(wn / (2 * np.pi), rel=1e-10)
        assert row["damping_ratio"] == pytest.approx(zeta, rel=1e-9)
        assert row["magnitude"] < 1
    assert discrete.is_stable()
    # An unstable pole: negative damping ratio, and not stable.
    unstable = LinearModel(np.array([[0.0, 1.0], [-4.0, 0.2]]), np.zeros((2, 1)),
                           np.eye(2), np.zeros((2, 1)))
    assert not unstable.is_stable()
    assert all(r["damping_ratio"] < 0 for r in unstable.pole_table())
    # A pole at 0 (a rigid-body mode): frequency 0, damping undefined.
    rigid = LinearModel(np.array([[0.0, 1.0], [0.0, -1.0]]), np.zeros((2, 1)), np.eye(2),
                        np.zeros((2, 1)))
    zero = rigid.pole_table()[0]
    assert zero["frequency_hz"] == 0 and math.isnan(zero["damping_ratio"])


def test_model_modes_of_two_masses_match_the_generalized_eigenproblem() -> None:
    scipy_linalg = pytest.importorskip("scipy.linalg")
    model, m, k = two_masses()
    values, vectors = scipy_linalg.eigh(k, m)
    modes = model.modes()
    assert np.allclose(modes.frequency_hz, np.sqrt(values) / (2 * np.pi), rtol=1e-10)
    assert np.allclose(modes.damping_ratio, 0.0, atol=1e-9)
    assert modes.shapes.shape == (2, 2) and modes.coordinate_names == ("q1", "q2")
    for j in range(2):
        expected = vectors[:, j] / vectors[np.argmax(np.abs(vectors[:, j])), j]
        assert np.allclose(modes.shapes[:, j], expected, atol=1e-9)
        assert np.max(modes.shapes[:, j]) == pytest.approx(1.0)


def test_discretize_matches_scipy_zoh() -> None:
    model = mass_spring()
    for dt in (1e-3, 0.02, 0.3):
        discrete = model.discretize(dt)
        ad, bd, cd, dd, _ = signal.cont2discrete((model.a, model.b, model.c, model.d), dt,
                                                 method="zoh")
        assert discrete.dt == dt and discrete.discrete
        assert np.allclose(discrete.a, ad, rtol=1e-12, atol=1e-13)
        assert np.allclose(discrete.b, bd, rtol=1e-12, atol=1e-15)
        assert np.array_equal(discrete.c, cd) and np.array_equal(discrete.d, dd)
        assert discrete.output_names == model.output_names
    chain, _, _ = two_masses()
    ad, bd, _, _, _ = signal.cont2discrete((chain.a, chain.b, chain.c, chain.d), 0.05)
    assert np.allclose(chain.discretize(0.05).a, ad, atol=1e-12)
    assert np.allclose(chain.discretize(0.05).b, bd, atol=1e-14)
    with pytest.raises(ValueError, match="already discrete"):
        model.discretize(0.01).discretize(0.01)
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match="dt"):
            model.discretize(bad)


def test_to_control_round_trip() -> None:
    control = pytest.importorskip("control")
    model = mass_spring()
    system = model.to_control()
    assert isinstance(system, control.StateSpace)
    assert system.dt == 0 and control.isctime(system)
    assert list(system.input_labels) == ["force"]
    assert list(system.output_labels) == ["x", "x_rate", "spring"]
    assert list(system.state_labels) == ["x", "x_rate"]
    back = LinearModel.from_control(system)
    for key in "abcd":
        assert np.array_equal(getattr(back, key), getattr(model, key))
    assert back.dt is None and back.output_names == model.output_names
    # The same frequency response through python-control.
    f = np.logspace(0, 2, 50)
    response = control.frequency_response(system[0, 0], 2 * np.pi * f)
    ours = model.response(f, [0], [0])[:, 0, 0]
    assert np.allclose(np.asarray(response.complex).ravel(), ours, rtol=1e-10)
    # Discrete, and a name with a dot (python-control does not allow one).
    discrete = LinearModel(np.array([[0.5]]), np.array([[1.0]]), np.array([[2.0]]),
                           np.array([[0.0]]), output_names=("curvature1@0.5",), dt=0.01)
    system = discrete.to_control()
    assert system.dt == 0.01 and list(system.output_labels) == ["curvature1@0_5"]
    assert control.poles(system) == pytest.approx([0.5])
    assert LinearModel.from_control(system).dt == 0.01


def test_linear_model_checks_its_arrays_and_names() -> None:
    model = mass_spring()
    assert model.a.flags.writeable is False
    with pytest.raises(ValueError):
        model.a[0, 0] = 1.0
    with pytest.raises(ValueError, match="square"):
        LinearModel(np.zeros((2, 3)), np.zeros((2, 1)), np.zeros((1, 2)), np.zeros((1, 1)))
    with pytest.raises(ValueError, match="b must have 2 rows"):
        LinearModel(np.zeros((2, 2)), np.zeros((3, 1)), np.zeros((1, 2)), np.zeros((1, 1)))
    with pytest.raises(ValueError, match="d must be"):
        LinearModel(np.zeros((2, 2)), np.zeros((2, 1)), np.zeros((1, 2)), np.zeros((2, 1)))
    with pytest.raises(ValueError, match="output_names"):
        LinearModel(np.zeros((2, 2)), np.zeros((2, 1)), np.zeros((1, 2)), np.zeros((1, 1)),
                    output_names=("a", "b"))
    with pytest.raises(ValueError, match="dt"):
        LinearModel(np.zeros((2, 2)), np.zeros((2, 1)), np.zeros((1, 2)), np.zeros((1, 1)),
                    dt=0.0)
    plain = LinearModel(np.zeros((2, 2)), np.zeros((2, 1)), np.zeros((1, 2)), np.zeros((1, 1)))
    assert plain.state_names == ("x0", "x1") and plain.input_names == ("u0",)
    with pytest.raises(ValueError, match="unknown output 'tip_z'"):
        model.frequency_response([1.0], 0, "tip_z")
    with pytest.raises(ValueError, match="input index 1 out of range"):
        model.frequency_response([1.0], 1, 0)
    with pytest.raises(TypeError):
        model.frequency_response([1.0], True, 0)
    picked = model.select(outputs=["spring", "x"])
    assert picked.output_names == ("spring", "x")
    assert np.array_equal(picked.c, model.c[[2, 0]])
    data = json.loads(json.dumps(model.to_dict()))
    assert data["a"] == model.a.tolist() and data["dt"] is None


# ------------------------------------------------------------------------------ identification


def resonant_system(dt: float = 0.005, f0: float = 5.0, zeta: float = 0.02) -> Tuple[Any, ...]:
    """A discrete second-order system (ZOH of ω0²/(s² + 2ζω0 s + ω0²))."""
    w0 = 2 * np.pi * f0
    a = np.array([[0.0, 1.0], [-w0 ** 2, -2 * zeta * w0]])
    b = np.array([[0.0], [w0 ** 2]])
    c = np.array([[1.0, 0.0]])
    d = np.zeros((1, 1))
    ad, bd, cd, dd, _ = signal.cont2discrete((a, b, c, d), dt, method="zoh")
    return ad, bd, cd, dd, dt


def multisine(period: int, bins: np.ndarray, periods: int, seed: int = 1) -> np.ndarray:
    """A multisine of unit-amplitude tones on ``bins`` of a ``period``-sample period,
    random phases."""
    phases = np.random.default_rng(seed).uniform(0, 2 * np.pi, len(bins))
    n = np.arange(period * periods)
    return np.sin(2 * np.pi * np.outer(n, bins) / period + phases).sum(axis=1) / math.sqrt(
        len(bins))


def test_h1_estimate_of_a_resonance_from_a_multisine() -> None:
    system = resonant_system()
    ad, bd, cd, dd, dt = system
    period = 2000                       # 10 s: bins every 0.1 Hz
    bins = np.arange(1, 401)            # 0.1 … 40 Hz
    u = multisine(period, bins, 6)
    _, y, _ = signal.dlsim(system, u)
    f, h, coherence = flexarm.frequency_response_estimate(
        u[period:], y[period:, 0], dt, nperseg=period, noverlap=0, window="boxcar")
    assert f[0] == pytest.approx(0.1) and np.all(np.diff(f) > 0)
    model = LinearModel(ad, bd, cd, dd, dt=dt)
    excited = (f > 0.05) & (f < 40.05)
    mag, phase = model.frequency_response(f[excited], 0, 0)
    est = 20 * np.log10(np.abs(h[excited]))
    assert np.max(np.abs(est - mag)) < 0.5
    assert np.max(np.abs(np.degrees(np.angle(h[excited])) - ((phase + 180) % 360 - 180))) < 2
    assert np.min(coherence[excited]) > 0.99
    # Resonance: the peak of the estimate within 1 % of the model's.
    fine = np.linspace(3, 7, 40001)
    true_peak = fine[np.argmax(model.frequency_response(fine, 0, 0)[0])]
    est_peak = f[excited][np.argmax(est)]
    assert abs(est_peak - true_peak) / true_peak < 0.01
    peak_f, peak_db = FrequencyData(f[excited], h[excited]).peak(1, 20)
    assert peak_f == est_peak and peak_db == pytest.approx(est.max())


def test_h1_estimate_from_noise_with_hann_windows() -> None:
    system = resonant_system(f0=8.0, zeta=0.05)
    u = np.random.default_rng(3).standard_normal(120_000)
    _, y, _ = signal.dlsim(system, u)
    # Output noise: H1 stays unbiased, the coherence drops.
    noisy = y[:, 0] + 0.005 * np.random.default_rng(4).standard_normal(len(u))
    f, h, coherence = flexarm.frequency_response_estimate(u, noisy, system[-1], nperseg=4096)
    model = LinearModel(*system[:4], dt=system[-1])
    band = (f > 0.5) & (f < 30)
    mag, _ = model.frequency_response(f[band], 0, 0)
    assert np.max(np.abs(20 * np.log10(np.abs(h[band])) - mag)) < 1.0
    est_peak = f[band][np.argmax(np.abs(h[band]))]
    assert abs(est_peak - 8.0 * math.sqrt(1 - 2 * 0.05 ** 2)) / 8.0 < 0.01
    assert 0 <= coherence.min() and coherence.max() <= 1
    assert np.median(coherence[f > 80]) < np.median(coherence[band])


def test_h1_estimate_checks_its_arguments() -> None:
    x = np.zeros(100)
    with pytest.raises(ValueError, match="same length"):
        flexarm.frequency_response_estimate(x, np.zeros(99), 0.01)
    with pytest.raises(ValueError, match="dt"):
        flexarm.frequency_response_estimate(x, x, 0.0)
    with pytest.raises(ValueError, match="nperseg"):
        flexarm.frequency_response_estimate(x, x, 0.01, nperseg=101)
    with pytest.raises(ValueError, match="finite"):
        flexarm.frequency_response_estimate(np.full(100, np.nan), x, 0.01)
    with pytest.raises(ValueError, match="1-D"):
        flexarm.frequency_response_estimate(np.zeros((10, 10)), np.zeros((10, 10)), 0.01)


def fake_result(u: np.ndarray, q: np.ndarray, dt: float,
                time_input: np.ndarray | None = None) -> flexarm.Result:
    """A Result built from arrays (what simulate returns, without running anything)."""
    samples = len(u)
    raw: Dict[str, Any] = {
        "t": np.arange(samples) * dt, "q": q, "qd": np.gradient(q, dt, axis=0),
        "u": u, "tip": q[:, :1], "reference": np.zeros((samples, 1)),
        "error": np.zeros((samples, 1)), "energy": np.zeros(samples),
        "coordinate_names": ["theta", "delta"], "terms": {},
        "metrics": {"max_error": 0.0, "rms_error": 0.0, "error_2norm": 0.0,
                    "settling_time": None, "peak_torque": 0.0, "final_energy": 0.0},
        "diverged": False, "diverged_at": None,
    }
    if time_input is not None:
        raw["terms"] = {"time_input": time_input}
    return flexarm.Result(raw, name="fake")


def test_identify_takes_the_applied_torque_or_the_signal_and_a_coordinate() -> None:
    system = resonant_system()
    dt, period = system[-1], 2000
    w = multisine(period, np.arange(1, 401), 5)
    _, y, _ = signal.dlsim(system, w)
    q = np.column_stack([y[:, 0], 0.5 * y[:, 0]])
    # The applied torque is the signal plus a (here) constant command.
    u = (w + 3.0)[:, None]
    result = fake_result(u, q, dt, time_input=w[:, None])
    applied = flexarm.identify(result, 0, "theta", start_s=period * dt, nperseg=period,
                               noverlap=0, window="boxcar")
    assert isinstance(applied, FrequencyData)
    assert applied.output_name == "theta" and applied.input_name == "torque1"
    assert applied.source == "applied"
    direct = flexarm.frequency_response_estimate(w[period:], y[period:, 0], dt,
                                                 nperseg=period, noverlap=0, window="boxcar")
    excited = direct[0] < 40.05
    assert np.allclose(applied.frequency_hz, direct[0])
    assert np.allclose(applied.response[excited], direct[1][excited], rtol=1e-9)
    by_signal = flexarm.identify(result, 0, "delta", source="signal", start_s=period * dt,
                                 nperseg=period, noverlap=0, window="boxcar")
    assert by_signal.source == "signal"
    assert np.allclose(by_signal.response[excited], 0.5 * direct[1][excited], rtol=1e-9)
    # Index 1 is the second coordinate; the rate comes from qd.
    by_index = flexarm.identify(result, 0, 1, start_s=period * dt, nperseg=period,
                                noverlap=0, window="boxcar")
    assert by_index.output_name == "delta"
    assert np.allclose(by_index.response[excited], by_signal.response[excited], rtol=1e-9)
    name, series = result_output(result, "theta_rate")
    assert name == "theta_rate" and np.array_equal(series, result.qd[:, 0])
    with pytest.raises(ValueError, match="unknown output 'bogus'"):
        flexarm.identify(result, 0, "bogus")
    with pytest.raises(ValueError, match="input index 2 out of range"):
        flexarm.identify(result, 2, "theta")
    with pytest.raises(ValueError, match="source"):
        flexarm.identify(result, 0, "theta", source="nope")
    no_signal = fake_result(u, q, dt)
    with pytest.raises(ValueError, match="time_input"):
        flexarm.identify(no_signal, 0, "theta", source="signal")
    with pytest.raises(ValueError, match="this Result does not know its scenario"):
        flexarm.identify(no_signal, 0, "tip_y")


# ------------------------------------------------------------------------------ plots


def test_plot_bode_draws_the_model_and_the_identified_curve(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    model = mass_spring()
    f = np.logspace(0, 2, 200)
    fig = flexarm.plot_bode(model, "force", "x", freqs_hz=f)
    mag_ax, phase_ax = fig.axes
    assert mag_ax.get_xscale() == "log" and phase_ax.get_xscale() == "log"
    mag, phase = model.frequency_response(f, 0, 0)
    assert np.allclose(mag_ax.lines[0].get_ydata(), mag)
    assert np.allclose(phase_ax.lines[0].get_ydata(), phase)
    assert "force → x" in mag_ax.lines[0].get_label()
    identified = FrequencyData(f[::10], model.response(f[::10], [0], [0])[:, 0, 0] * 1.1,
                               np.ones(20), "u1", "x")
    out = tmp_path / "bode.png"
    fig = flexarm.plot_bode(model, 0, 0, freqs_hz=f, identified=identified, path=out)
    assert out.stat().st_size > 5000
    mag_ax, phase_ax = fig.axes
    assert len(mag_ax.lines) == 2
    assert np.allclose(mag_ax.lines[1].get_ydata(), mag[::10] + 20 * math.log10(1.1))
    assert np.allclose(phase_ax.lines[1].get_ydata(), phase[::10])
    # A tuple (freqs, H) alone, and default frequencies around the poles.
    fig = flexarm.plot_bode((f, np.ones_like(f)))
    assert np.allclose(fig.axes[0].lines[0].get_ydata(), 0.0)
    fig = flexarm.plot_bode(model)
    xs = fig.axes[0].lines[0].get_xdata()
    assert xs[0] < 20 / (2 * np.pi) * 0.25 and xs[-1] > 20 / (2 * np.pi) * 4
    with pytest.raises(ValueError, match="suffix"):
        flexarm.plot_bode(model, path=tmp_path / "bode")
    assert not (tmp_path / "bode").exists()


def test_plot_poles_draws_the_unit_circle_or_the_damping_lines() -> None:
    pytest.importorskip("matplotlib")
    model = mass_spring()
    fig = flexarm.plot_poles(model)
    ax = fig.axes[0]
    marks = [line for line in ax.lines if line.get_marker() == "x"]
    assert len(marks) == 1
    drawn = np.sort_complex(marks[0].get_xdata() + 1j * marks[0].get_ydata())
    assert np.allclose(drawn, np.sort_complex(model.poles()))
    assert ax.get_xlabel().startswith("Re s") and "stable" in marks[0].get_label()
    # s-plane: rays of constant damping from the origin, pairs for ζ = 0.1 … 0.9.
    rays = [line for line in ax.lines if len(line.get_xdata()) == 2
            and line.get_marker() != "x" and line.get_xdata()[1] != 0 and line.get_ydata()[1] != 0]
    assert len(rays) == 12
    zetas = sorted({round(-line.get_xdata()[1] / math.hypot(line.get_xdata()[1],
                                                            line.get_ydata()[1]), 6)
                    for line in rays})
    assert zetas == [0.1, 0.2, 0.3, 0.5, 0.7, 0.9]
    discrete = LinearModel(*signal.cont2discrete((model.a, model.b, model.c, model.d),
                                                 0.01)[:4], dt=0.01)
    ax = flexarm.plot_poles(discrete).axes[0]
    circle = max(ax.lines, key=lambda line: len(line.get_xdata()))
    radius = np.hypot(circle.get_xdata(), circle.get_ydata())
    assert np.allclose(radius, 1.0) and ax.get_xlabel() == "Re z"
    marks = [line for line in ax.lines if line.get_marker() == "x"]
    assert np.all(np.hypot(marks[0].get_xdata(), marks[0].get_ydata()) < 1)


def test_plot_mode_sweep_draws_one_line_per_mode(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    angles = np.radians([0, 30, 60, 90])
    freqs = np.array([[1.0, 5.0, 30.0], [1.1, 5.2, 31], [1.2, 5.5, 32], [1.3, 6.0, 33]])
    fig = flexarm.plot_mode_sweep(angles, freqs, coordinate="theta2",
                                  path=tmp_path / "sweep.svg")
    ax = fig.axes[0]
    assert len(ax.lines) == 3
    assert np.allclose(ax.lines[2].get_xdata(), [0, 30, 60, 90])
    assert np.allclose(ax.lines[2].get_ydata(), freqs[:, 2])
    assert "theta2 (deg)" == ax.get_xlabel() and (tmp_path / "sweep.svg").exists()
    with pytest.raises(ValueError, match="angles × modes"):
        flexarm.plot_mode_sweep(angles, freqs[:3])


BLOCKED = ("import sys; sys.modules['matplotlib'] = None; sys.modules['scipy'] = None; "
           "sys.modules['control'] = None\n")


def test_without_the_optional_packages_the_errors_say_what_to_install() -> None:
    code = BLOCKED + textwrap.dedent("""\
        import numpy as np
        import flexarm
        a = np.array([[0.0, 1.0], [-4.0, -0.4]])
        model = flexarm.LinearModel(a, [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])
        model.frequency_response([1.0, 2.0], 0, 0)          # numpy only
        model.poles(); model.pole_table()
        checks = [
            (lambda: model.to_control(), "pip install control"),
            (lambda: flexarm.frequency_response_estimate(np.ones(64), np.ones(64), 0.1),
             "pip install scipy"),
            (lambda: flexarm.plot_bode(model), "pip install 'flexarm[plot]'"),
            (lambda: flexarm.plot_poles(model), "pip install 'flexarm[plot]'"),
            (lambda: flexarm.plot_mode_sweep([0.0], [[1.0]]), "pip install 'flexarm[plot]'"),
        ]
        for call, text in checks:
            try:
                call()
            except ImportError as e:
                assert text in str(e), e
            else:
                raise AssertionError("no ImportError")
        print("ok")
    """)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert run.returncode == 0 and run.stdout.strip() == "ok", run.stdout + run.stderr


def test_scipy_is_not_a_base_dependency(repo: Path) -> None:
    import tomllib

    project = tomllib.loads((repo / "pyproject.toml").read_text())["project"]
    assert not any("scipy" in d or "control" in d for d in project["dependencies"])
    test_extra = " ".join(project["optional-dependencies"]["test"])
    assert "control>=0.9" in test_extra and "scipy" in test_extra
    assert "scipy" in " ".join(project["optional-dependencies"]["linear"])


# ------------------------------------------------------------------------------ scenarios


def test_the_closed_loop_of_eq8_at_its_final_state_is_stable() -> None:
    model = flexarm.linearize("deluca_siciliano_eq8", at="final", closed_loop=True)
    assert model.kind == "closed_loop"
    assert model.dt == pytest.approx(1e-3)
    p = model.poles()
    assert len(p) == model.n_states >= 12
    assert np.all(np.abs(p) < 1), np.abs(p).max()
    assert model.is_stable()
    point = model.operating_point
    assert point is not None and point.time_s == pytest.approx(6.0)
    assert point.q[:2] == pytest.approx([-math.pi / 4, 0.0], abs=0.5 * math.pi / 180)
    # Every pole's continuous equivalent is damped.
    assert all(r["damping_ratio"] > 0 for r in model.pole_table())


def test_the_plant_model_of_the_two_link_arm() -> None:
    model = flexarm.linearize("deluca_siciliano_eq8")
    names = list(model.coordinate_names)
    assert names == ["theta1", "theta2", "delta11", "delta12", "delta21", "delta22"]
    assert model.kind == "plant" and model.dt is None
    assert model.a.shape == (12, 12) and model.b.shape == (12, 2)
    assert list(model.output_names) == names + ["tip_x", "tip_y"]
    assert model.c.shape == (8, 12) and model.d.shape == (8, 2)
    # Mechanical structure: the positions' derivatives are the rates.
    assert np.allclose(model.a[:6, :6], 0) and np.allclose(model.a[:6, 6:], np.eye(6))
    assert np.allclose(model.b[:6], 0)
    # The coordinate outputs read the positions.
    assert np.allclose(model.c[:6], np.hstack([np.eye(6), np.zeros((6, 6))]))
    # A pose given as the pose coordinates or as {"q": ...} is the same point.
    q = [-math.pi / 4, 0.3]
    by_list = flexarm.linearize("deluca_siciliano_eq8", at=q)
    by_dict = flexarm.linearize("deluca_siciliano_eq8", at={"q": q})
    assert np.array_equal(by_list.a, by_dict.a)
    assert by_list.operating_point is not None
    assert by_list.operating_point.q[:2] == pytest.approx(q)
    assert by_list.operating_point.residual < 1e-6
    chosen = flexarm.linearize("deluca_siciliano_eq8", outputs=["tip_y", "theta2_rate"])
    assert list(chosen.output_names) == ["tip_y", "theta2_rate"]
    assert np.allclose(chosen.c[1], np.eye(12)[7])
    # Discretized at the control period, the plant's poles are e^{s dt}.
    discrete = model.discretize(1e-3)
    assert np.allclose(np.sort(np.abs(discrete.poles())),
                       np.sort(np.abs(np.exp(model.poles() * 1e-3))), rtol=1e-9)


def test_modes_of_the_two_link_arm_are_positive_and_ascending() -> None:
    for joints in ("clamped", "free"):
        modes = flexarm.modes("deluca_siciliano_eq8", at={"q": [-math.pi / 4, 0.0]},
                              joints=joints)
        f = modes.frequency_hz
        assert len(f) >= 2 and np.all(f > 0) and np.all(np.diff(f) >= 0), f
        assert modes.shapes.shape == (len(modes.coordinate_names), len(f))
        assert modes.tip is not None and modes.tip.shape == (2, len(f))
        assert np.allclose(np.max(np.abs(modes.shapes), axis=0), 1.0)
        assert np.allclose(modes.shapes[np.argmax(np.abs(modes.shapes), axis=0),
                                        np.arange(len(f))], 1.0)
        assert np.all(np.isfinite(modes.damping_ratio))
    clamped = flexarm.modes("deluca_siciliano_eq8", joints="clamped")
    # Clamped joints: the joint angles do not move in any mode.
    theta = [clamped.coordinate_names.index(n) for n in ("theta1", "theta2")]
    assert np.allclose(clamped.shapes[theta], 0.0, atol=1e-12)


def test_modes_sweep_is_modes_at_each_angle() -> None:
    angles = np.radians([0.0, 45.0, 90.0])
    sweep = flexarm.modes_sweep("deluca_siciliano_eq8", "theta2", angles)
    assert sweep.shape[0] == 3
    initial = flexarm.load_scenario("deluca_siciliano_eq8")["initial_state"]["q"]
    for row, angle in zip(sweep, angles):
        expected = flexarm.modes("deluca_siciliano_eq8", at={"q": [initial[0], angle]})
        assert np.allclose(row, expected.frequency_hz, rtol=1e-12)
    # The elbow angle changes the coupled arm's frequencies.
    assert not np.allclose(sweep[0], sweep[2], rtol=1e-3)
    with pytest.raises(ScenarioError) as e:
        flexarm.modes_sweep("deluca_siciliano_eq8", "delta11", angles)
    assert e.value.path == "modes_sweep.coordinate"


@pytest.mark.parametrize("call, path", [
    (lambda: flexarm.linearize("deluca_siciliano_eq8", at="middle"), "linearize.at"),
    (lambda: flexarm.linearize("deluca_siciliano_eq8", at=object()), "linearize.at"),
    (lambda: flexarm.linearize("deluca_siciliano_eq8", at={"q": [0.0, math.nan]}),
     "linearize.at.q[1]"),
    (lambda: flexarm.linearize("deluca_siciliano_eq8", outputs=["tip_x", "theta1", "bogus"]),
     "linearize.outputs[2]"),
    (lambda: flexarm.linearize("deluca_siciliano_eq8", outputs=["tip_x", 3]),
     "linearize.outputs[1]"),
    (lambda: flexarm.modes("deluca_siciliano_eq8", joints="locked"), "modes.joints"),
    (lambda: flexarm.modes("deluca_siciliano_eq8", joints=1), "modes.joints"),
    (lambda: flexarm.modes("deluca_siciliano_eq8", at="middle"), "modes.at"),
    (lambda: flexarm.modes("deluca_siciliano_eq8", at={"q": [0.0]}), "modes.at"),
    (lambda: flexarm.modes_sweep("deluca_siciliano_eq8", "theta2", [0.0], joints="locked"),
     "modes_sweep.joints"),
    (lambda: flexarm.linearize("deluca_siciliano_eq8", outputs=["moment1@99"]),
     "linearize.outputs[0]"),
])
def test_bad_requests_name_their_path(call: Any, path: str) -> None:
    with pytest.raises(ScenarioError) as e:
        call()
    assert e.value.path.startswith(path), (e.value.path, str(e.value))
    assert path in str(e.value)


def test_a_pose_of_the_wrong_length_is_named() -> None:
    with pytest.raises(ScenarioError) as e:
        flexarm.linearize("deluca_siciliano_eq8", at={"q": [0.0, 0.0, 0.0]})
    assert e.value.path.startswith("linearize.at")


def test_linearize_takes_every_form_of_scenario(tmp_path: Path) -> None:
    from_name = flexarm.linearize("deluca_siciliano_eq8")
    path = tmp_path / "s.json"
    path.write_text(json.dumps(flexarm.load_scenario("deluca_siciliano_eq8")))
    for scenario in (flexarm.load_scenario("deluca_siciliano_eq8"), path, str(path)):
        assert np.array_equal(flexarm.linearize(scenario).a, from_name.a)
    assert from_name.name == "deluca_siciliano_eq8"
    with pytest.raises(ScenarioError, match="unknown scenario name"):
        flexarm.linearize("no_such_scenario")


# The identified-vs-model frequency response (issue 12) is python/tests/
# test_identification_vs_model.py: a multisine held over each control period, so the model's
# zero-order hold is matched exactly.


def test_closed_loop_models_state_names_reach_python_control() -> None:
    control = pytest.importorskip("control")
    model = flexarm.linearize("deluca_siciliano_eq8", at="final", closed_loop=True)
    system = model.to_control()
    assert system.dt == model.dt and system.nstates == model.n_states
    assert list(system.state_labels) == [n.replace(".", "_") for n in model.state_names]
    assert np.allclose(np.sort_complex(control.poles(system)), np.sort_complex(model.poles()))
    f = np.array([0.5, 2.0, 9.0])
    ours = model.response(f, [0], ["tip_y"])[:, 0, 0]
    theirs = control.frequency_response(system[model.output_index("tip_y"), 0],
                                        2 * np.pi * f).complex
    assert np.allclose(np.asarray(theirs).ravel(), ours, rtol=1e-9)


def test_plant_poles_agree_with_free_modes() -> None:
    # The plant held at its equilibrium torque is the arm with free joints: each lightly
    # damped pole pair of A sits at a free mode's frequency (damping moves it by < 1 %).
    plant = flexarm.linearize("deluca_siciliano_eq8", at={"q": [-math.pi / 4, 0.0]})
    free = flexarm.modes("deluca_siciliano_eq8", at={"q": [-math.pi / 4, 0.0]}, joints="free")
    from_a = plant.modes()
    assert len(from_a) == len(free) == 6
    assert np.allclose(from_a.frequency_hz, free.frequency_hz, rtol=1e-2)
    assert np.allclose(from_a.damping_ratio, free.damping_ratio, rtol=0.05, atol=1e-3)
