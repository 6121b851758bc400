"""Identified versus model frequency response (issue 12, "must show"): the first two resonance
frequencies within 1 %, the magnitude within 1 dB and the phase within 5° between 0.2 and 20 Hz
away from anti-resonances, on the one-link Feliu arm (``feliu_joint_pd``) and on the two-link
De Luca–Siciliano arm (``deluca_siciliano_eq8``).

**Identified in closed loop**, about the set point. The model is
``flexarm.linearize(scenario, at="final", closed_loop=True)``: discrete at the 1 kHz control
period, its input a torque added to the law's command — exactly the scenario's
``disturbance``. The experiment is a simulation of the same scenario started *at* that model's
operating point (``initial_state`` from its ``q``, ``qd``), excited on actuator 1 by a small
periodic multisine disturbance, and the H1 estimate (``flexarm.frequency_response_estimate``,
one boxcar Welch segment per period, no overlap, the first period(s) dropped as transient),
read at the multisine's tones only. Outputs: tip_y (two-link), tip_angle and theta1 (Feliu).

Experiment design, and why:

* **Periodic multisine, whole periods.** Tones on every bin of a 20 s period (0.05 Hz apart)
  from 0.2 to 25 Hz, random phases. With whole periods past the transient and a boxcar window
  the estimate at a tone has no leakage: what is left is the model's error, not the
  estimator's. The period starts where the multisine's primitive crosses zero, so that a slow
  pole integrating the torque (the friction case's 17 s creep) starts near its periodic steady
  state. One caveat: nonlinear distortion is periodic too, so the coherence stays at 1 and does
  not flag it — the amplitude must be chosen (below), and the friction test shows coherence
  0.9999996 beside a 29 dB error.
* **Held per control period** (the model's zero-order hold). A signal of time (``chirp``,
  ``multisine``) is evaluated at the integrator's stage times, while the model holds its input
  over each period: the sampled response to a smooth signal is the held one times
  ``e^{jωT/2} / sinc(ωT/2)`` — a 3.6° lead at 20 Hz and 1 kHz, most of the 5° budget
  (``test_a_signal_of_time_leads_the_held_model_by_half_a_period`` measures 3.58°). So the
  excitation is a ``table`` (linear interpolation) with two points per sample time,
  ``t_k ∓ ε``, ε = 0.1 µs: constant at ``w_k`` over each period but for 0.2 µs about each
  sample time. RK4 evaluates the signal at ``t_k`` itself twice — last stage of one period,
  first stage of the next — and reads the mean of the two periods' values there (robust to
  round-off in the stage times). That costs ``(1 − cos ωT) / (6 m)`` of magnitude with m
  sub-steps per period, zero phase to first order: 0.011 dB at 20 Hz with
  ``deluca_siciliano_eq8``'s one sub-step, 0.0014 dB with ``feliu_joint_pd``'s eight. The
  estimate's input is the held sequence ``w_k`` (``terms["time_input"]`` at ``t_k`` is that
  mean, half a sample late). The ~10⁵ table points go in as a CSV file, several times faster
  than through the scenario dict.
* **Amplitude.** Two-link arm: 1e-4 N m rms. Its tip_y response at the second resonance is
  47 dB below the first, and that peak is flat (0.005 dB within ±0.05 Hz): at 0.01 N m rms the
  distortion of the large 0.9 Hz motion is a 5e-4 relative ripple there, which moves that peak
  by up to 0.3 %; at 1e-4 N m the ripple is at its 1e-5 floor. (At 0.1 N m the magnitude and
  phase errors reach 0.06 dB / 0.7°, at 1 N m 0.6 dB / 7.5°.) The Feliu arm (horizontal, no
  gravity) is linear to 4e-5 dB from 2e-4 to 2e-2 N m rms: 2 mN m.
* **Resonances**: the first two local maxima of |H| with a prominence of at least 1 dB (the
  Feliu hub angle has a 0.005 dB hump at 0.41 Hz that is no resonance) — the model's on a grid
  of 10⁵ log-spaced frequencies refined between its neighbours, the identified ones found
  among the tones alone (not seeded by the model), refined by a cubic spline of the dB values
  through ±4 tones. Anti-resonances are the minima of the model's |H|; tones within ±10 % of
  one are left out of the magnitude and phase check, as are tones with coherence ≤ 0.99.

**Feliu's joint friction.** The shipped arm has Coulomb friction regularized by a tanh over
v_s = 1 mrad/s. Linearized at rest it is a viscous F_c/v_s = 400 N m s/rad: the hub is all but
locked, the closed loop is the clamped arm plus a 17 s creep pole, and the PD — what a
closed-loop response is about — has almost no say. The bound test therefore removes the
friction (``_scenario(..., friction=False)``): that is the loop the law was designed for. With
the friction kept (``test_with_coulomb_friction_a_small_disturbance_sees_the_locked_hub``), a
1 mN m rms disturbance (hub velocity ≈ 3 µrad/s ≪ v_s) identifies the friction-linearized
model within the same bounds — resonances at the clamped modes, 2.00 / 20.85 Hz, not the
frictionless loop's 1.52 / 20.99 Hz — once 80 s of creep transient are dropped; at 0.3 N m rms,
near F_c = 0.4 N m, the hub slips and the estimate leaves the model by 29 dB.

Measured when written (identified vs model; magnitude and phase: max over the checked tones):

| arm, output | resonances: model, error | magnitude | phase |
|---|---|---|---|
| two-link, torque 1 → tip_y | 0.9108 Hz −0.013 %, 9.3753 Hz −0.031 % | 0.011 dB | 0.079° |
| Feliu, no friction, → tip_angle | 1.5173 Hz −0.002 %, 20.992 Hz +0.0004 % | 2.3e-5 dB | 0.0024° |
| Feliu, no friction, → theta1 | 2.9668 Hz +0.0003 %, 21.215 Hz +0.0005 % | 2.0e-5 dB | 0.0023° |
| Feliu, friction, tip_angle | 1.9976 Hz +0.052 %, 20.846 Hz +0.0003 % | 0.0014 dB | 0.010° |

The two-link arm's residue is the sample-time mean above (0.011 dB at 20 Hz) and RK4 with one
sub-step (with 8 sub-steps: 0.006 dB / 0.07°). The +0.052 % of the friction case's 2 Hz peak is
the spline's: that peak is 0.048 Hz wide (ζ = 0.012), one tone spacing, and the same spline
through the model's own values at the tones puts it at the same place.
"""

