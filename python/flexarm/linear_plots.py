"""Figures of linear analysis: Bode plots, pole maps, mode frequencies versus a joint angle.

matplotlib comes with the plot extra (``pip install 'flexarm[plot]'``); without it these
functions raise ImportError saying so. Each draws into ``ax`` when given (a pair of axes for
:func:`plot_bode`), else into a new ``matplotlib.figure.Figure`` (no GUI backend needed), and
returns the figure; ``path`` saves it as :func:`flexarm.plot` does (format by suffix).
"""

from __future__ import annotations

import math
import os
from typing import TYPE_CHECKING, Any, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._core import _optional
from .identification import FrequencyData
from .linear import LinearModel, Signal, continuous_equivalent, magnitude_db, phase_deg

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["default_frequencies", "plot_bode", "plot_mode_sweep", "plot_poles"]

#: What :func:`plot_bode` draws: a model, identified data, or ``(freqs_hz, H complex)``.
FrequencyInput = Union[LinearModel, FrequencyData, Tuple[Any, Any]]


def _figure(feature: str, figsize: Tuple[float, float]) -> "Figure":
    module = _optional("matplotlib.figure", feature)
    fig: Figure = module.Figure(figsize=figsize, layout="constrained")
    return fig


def _save(fig: "Figure", path: Union[str, "os.PathLike[str]", None]) -> None:
    if path is not None:
        from .plotting import save_figure

        save_figure(fig, path)


def _check_path(path: Union[str, "os.PathLike[str]", None]) -> None:
    if path is not None:
        from .plotting import figure_format

        figure_format(path)  # a bad suffix fails before drawing


def default_frequencies(model: LinearModel, points: int = 800) -> np.ndarray:
    """A log-spaced grid covering the model's poles: from a fifth of the lowest nonzero pole
    frequency (at least 0.01 Hz) to five times the highest (at most just below the Nyquist
    frequency of a discrete model); 0.1–100 Hz for a model without oscillating dynamics."""
    s = continuous_equivalent(model.poles(), model.dt)
    hz = np.abs(s[np.isfinite(s)]) / (2 * math.pi)
    hz = hz[hz > 1e-9]
    low = max(0.01, 0.2 * float(hz.min())) if hz.size else 0.1
    high = 5.0 * float(hz.max()) if hz.size else 100.0
    if model.dt is not None:
        high = min(high, 0.999 * 0.5 / model.dt)
    if not high > low:
        high = low * 100.0
    return np.logspace(math.log10(low), math.log10(high), int(points))


def _curve(data: FrequencyInput, input: Signal, output: Signal,
           freqs_hz: Any) -> Tuple[np.ndarray, np.ndarray, str]:
    """(freqs, complex H, label) of what :func:`plot_bode` draws."""
    if isinstance(data, LinearModel):
        f = default_frequencies(data) if freqs_hz is None else \
            np.asarray(freqs_hz, dtype=np.float64)
        h = data.response(f, [input], [output])[:, 0, 0]
        i, o = data.input_index(input), data.output_index(output)
        label = f"{data.name + ': ' if data.name else ''}model"
        return f, h, f"{label} {data.input_names[i]} → {data.output_names[o]}"
    if isinstance(data, FrequencyData):
        label = "identified"
        if data.input_name or data.output_name:
            label += f" {data.input_name} → {data.output_name}"
        return np.asarray(data.frequency_hz), np.asarray(data.response), label
    if isinstance(data, tuple) and len(data) == 2:
        f = np.asarray(data[0], dtype=np.float64)
        h = np.asarray(data[1], dtype=np.complex128)
        if f.ndim != 1 or h.shape != f.shape:
            raise ValueError(f"(freqs_hz, H) must be two 1-D arrays of one length, got shapes "
                             f"{f.shape} and {h.shape}")
        return f, h, "response"
    raise TypeError("plot_bode draws a LinearModel, a FrequencyData (flexarm.identify) or "
                    f"a (freqs_hz, H) tuple, got {type(data).__name__}")


