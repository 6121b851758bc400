"""Frequency responses identified from simulated (or measured) input/output records.

:func:`frequency_response_estimate` is the H1 estimate ``H = P_xy / P_xx`` of two sampled
signals from Welch-averaged cross and auto spectra (``scipy.signal.csd`` / ``welch``), with the
coherence ``|P_xy|² / (P_xx P_yy)``. :func:`identify` applies it to a :class:`flexarm.Result`
of a run excited by an ``open_loop`` or ``disturbance`` chirp or multisine (docs/scenarios.md)
and returns a :class:`FrequencyData` to overlay on the model's (:func:`flexarm.plot_bode`).

scipy is optional: ``pip install scipy`` (or ``pip install 'flexarm[linear]'``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Optional, Tuple, Union

import numpy as np

from ._core import Result
from .linear import _frozen, magnitude_db, need, phase_deg

__all__ = ["FrequencyData", "frequency_response_estimate", "identify"]


@dataclass(frozen=True, eq=False)
class FrequencyData:
    """A frequency response on a grid: ``frequency_hz`` (1-D, Hz), ``response`` (complex, one
    value per frequency) and, when estimated, ``coherence`` (0–1: how much of the output's
    power the input explains linearly; low values mark unreliable points)."""

    frequency_hz: np.ndarray
    response: np.ndarray
    coherence: Optional[np.ndarray] = None
    input_name: str = ""
    output_name: str = ""
    #: Where the input series came from: ``"applied"`` or ``"signal"`` (see :func:`identify`).
    source: str = ""

    def __post_init__(self) -> None:
        f = _frozen(self.frequency_hz, 1, "frequency_hz")
        h = np.array(self.response, dtype=np.complex128, copy=True)
        if h.shape != f.shape:
            raise ValueError(f"response must have one value per frequency ({f.shape}), got "
                             f"shape {h.shape}")
        h.flags.writeable = False
        object.__setattr__(self, "frequency_hz", f)
        object.__setattr__(self, "response", h)
        if self.coherence is not None:
            object.__setattr__(self, "coherence", _frozen(self.coherence, 1, "coherence"))

    @property
    def magnitude_db(self) -> np.ndarray:
        """20 log₁₀|H| (dB)."""
        return magnitude_db(self.response)

    @property
    def phase_deg(self) -> np.ndarray:
        """The phase of H (deg), unwrapped along the frequencies."""
        return phase_deg(self.response)

    def peak(self, fmin: float = 0.0, fmax: float = math.inf) -> Tuple[float, float]:
        """(frequency Hz, magnitude dB) of the largest |H| between ``fmin`` and ``fmax``."""
        inside = (self.frequency_hz >= fmin) & (self.frequency_hz <= fmax)
        if not np.any(inside):
            raise ValueError(f"no frequency between {fmin} and {fmax} Hz")
        k = np.flatnonzero(inside)[int(np.argmax(np.abs(self.response[inside])))]
        return float(self.frequency_hz[k]), float(self.magnitude_db[k])


def _series(values: Any, what: str) -> np.ndarray:
    x = np.asarray(values, dtype=np.float64)
    if x.ndim != 1:
        raise ValueError(f"{what} must be 1-D (one value per sample), got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{what} must be finite")
    return x


def default_nperseg(samples: int) -> int:
    """The Welch segment length used by default: the largest power of two ≤ a quarter of
    the record (at least 16 samples, at most the record)."""
    if samples < 16:
        return samples
    return int(min(samples, max(16, 2 ** int(math.floor(math.log2(samples / 4))))))


def frequency_response_estimate(
    input: Any,
    output: Any,
    dt: float,
    nperseg: Optional[int] = None,
    noverlap: Optional[int] = None,
    window: Union[str, Tuple[Any, ...], Any] = "hann",
    detrend: Union[str, bool] = "constant",
) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The H1 estimate of the frequency response from ``input`` to ``output`` (1-D, sampled
    every ``dt`` s): ``(freqs_hz, H, coherence)`` with ``H = P_yx / P_xx`` — the Welch
    cross spectrum of input and output over the input's auto spectrum — and the coherence
    ``|P_yx|² / (P_xx P_yy)``, at the positive frequencies of a segment of ``nperseg``
    samples (default :func:`default_nperseg`; the zero-frequency bin, emptied by detrending,
    is left out).

    ``window``, ``noverlap`` and ``detrend`` go to ``scipy.signal`` (Hann, half-overlapping
    segments, mean removed). For a periodic excitation (a multisine whose tones sit on the
    bins of a period of ``nperseg`` samples) ``window="boxcar", noverlap=0`` and a record of
    whole periods past the transient give the response at the tones without leakage. H1 is
    unbiased by noise on the output, not on the input. Needs scipy (``pip install scipy``).
    """
    signal = need("scipy.signal", "flexarm.frequency_response_estimate", package="scipy")
    x = _series(input, "input")
    y = _series(output, "output")
    if len(x) != len(y):
        raise ValueError(f"input and output must have the same length, got {len(x)} and "
                         f"{len(y)}")
    period = float(dt)
    if not (math.isfinite(period) and period > 0):
        raise ValueError(f"dt must be a sample period > 0 (s), got {dt!r}")
    segment = default_nperseg(len(x)) if nperseg is None else int(nperseg)
    if segment < 4 or segment > len(x):
        raise ValueError(f"nperseg must be between 4 and the record's {len(x)} samples, got "
                         f"{segment}")
    fs = 1.0 / period
    options = dict(fs=fs, window=window, nperseg=segment, noverlap=noverlap, detrend=detrend)
    f, pxx = signal.welch(x, **options)
    _, pyy = signal.welch(y, **options)
    _, pxy = signal.csd(x, y, **options)  # E[conj(X) Y]
    keep = f > 0
    f, pxx, pyy, pxy = f[keep], pxx[keep], pyy[keep], pxy[keep]
    with np.errstate(divide="ignore", invalid="ignore"):
        h = pxy / pxx
        coherence = np.abs(pxy) ** 2 / (pxx * pyy)
    return (np.asarray(f, dtype=np.float64), np.asarray(h, dtype=np.complex128),
            np.asarray(np.clip(np.nan_to_num(coherence, nan=0.0), 0.0, 1.0),
                       dtype=np.float64))