from __future__ import annotations

import functools
import math
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Tuple, cast

import numpy as np
import pytest

import flexarm
from flexarm import LinearModel
from flexarm.identification import result_output

pytest.importorskip("scipy.signal")  # the H1 estimate and the spline need scipy
from scipy.interpolate import CubicSpline  # noqa: E402
from scipy.signal import find_peaks  # noqa: E402

#: The multisine's period (s): its tones are 1/PERIOD_S = 0.05 Hz apart.
PERIOD_S = 20.0
#: The band of the tones (Hz): up to 25 Hz to see the Feliu arm's 21 Hz resonance whole.
TONES_HZ = (0.2, 25.0)
#: The band the magnitude and phase are checked in (Hz), the issue's.
CHECK_HZ = (0.2, 20.0)
#: Half-width of the excluded neighbourhood of an anti-resonance (relative).
ANTI_MARGIN = 0.10
#: The issue's bounds.
PEAK_REL, MAG_DB, PHASE_DEG = 0.01, 1.0, 5.0
#: How far a local maximum of |H| must stand out to be a resonance (dB).
PROMINENCE_DB = 1.0
#: Where the table's value switches: ε either side of each sample time (s).
EPS_S = 1e-7


def _peaks(values: np.ndarray, minima: bool = False) -> List[int]:
    """Indices of the interior local maxima (minima) of ``values``."""
    v = -values if minima else values
    return [i for i in range(1, len(v) - 1) if v[i] > v[i - 1] and v[i] >= v[i + 1]]


def _resonances(db: np.ndarray) -> List[int]:
    """Indices of the resonances of a magnitude curve (dB): its local maxima that stand out by
    at least PROMINENCE_DB (scipy's prominence) — not a 0.005 dB hump, nor a ripple."""
    found, _ = find_peaks(db, prominence=PROMINENCE_DB)
    return [int(i) for i in found]


def _scenario(name: str, friction: bool = True) -> Dict[str, Any]:
    """The shipped scenario as a dict, its paper checks dropped; ``friction=False`` removes
    the Feliu arm's tanh Coulomb joint friction (see the module docstring: linearized at rest
    it locks the hub, so the closed loop would be the clamped arm and not the PD's loop)."""
    scenario: Dict[str, Any] = dict(flexarm.load_scenario(name))
    scenario.pop("validation", None)
    if not friction:
        scenario["plant"] = {k: v for k, v in scenario["plant"].items()
                             if k != "joint_friction"}
    return scenario