def plot_bode(
    model_or_freq_data: FrequencyInput,
    input: Signal = 0,
    output: Signal = 0,
    freqs_hz: Any = None,
    identified: Optional[Union[FrequencyData, Tuple[Any, Any]]] = None,
    ax: Optional[Sequence["Axes"]] = None,
    path: Union[str, "os.PathLike[str]", None] = None,
    title: Optional[str] = None,
) -> "Figure":
    """The Bode plot — magnitude (dB) over phase (deg, unwrapped), log frequency axis — of
    ``output``'s response to ``input`` (names or indices) of a :class:`LinearModel` (at
    ``freqs_hz``, default :func:`default_frequencies`), or of a :class:`FrequencyData` or a
    ``(freqs_hz, H)`` pair; ``identified`` (a :func:`flexarm.identify` result or a pair) is
    overlaid as points (its lowest coherence in the legend). ``ax`` is a pair (magnitude axes, phase axes) to draw into. A discrete model's Nyquist frequency is
    marked. Needs matplotlib (``pip install 'flexarm[plot]'``)."""
    _check_path(path)
    if ax is None:
        fig = _figure("flexarm.plot_bode", (8, 6.5))
        axes = fig.subplots(2, 1, sharex=True)
        mag_ax, phase_ax = axes[0], axes[1]
    else:
        if len(ax) != 2:
            raise ValueError("ax must be a pair of axes (magnitude, phase)")
        mag_ax, phase_ax = ax[0], ax[1]
        fig = mag_ax.get_figure()  # type: ignore[assignment]
    f, h, label = _curve(model_or_freq_data, input, output, freqs_hz)
    mag_ax.semilogx(f, magnitude_db(h), label=label)
    phase_ax.semilogx(f, phase_deg(h), label=label)
    if identified is not None:
        fi, hi, label_i = _curve(identified, input, output, None)
        if isinstance(identified, FrequencyData) and identified.coherence is not None:
            label_i += f" (coherence ≥ {float(np.min(identified.coherence)):.2f})"
        mag_ax.semilogx(fi, magnitude_db(hi), ".", markersize=3, label=label_i)
        phase = phase_deg(hi)
        if len(f) and len(fi):
            # Put the identified phase on the model's branch (unwrapping starts anywhere).
            k = int(np.argmin(np.abs(f - fi[0])))
            phase += 360.0 * round((phase_deg(h)[k] - phase[0]) / 360.0)
        phase_ax.semilogx(fi, phase, ".", markersize=3, label=label_i)
    if isinstance(model_or_freq_data, LinearModel) and model_or_freq_data.dt is not None:
        nyquist = 0.5 / model_or_freq_data.dt
        if nyquist <= float(np.max(f)) * 1.01:
            for a in (mag_ax, phase_ax):
                a.axvline(nyquist, color="grey", linestyle=":", linewidth=1)
    mag_ax.set(ylabel="magnitude (dB)")
    phase_ax.set(xlabel="frequency (Hz)", ylabel="phase (deg)")
    for a in (mag_ax, phase_ax):
        a.grid(True, which="both", alpha=0.3)
    mag_ax.legend(fontsize="small", loc="best")
    if title is not None or ax is None:
        mag_ax.set_title(title or label)
    _save(fig, path)
    return fig