_TIP = ("tip_x", "tip_y")


def result_output(result: Result, output: Union[int, str]) -> Tuple[str, np.ndarray]:
    """(name, series) of an output of a recorded run: a coordinate (``"theta1"``, a column of
    ``result.q``), its rate (``"theta1_rate"``, ``result.qd``), or the tip position
    ``"tip_x"`` / ``"tip_y"`` (the real tip, from :func:`flexarm.shapes`: needs the result's
    scenario); an index counts in the default outputs of :func:`flexarm.linearize`, every
    coordinate then tip_x, tip_y."""
    names = list(result.coordinate_names) or [f"q{i}" for i in range(result.q.shape[1])]
    known = names + list(_TIP)
    if isinstance(output, (int, np.integer)) and not isinstance(output, bool):
        if not 0 <= int(output) < len(known):
            raise ValueError(f"output index {int(output)} out of range: the outputs are "
                             f"{', '.join(known)}")
        output = known[int(output)]
    if not isinstance(output, str):
        raise TypeError(f"output must be a name (str) or an index (int), got "
                        f"{type(output).__name__}")
    if output in names:
        return output, np.asarray(result.q[:, names.index(output)])
    if output.endswith("_rate") and output[:-len("_rate")] in names:
        return output, np.asarray(result.qd[:, names.index(output[:-len("_rate")])])
    if output in _TIP:
        from .animation import shapes

        tip = shapes(result, points_per_link=2)[:, -1, -1, :]
        return output, np.asarray(tip[:, _TIP.index(output)])
    raise ValueError(f"unknown output {output!r} of a recorded run: one of "
                     f"{', '.join(known)}, or a coordinate's '<name>_rate'")


def identify(
    result: Result,
    input: int = 0,
    output: Union[int, str] = "tip_y",
    source: str = "applied",
    start_s: float = 0.0,
    nperseg: Optional[int] = None,
    noverlap: Optional[int] = None,
    window: Union[str, Tuple[Any, ...], Any] = "hann",
    detrend: Union[str, bool] = "constant",
) -> FrequencyData:
    """The frequency response from actuator ``input`` (an index) to ``output`` identified from
    a run (:func:`frequency_response_estimate` on its samples from ``start_s`` on — skip the
    start-up transient there).

    ``source`` picks the input series: ``"applied"`` — the torque applied to the plant,
    ``result.u`` (the law's command plus the scenario's signal), which identifies the plant
    (the response a ``linearize(..., closed_loop=False)`` model predicts); ``"signal"`` — the
    scenario's ``open_loop`` or ``disturbance`` signal alone, ``result.terms["time_input"]``,
    which, in closed loop, identifies the closed loop's response to a torque added to the
    law's command (what ``linearize(..., closed_loop=True)`` predicts; in open loop it equals
    ``"applied"``). ``output`` as in :func:`result_output` (a coordinate, its rate, tip_x,
    tip_y). Needs scipy.
    """
    if result.diverged:
        raise ValueError("identify: the run diverged; identify from a run that did not")
    if isinstance(input, bool) or not isinstance(input, (int, np.integer)):
        raise TypeError(f"input must be an actuator index (int), got {type(input).__name__}")
    if source == "applied":
        torques = result.u
    elif source == "signal":
        if "time_input" not in result.terms:
            raise ValueError("identify: the run has no open_loop or disturbance signal "
                             "(terms['time_input']); use source='applied'")
        torques = result.terms["time_input"]
    else:
        raise ValueError(f"source must be 'applied' or 'signal', got {source!r}")
    if not 0 <= int(input) < torques.shape[1]:
        raise ValueError(f"input index {int(input)} out of range: the run has "
                         f"{torques.shape[1]} actuators")
    name, y = result_output(result, output)
    t = np.asarray(result.t)
    if len(t) < 16:
        raise ValueError(f"identify: {len(t)} samples are too few")
    steps = np.diff(t)
    dt = float(np.median(steps))
    if not np.allclose(steps, dt, rtol=1e-6, atol=0.0):
        raise ValueError("identify: the samples are not evenly spaced")
    keep = t >= start_s - 0.5 * dt
    if int(np.count_nonzero(keep)) < 16:
        raise ValueError(f"identify: fewer than 16 samples from start_s = {start_s} s on")
    f, h, coherence = frequency_response_estimate(
        torques[keep, int(input)], y[keep], dt, nperseg=nperseg, noverlap=noverlap,
        window=window, detrend=detrend)
    # Named as the models of flexarm.linearize name their inputs.
    return FrequencyData(f, h, coherence, input_name=f"torque{int(input) + 1}",
                         output_name=name, source=source)