def _typed(scenario: Dict[str, Any]) -> flexarm.ScenarioDict:
    """A scenario dict edited here, as the typed dict flexarm's functions take."""
    return cast(flexarm.ScenarioDict, scenario)


def _held_table(w: np.ndarray, dt: float, directory: Path) -> Dict[str, Any]:
    """A ``table`` signal constant at ``w[k]`` over [k dt, (k+1) dt) (the model's zero-order
    hold) but for ε either side of each sample time, where it ramps from one value to the next
    (so at a sample time itself it reads the mean of the two). Written as a CSV file in
    ``directory``: ~10⁵ points go through a file several times faster than through the
    scenario dict (whose every number Python checks)."""
    t = np.arange(len(w)) * dt
    rows = np.empty((2 * len(w), 2))
    rows[0::2, 0], rows[1::2, 0] = t - EPS_S, t + EPS_S
    rows[0::2, 1], rows[1::2, 1] = np.concatenate([[0.0], w[:-1]]), w
    path = directory / "held_multisine.csv"
    path.write_text("time_s,torque_nm\n" + "%.17g,%.17g\n" * len(rows) % tuple(rows.ravel()))
    return {"kind": "table", "file": str(path)}


def _multisine_period(n: int, bins: np.ndarray, phases: np.ndarray) -> np.ndarray:
    """One period of n samples of Σ sin(2π b k / n + φ_b) over the bins b (by inverse FFT),
    rotated to start where its running sum (the primitive, less its mean) is nearest zero.
    A slow pole that integrates the torque — the friction's creep, 17 s — then starts near its
    periodic steady state instead of a transient that leaks into every tone."""
    spectrum = np.zeros(n // 2 + 1, dtype=np.complex128)
    spectrum[bins] = 0.5 * n * np.exp(1j * (phases - 0.5 * math.pi))
    period = np.fft.irfft(spectrum, n)
    primitive = np.cumsum(period)
    return np.asarray(np.roll(period, -int(np.argmin(np.abs(primitive - primitive.mean())))))


def _tone_bins() -> np.ndarray:
    return np.arange(round(TONES_HZ[0] * PERIOD_S), round(TONES_HZ[1] * PERIOD_S) + 1)


@dataclass(frozen=True)
class Experiment:
    """An identified closed-loop response and the model it is compared with: ``f`` the tones
    (Hz), ``h`` the identified response at them, per output, and their coherence."""

    model: LinearModel
    f: np.ndarray
    h: Dict[str, np.ndarray]
    coherence: Dict[str, np.ndarray]


def _output_series(result: flexarm.Result, output: str) -> np.ndarray:
    """A recorded output: a coordinate, tip_y, or tip_angle = atan2 of the tip (as the
    model's output is defined)."""
    if output == "tip_angle":
        x = result_output(result, "tip_x")[1]
        y = result_output(result, "tip_y")[1]
        return np.asarray(np.arctan2(y, x))
    return result_output(result, output)[1]


@functools.lru_cache(maxsize=None)
def _experiment(name: str, outputs: Tuple[str, ...], rms_nm: float, friction: bool = True,
                dropped: int = 1, measured: int = 3, seed: int = 12) -> Experiment:
    """Linearize ``name`` in closed loop at its final state, then simulate it from that
    operating point with a held multisine disturbance of ``rms_nm`` on actuator 1 for
    ``dropped + measured`` periods, and estimate H1 from the last ``measured``."""
    scenario = _scenario(name, friction)
    # Linearized without the disturbance: a disturbance's value at the end would move the
    # fixed point.
    model = flexarm.linearize(_typed(scenario), at="final", closed_loop=True,
                              outputs=list(outputs))
    assert model.dt is not None and model.is_stable()
    point = model.operating_point
    assert point is not None and point.residual < 1e-12
    dt = model.dt
    n = round(PERIOD_S / dt)
    total = (dropped + measured) * n
    bins = _tone_bins()
    phases = np.random.default_rng(seed).uniform(0.0, 2 * math.pi, len(bins))
    k = np.arange(total + 1)
    w = np.resize(_multisine_period(n, bins, phases), total + 1)  # + the final sample
    w *= rms_nm / math.sqrt(len(bins) / 2)
    others = [{"kind": "constant", "value": 0.0}] * (model.n_inputs - 1)
    scenario["initial_state"] = {"q": point.q.tolist(), "qd": point.qd.tolist()}
    scenario["duration_s"] = total * dt
    h: Dict[str, np.ndarray] = {}
    coherence: Dict[str, np.ndarray] = {}
    f = np.empty(0)
    keep = slice(dropped * n, total)
    with tempfile.TemporaryDirectory() as directory:
        scenario["disturbance"] = {"signals": [_held_table(w, dt, Path(directory))] + others}
        result = flexarm.simulate(_typed(scenario))
        assert not result.diverged
        assert len(result.t) == total + 1 and np.allclose(result.t, k * dt)
        # The tip comes from flexarm.shapes, which rebuilds the scenario: the file must exist.
        series = {output: _output_series(result, output) for output in outputs}
    for output, y in series.items():
        freqs, hh, coh = flexarm.frequency_response_estimate(
            w[keep], y[keep], dt, nperseg=n, noverlap=0, window="boxcar")
        tones = np.isin(np.round(freqs * PERIOD_S).astype(int), bins)
        f, h[output], coherence[output] = freqs[tones], hh[tones], coh[tones]
    assert len(f) == len(bins)
    return Experiment(model, f, h, coherence)


@dataclass(frozen=True)
class Errors:
    model_peaks_hz: Tuple[float, ...]
    identified_peaks_hz: Tuple[float, ...]
    peak_rel: Tuple[float, ...]
    anti_resonances_hz: Tuple[float, ...]
    checked: int
    in_band: int
    max_db: float
    max_deg: float
    worst_db_hz: float
    worst_deg_hz: float

    def __str__(self) -> str:
        peaks = ", ".join(f"{m:.4f} Hz → {i:.4f} Hz ({100 * r:+.4f} %)" for m, i, r in
                          zip(self.model_peaks_hz, self.identified_peaks_hz, self.peak_rel))
        antis = ", ".join(f"{a:.3f}" for a in self.anti_resonances_hz)
        return (f"resonances {peaks}; anti-resonances {antis} Hz; {self.checked}/"
                f"{self.in_band} tones checked; max |ΔdB| {self.max_db:.3g} at "
                f"{self.worst_db_hz:.2f} Hz, max |Δphase| {self.max_deg:.3g}° at "
                f"{self.worst_deg_hz:.2f} Hz")


def _identified_peak(f: np.ndarray, db: np.ndarray, j: int) -> float:
    """The maximum of a cubic spline through the dB values of the tones j ± 4."""
    window = slice(max(j - 4, 0), min(j + 5, len(f)))
    spline = CubicSpline(f[window], db[window])
    fine = np.linspace(f[window][0], f[window][-1], 20001)
    return float(fine[int(np.argmax(spline(fine)))])


def _model_peak(model: LinearModel, output: str, lo: float, hi: float) -> float:
    """The model's |H| maximum between two grid points about a grid peak, to 1e-7 relative."""
    fine = np.linspace(lo, hi, 2001)
    db, _ = model.frequency_response(fine, 0, output)
    return float(fine[int(np.argmax(db))])


def _compare(experiment: Experiment, output: str) -> Errors:
    model, f = experiment.model, experiment.f
    h, coherence = experiment.h[output], experiment.coherence[output]
    grid = np.logspace(math.log10(0.1), math.log10(TONES_HZ[1]), 100_001)
    grid_db, _ = model.frequency_response(grid, 0, output)
    model_peaks = [_model_peak(model, output, grid[i - 1], grid[i + 1])
                   for i in _resonances(grid_db)[:2]]
    anti = grid[_peaks(grid_db, minima=True)]
    db = 20 * np.log10(np.abs(h))
    identified = [_identified_peak(f, db, j) for j in _resonances(db)[:2]]
    rel = tuple(i / m - 1 for i, m in zip(identified, model_peaks))
    band = (f >= CHECK_HZ[0] - 1e-9) & (f <= CHECK_HZ[1] + 1e-9)
    away = np.all(np.abs(f[:, None] / anti[None, :] - 1) > ANTI_MARGIN, axis=1) \
        if len(anti) else np.ones(len(f), dtype=bool)
    checked = band & away & (coherence > 0.99)
    ratio = h[checked] / model.response(f[checked], [0], [output])[:, 0, 0]
    d_db = np.abs(20 * np.log10(np.abs(ratio)))
    d_deg = np.abs(np.degrees(np.angle(ratio)))  # wrapped to ±180°
    assert len(model_peaks) == 2 and len(identified) == 2, (model_peaks, identified)
    return Errors(tuple(float(x) for x in model_peaks), tuple(identified), rel,
                  tuple(float(a) for a in anti), int(np.count_nonzero(checked)),
                  int(np.count_nonzero(band)), float(d_db.max()), float(d_deg.max()),
                  float(f[checked][np.argmax(d_db)]), float(f[checked][np.argmax(d_deg)]))


def _assert_within_the_issue_bounds(experiment: Experiment, output: str) -> Errors:
    coherence = experiment.coherence[output]
    # Nearly every tone is usable: the coherence filter does not quietly empty the check.
    assert np.count_nonzero(coherence > 0.99) >= 0.95 * len(coherence), coherence.min()
    errors = _compare(experiment, output)
    assert errors.checked >= 0.5 * errors.in_band, str(errors)
    assert all(abs(r) < PEAK_REL for r in errors.peak_rel), str(errors)
    assert errors.max_db < MAG_DB, str(errors)
    assert errors.max_deg < PHASE_DEG, str(errors)
    print(f"{experiment.model.name} {output}: {errors}")
    return errors


# ------------------------------------------------------------------------------------- tests

#: (scenario, outputs, rms of the disturbance in N m).
TWO_LINK = ("deluca_siciliano_eq8", ("tip_y",), 1e-4)
FELIU = ("feliu_joint_pd", ("tip_angle", "theta1"), 0.002)


@pytest.mark.parametrize("name, outputs, rms, output", [
    (*TWO_LINK, "tip_y"),        # resonances 0.911, 9.375 Hz; anti-resonances 0.43, 7.68 Hz
    (*FELIU, "tip_angle"),       # resonances 1.517, 20.99 Hz; anti-resonance 15.85 Hz
    (*FELIU, "theta1"),          # resonances 2.97, 21.21 Hz; anti-resonances 2.00, 20.75 Hz
], ids=["two_link-tip_y", "feliu-tip_angle", "feliu-theta1"])
def test_identified_closed_loop_response_matches_the_model(name: str, outputs: Tuple[str, ...],
                                                           rms: float, output: str) -> None:
    """Identified in closed loop about the set point (see the module docstring), the Feliu
    arm without its joint friction: the first two resonances within 1 %, magnitude within
    1 dB, phase within 5° from 0.2 to 20 Hz, ±10 % away from anti-resonances."""
    experiment = _experiment(name, outputs, rms, friction=name != "feliu_joint_pd")
    errors = _assert_within_the_issue_bounds(experiment, output)
    # Far inside the bounds: what is left is RK4 and the sample-time mean of the held table,
    # not the estimator (a change here is a real change).
    assert errors.max_db < 0.05 and errors.max_deg < 0.5, str(errors)
    assert all(abs(r) < 1e-3 for r in errors.peak_rel), str(errors)


def continuous_rates(model: LinearModel) -> np.ndarray:
    """|s|/2π (Hz) of the model's poles' continuous equivalents."""
    s = model.continuous_poles()
    return np.asarray(np.abs(s) / (2 * math.pi))


def test_with_coulomb_friction_a_small_disturbance_sees_the_locked_hub() -> None:
    """The shipped Feliu arm, its tanh joint friction kept. Linearized at rest the friction is
    a viscous F_c/v_s = 400 N m s/rad: the model's resonances are the clamped arm's (2.00,
    20.85 Hz) and a real pole sits at 0.0092 Hz (a 17 s creep). A 1 mN m rms disturbance keeps
    the hub's velocity far below v_s, and once the creep's transient has gone (four periods,
    80 s, dropped) the identified response meets the issue's bounds against that model. At
    0.3 N m rms the hub slips (F_c = 0.4 N m): the estimate leaves the model by more than 3 dB —
    with a coherence still near 1, since the distortion is periodic like the excitation."""
    locked = _experiment("feliu_joint_pd", ("tip_angle",), 0.001, friction=True, dropped=4,
                         measured=2)
    creep = continuous_rates(locked.model)
    assert np.min(creep) < 0.02, creep  # the creep pole, Hz
    frictionless = flexarm.linearize(_typed(_scenario("feliu_joint_pd", friction=False)),
                                     at="final", closed_loop=True, outputs=["tip_angle"])
    errors = _assert_within_the_issue_bounds(locked, "tip_angle")
    assert abs(errors.model_peaks_hz[0] - 2.0) < 0.01, str(errors)  # the clamped first mode
    free_db, _ = frictionless.frequency_response(locked.f, 0, "tip_angle")
    locked_db = 20 * np.log10(np.abs(locked.h["tip_angle"]))
    assert np.max(np.abs(locked_db - free_db)) > 10.0  # not the frictionless loop's response

    slipping = _experiment("feliu_joint_pd", ("tip_angle",), 0.3, friction=True, dropped=1,
                           measured=2)
    assert np.min(slipping.coherence["tip_angle"]) > 0.99
    with pytest.raises(AssertionError):
        _assert_within_the_issue_bounds(slipping, "tip_angle")
    ratio = slipping.h["tip_angle"] / \
        slipping.model.response(slipping.f, [0], ["tip_angle"])[:, 0, 0]
    assert np.max(np.abs(20 * np.log10(np.abs(ratio)))) > 3.0


def test_a_signal_of_time_leads_the_held_model_by_half_a_period() -> None:
    """The zero-order hold, quantified: the same closed loop (Feliu, no friction) excited by
    the ``multisine`` kind — a signal of time, evaluated at the integrator's stage times, not
    held — identifies as the held model times e^{jωT/2} / sinc(ωT/2): a phase lead of
    180° f T, 3.6° at 20 Hz at 1 kHz (measured 3.58°), and +0.006 dB. Corrected by that
    factor it agrees to 0.02° and 2e-4 dB; uncorrected it would use 3.6° of the issue's 5°."""
    scenario = _scenario("feliu_joint_pd", friction=False)
    model = flexarm.linearize(_typed(scenario), at="final", closed_loop=True,
                              outputs=["tip_angle"])
    assert model.dt is not None and model.operating_point is not None
    dt = model.dt
    n = round(PERIOD_S / dt)
    # 16 components (the kind's limit), on the period's bins, log-spaced 0.2 … 20 Hz.
    bins = np.unique(np.round(np.geomspace(CHECK_HZ[0], CHECK_HZ[1], 16) * PERIOD_S))
    phases = np.random.default_rng(3).uniform(0.0, 2 * math.pi, len(bins))
    amplitude = 0.002 / math.sqrt(len(bins) / 2)
    scenario["disturbance"] = {"signals": [{
        "kind": "multisine", "amplitudes": [amplitude] * len(bins),
        "frequencies_hz": (bins / PERIOD_S).tolist(), "phases_rad": phases.tolist()}]}
    scenario["initial_state"] = {"q": model.operating_point.q.tolist(),
                                 "qd": model.operating_point.qd.tolist()}
    scenario["duration_s"] = 3 * PERIOD_S
    result = flexarm.simulate(_typed(scenario))
    assert not result.diverged
    keep = slice(n, 3 * n)
    w = np.asarray(result.terms["time_input"])[keep, 0]  # the signal at the sample times
    y = _output_series(result, "tip_angle")[keep]
    freqs, h, coherence = flexarm.frequency_response_estimate(w, y, dt, nperseg=n,
                                                              noverlap=0, window="boxcar")
    tones = np.isin(np.round(freqs * PERIOD_S).astype(int), bins)
    f, h = freqs[tones], h[tones]
    assert len(f) == len(bins) and np.min(coherence[tones]) > 0.99
    ratio = h / model.response(f, [0], ["tip_angle"])[:, 0, 0]
    half = math.pi * f * dt  # ωT/2
    lead = np.degrees(np.angle(ratio))
    assert np.allclose(lead, np.degrees(half), atol=0.05), (f, lead - np.degrees(half))
    assert abs(lead[-1] - 3.6) < 0.1  # at 20 Hz
    corrected = ratio * np.sinc(half / math.pi) / np.exp(1j * half)  # np.sinc(x) = sin πx/πx
    assert np.max(np.abs(20 * np.log10(np.abs(corrected)))) < 0.005
    assert np.max(np.abs(np.degrees(np.angle(corrected)))) < 0.05