def plot_poles(model: LinearModel, ax: Optional["Axes"] = None,
               path: Union[str, "os.PathLike[str]", None] = None,
               title: Optional[str] = None) -> "Figure":
    """The pole map of ``model``: the z-plane with the unit circle (and the curves of
    constant damping ratio 0.1–0.9 mapped by z = e^{s dt}) for a discrete model, the s-plane
    with lines of constant damping ratio for a continuous one. Needs matplotlib."""
    _check_path(path)
    if ax is None:
        fig = _figure("flexarm.plot_poles", (6.5, 6))
        axes: Axes = fig.subplots()
    else:
        axes = ax
        fig = axes.get_figure()  # type: ignore[assignment]
    p = model.poles()
    zetas = (0.1, 0.2, 0.3, 0.5, 0.7, 0.9)
    style = dict(color="grey", linewidth=0.6, alpha=0.6)
    if model.dt is not None:
        angle = np.linspace(0, 2 * math.pi, 361)
        axes.plot(np.cos(angle), np.sin(angle), color="black", linewidth=0.8)
        wn_dt = np.linspace(0, math.pi, 200)  # natural frequency × dt up to Nyquist
        for zeta in zetas:
            s = wn_dt * (-zeta + 1j * math.sqrt(1 - zeta ** 2))
            z = np.exp(s)
            axes.plot(z.real, z.imag, **style)  # type: ignore[arg-type]
            axes.plot(z.real, -z.imag, **style)  # type: ignore[arg-type]
        axes.set(xlabel="Re z", ylabel="Im z")
        heading = f"poles in z (dt = {model.dt:g} s)"
    else:
        finite = p[np.isfinite(p)]
        reach = float(np.max(np.abs(finite))) * 1.1 if finite.size else 1.0
        reach = reach or 1.0
        for zeta in zetas:
            r = np.array([0.0, reach])
            axes.plot(-zeta * r, math.sqrt(1 - zeta ** 2) * r, **style)  # type: ignore[arg-type]
            axes.plot(-zeta * r, -math.sqrt(1 - zeta ** 2) * r, **style)  # type: ignore[arg-type]
            axes.annotate(f"ζ={zeta:g}", (-zeta * reach, math.sqrt(1 - zeta ** 2) * reach),
                          fontsize="x-small", color="grey")
        axes.axvline(0.0, color="black", linewidth=0.8)
        axes.set(xlabel="Re s (1/s)", ylabel="Im s (rad/s)")
        heading = "poles in s"
    axes.axhline(0.0, color="black", linewidth=0.5)
    stable = model.is_stable()
    axes.plot(p.real, p.imag, "x", color="tab:blue" if stable else "tab:red",
              markersize=8, label=f"{len(p)} poles ({'stable' if stable else 'unstable'})")
    axes.set_aspect("equal", adjustable="datalim")
    axes.grid(True, alpha=0.3)
    axes.legend(fontsize="small", loc="best")
    axes.set_title(title or (f"{model.name}: {heading}" if model.name else heading))
    _save(fig, path)
    return fig


def plot_mode_sweep(angles_rad: Any, freqs_hz: Any, ax: Optional["Axes"] = None,
                    coordinate: str = "angle", degrees: bool = True,
                    labels: Optional[Sequence[str]] = None,
                    path: Union[str, "os.PathLike[str]", None] = None,
                    title: Optional[str] = None) -> "Figure":
    """Mode frequencies (Hz) versus a joint angle: ``freqs_hz`` angles × modes (what
    :func:`flexarm.modes_sweep` returns) against ``angles_rad``, one line per mode (drawn in
    degrees unless ``degrees=False``). Needs matplotlib."""
    _check_path(path)
    angles = np.asarray(angles_rad, dtype=np.float64)
    freqs = np.asarray(freqs_hz, dtype=np.float64)
    if freqs.ndim == 1:
        freqs = freqs[:, None]
    if angles.ndim != 1 or freqs.ndim != 2 or freqs.shape[0] != len(angles):
        raise ValueError(f"freqs_hz must be angles × modes ({len(angles)} rows), got shape "
                         f"{freqs.shape}")
    names: List[str] = list(labels) if labels is not None else \
        [f"mode {j + 1}" for j in range(freqs.shape[1])]
    if len(names) != freqs.shape[1]:
        raise ValueError(f"{len(names)} labels for {freqs.shape[1]} modes")
    if ax is None:
        fig = _figure("flexarm.plot_mode_sweep", (7.5, 5))
        axes: Axes = fig.subplots()
    else:
        axes = ax
        fig = axes.get_figure()  # type: ignore[assignment]
    x = np.degrees(angles) if degrees else angles
    for j in range(freqs.shape[1]):
        axes.plot(x, freqs[:, j], marker="." if len(x) < 40 else None, label=names[j])
    axes.set(xlabel=f"{coordinate} ({'deg' if degrees else 'rad'})", ylabel="frequency (Hz)")
    if np.all(freqs[np.isfinite(freqs)] > 0) and freqs.size:
        axes.set_yscale("log")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize="small", loc="best")
    axes.set_title(title or f"mode frequencies versus {coordinate}")
    _save(fig, path)
    return fig
