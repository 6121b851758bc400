"""Figures in the style of the papers: joint angles, deflections, torques, tip error, tip path.

matplotlib comes with the plot extra (``pip install 'flexarm[plot]'``); without it,
:func:`plot` raises ImportError saying so (``import flexarm`` still works).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Dict, Optional, Union

import numpy as np

from ._core import Result, _optional, _Staged

if TYPE_CHECKING:
    from matplotlib.figure import Figure

#: Resolution of saved raster figures (dots per inch).
DPI = 110


def _matplotlib_figure() -> "type[Figure]":
    figure = _optional("matplotlib.figure", "flexarm.plot")
    return figure.Figure  # type: ignore[no-any-return]


def file_types() -> Dict[str, str]:
    """The figure formats :func:`plot` writes, suffix (without the dot) → description."""
    backend_bases = _optional("matplotlib.backend_bases", "flexarm.plot")
    types: Dict[str, str] = backend_bases.FigureCanvasBase.get_supported_filetypes()
    return dict(types)


def figure_format(path: Union[str, "os.PathLike[str]"]) -> str:
    """The format of a figure file by its suffix (``png``); ValueError for a path without a
    suffix or with one matplotlib does not write (matplotlib would add ``.png`` to a path
    without a suffix, writing another file than the one named)."""
    suffix = Path(path).suffix.lower().lstrip(".")
    known = file_types()
    if suffix in known:
        return suffix
    listed = ", ".join(f".{k}" for k in sorted(known))
    what = f"unknown figure format {'.' + suffix!r}" if suffix else "no figure format suffix"
    raise ValueError(f"{os.fspath(path)}: {what} (use one of {listed})")


def save_figure(fig: "Figure", path: Union[str, "os.PathLike[str]"]) -> Path:
    """Save ``fig`` to exactly ``path`` in the format of its suffix (see
    :func:`figure_format`), whole or not at all; return the path."""
    fmt = figure_format(path)
    out = Path(path)
    with _Staged() as staged:
        fig.savefig(staged.target(out), format=fmt, dpi=DPI)
    return out


def _is_deflection(name: str) -> bool:
    # Modal amplitudes (delta11, delta21, ...) and elastic-joint deflections are plotted apart
    # from the joint angles: they are orders of magnitude smaller.
    lowered = name.lower()
    return lowered.startswith(("delta", "defl", "e_", "z")) or "delta" in lowered


def plot(
    result: Result,
    path: Union[str, "os.PathLike[str]", None] = None,
    title: Optional[str] = None,
) -> Figure:
    """Draw ``result`` as five panels and return the matplotlib ``Figure``; with ``path``,
    also save it there, in the format of its suffix (``.png``, ``.pdf``, ``.svg``, …; a path
    without one is a ValueError). Needs matplotlib: ``pip install 'flexarm[plot]'``.

    Panels: joint angles (deg), deflections (coordinates named ``delta*``), actuator torques,
    tracking error of the controlled output, and the output path against its reference
    (x–y when the output is a 2-D tip position, against time otherwise).
    Uses ``matplotlib.figure.Figure`` directly, so no GUI backend is needed.
    """
    figure_class = _matplotlib_figure()
    if path is not None:
        figure_format(path)  # before drawing: a bad suffix fails fast
    names = result.coordinate_names or [f"q{i}" for i in range(result.q.shape[1])]
    t = result.t
    fig = figure_class(figsize=(11, 8.5), layout="constrained")
    axes = fig.subplots(3, 2)
    joints = [j for j, n in enumerate(names) if not _is_deflection(n)]
    deflections = [j for j, n in enumerate(names) if _is_deflection(n)]

    ax = axes[0, 0]
    for j in joints:
        ax.plot(t, np.degrees(result.q[:, j]), label=names[j])
    ax.set(title="joint angles", xlabel="t (s)", ylabel="deg")
    _legend(ax)

    ax = axes[0, 1]
    for j in deflections:
        ax.plot(t, result.q[:, j], label=names[j])
    # Flexible links carry modal coordinates δ_ij (m); the two-segment arm a spring angle δ (rad).
    modal = bool(deflections) and all(any(c.isdigit() for c in names[j]) for j in deflections)
    ax.set(title="deflections", xlabel="t (s)",
           ylabel="modal amplitude (m)" if modal else "spring deflection (rad)")
    # Elastic joints: the deflection is link angle − motor angle of each joint.
    pairs = [(names.index(n), names.index("motor" + n[len("link"):]), n[len("link"):])
             for n in names if n.startswith("link") and "motor" + n[len("link"):] in names]
    for link, motor, joint in pairs:
        ax.plot(t, np.degrees(result.q[:, link] - result.q[:, motor]),
                label=f"link{joint} − motor{joint}")
    if pairs and not deflections:
        ax.set_ylabel("joint deflection (deg)")
    if not deflections and not pairs:
        ax.text(0.5, 0.5, "rigid coordinates only", ha="center", va="center",
                transform=ax.transAxes)
    _legend(ax)

    ax = axes[1, 0]
    for j in range(result.u.shape[1]):
        ax.plot(t, result.u[:, j], label=f"u{j + 1}")
    ax.set(title="torques", xlabel="t (s)", ylabel="N m")
    _legend(ax)

    ax = axes[1, 1]
    for j in range(result.error.shape[1]):
        ax.plot(t, result.error[:, j], label=f"e{j + 1}")
    ax.set(title="tracking error (reference − output)", xlabel="t (s)")
    _legend(ax)

    ax = axes[2, 0]
    # The controlled output is a Cartesian tip position only for some laws; when it is the
    # joint angles themselves (De Luca–Siciliano) it is drawn against time.
    cartesian = result.tip.shape[1] == 2 and not (
        result.q.shape[1] >= 2 and np.array_equal(result.tip, result.q[:, :2])
    )
    if cartesian:
        ax.plot(result.tip[:, 0], result.tip[:, 1], label="tip")
        ax.plot(result.reference[:, 0], result.reference[:, 1], "--", label="reference")
        ax.set(title="tip path", xlabel="x (m)", ylabel="y (m)")
        ax.set_aspect("equal", adjustable="datalim")
    else:
        for j in range(result.tip.shape[1]):
            ax.plot(t, result.tip[:, j], label=f"y{j + 1}")
            ax.plot(t, result.reference[:, j], "--", label=f"y{j + 1} ref")
        ax.set(title="output and reference", xlabel="t (s)")
    _legend(ax)

    ax = axes[2, 1]
    ax.plot(t, result.energy)
    ax.set(title="mechanical energy", xlabel="t (s)", ylabel="J")
    if result.diverged and result.diverged_at is not None:
        for a in axes.flat:
            if a is not axes[2, 0] or not cartesian:
                a.axvline(result.diverged_at, color="red", linestyle=":", linewidth=1)

    heading = title or result.name or "flexarm simulation"
    if result.diverged:
        when = "before the first sample" if result.diverged_at is None else (
            f"at {result.diverged_at:.4g} s")
        heading += f" — diverged {when}"
    fig.suptitle(heading)
    if path is not None:
        save_figure(fig, path)
    return fig


def _legend(ax: "object") -> None:
    handles, _ = ax.get_legend_handles_labels()  # type: ignore[attr-defined]
    if handles:
        ax.legend(fontsize="small", loc="best")  # type: ignore[attr-defined]
