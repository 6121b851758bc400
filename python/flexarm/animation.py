"""See the arm bend: the shape of every link at every sample, and an animation of the arm.

:func:`shapes` gives the planar centerline of each link — for a flexible arm the deflected beam
of its assumed modes, each link mounted on the deflected tip of the one before; for the
two-segment arm its two segments; for the elastic-joint arms their rigid links — computed in
Rust from the same kinematics the model uses (``flex_dyn::shape::LinkShapes``), so the last
point of each shape is the model's real tip.

:func:`animate` draws the deformed arm moving, with its tip trace, the reference (the set
point as the arm's target pose, or the tip's path) and a time stamp, to a GIF (Pillow) or an
MP4 (ffmpeg); given several results it draws them on one axis, labelled.

Both need the run's scenario: a :class:`~flexarm.Result` from :func:`flexarm.simulate` keeps
it (``result.scenario``); otherwise pass ``scenario=``. matplotlib and Pillow come with the
plot extra, ``pip install 'flexarm[plot]'``.
"""

from __future__ import annotations

import json
import os
import shutil
from pathlib import Path
from typing import Any, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._core import Result, load_scenario

__all__ = ["animate", "shapes"]

#: The extra that brings matplotlib and Pillow.
PLOT_EXTRA = "flexarm[plot]"

#: Frames per second of :func:`animate` by default.
FPS = 30

#: Pixel size (width, height) of an animation by default.
SIZE_PX = (480, 480)

_DPI = 100


def _need(module: str, feature: str) -> Any:
    """Import an optional dependency, else ImportError naming the extra that brings it."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as e:
        package = {"PIL": "Pillow"}.get(module, module)
        raise ImportError(
            f"{feature} needs {package}, which flexarm does not install by default: "
            f"pip install '{PLOT_EXTRA}'", name=module) from e


def _scenario_json(result: Result, scenario: Any) -> str:
    if scenario is None:
        scenario = getattr(result, "scenario", None)
    if scenario is None:
        raise ValueError(
            "this Result does not know its scenario (results of flexarm.simulate keep it in "
            "result.scenario): pass scenario= (a dict, a path or a shipped scenario's name)")
    if not isinstance(scenario, Mapping):
        scenario = load_scenario(scenario)

    def plain(value: Any) -> Any:
        if hasattr(value, "tolist"):
            return value.tolist()
        raise TypeError(f"not a scenario value: {type(value).__name__}")

    return json.dumps(scenario, allow_nan=False, default=plain)


def _native_shapes(text: str, q: np.ndarray,
                   points_per_link: int) -> "Tuple[np.ndarray, Optional[np.ndarray]]":
    q = np.ascontiguousarray(q, dtype=np.float64)
    if q.ndim != 2:
        raise ValueError(f"q must be 2-D (samples × coordinates), got shape {q.shape}")
    raw = _native.shapes(text, q, int(points_per_link))
    motor = raw["motor_direction"]
    return np.asarray(raw["points"]), None if motor is None else np.asarray(motor)


def shapes(
    result: Result,
    points_per_link: int = 21,
    scenario: Any = None,
    q: Optional[np.ndarray] = None,
) -> np.ndarray:
    """The planar centerline of every link at every sample of ``result``: an array of shape
    (samples × links × points_per_link × 2), in m in the base frame, the points evenly spaced
    along each link from its joint (abscissa 0) to its tip (abscissa ℓ).

    For a flexible arm each link is the deflected beam w(x) = Σⱼ φᵢⱼ(x) δᵢⱼ of its assumed
    modes, mounted on the deflected tip of the link before it and turned by its tip slope; the
    two-segment arm has its two segments as links; the elastic-joint arms their rigid links.
    ``shapes(r)[:, -1, -1]`` is the real tip. ``q`` draws other configurations of the same plant
    (rows of its coordinates) instead of ``result.q``; ``scenario`` stands in for
    ``result.scenario`` (a dict, a path or a shipped scenario's name).
    """
    text = _scenario_json(result, scenario)
    points, _ = _native_shapes(text, result.q if q is None else q, points_per_link)
    return points


# ---------------------------------------------------------------------------------- animate


class _Run:
    """One result prepared for drawing: its frames' shapes, tip trace and reference."""

    def __init__(self, result: Result, scenario: Any, frame_times: np.ndarray,
                 magnify: float, points_per_link: int) -> None:
        self.result = result
        text = _scenario_json(result, scenario)
        t = result.t
        self.index = _nearest(t, frame_times)
        names = list(result.coordinate_names)
        q = np.asarray(result.q, dtype=np.float64)
        # The real tip at every sample (two points per link are enough for the tip).
        tips_all, _ = _native_shapes(text, q, 2)
        self.tips = tips_all[:, -1, -1, :]
        points, motor = _native_shapes(text, q[self.index], points_per_link)
        self.points, self.motor = _magnified(points, motor, names, magnify)
        self.link_lengths = _link_lengths(text, q.shape[1])

        spec = getattr(result, "scenario", None) if scenario is None else scenario
        has_reference = not (isinstance(spec, Mapping) and spec.get("reference") is None)
        self.path: Optional[np.ndarray] = None
        self.target: Optional[np.ndarray] = None
        self.ghost: Optional[np.ndarray] = None
        y, yr = np.asarray(result.tip), np.asarray(result.reference)
        if has_reference and len(t) and yr.shape[1] > 0:
            cartesian = y.shape[1] == 2 and np.allclose(y, self.tips, rtol=0.0, atol=1e-9)
            if cartesian:
                # The output is the tip itself: the reference is a point (a path) in the plane.
                self.path = yr
                self.target = yr[self.index]
            elif yr.shape[1] <= q.shape[1]:
                # The output is angles (the joints, the links, the tip angle), the first
                # coordinates: the target pose is the undeformed arm at those angles.
                self.ghost, _ = _native_shapes(text, _pose(yr[self.index], names, q.shape[1]),
                                               points_per_link)

    def bounds(self) -> "Tuple[np.ndarray, np.ndarray]":
        parts = [self.points.reshape(-1, 2), self.tips, np.zeros((1, 2))]
        if self.ghost is not None:
            parts.append(self.ghost.reshape(-1, 2))
        if self.path is not None:
            parts.append(self.path)
        every = np.concatenate(parts)
        every = every[np.all(np.isfinite(every), axis=1)]
        return every.min(axis=0), every.max(axis=0)


def _link_lengths(text: str, columns: int) -> np.ndarray:
    """The undeformed link lengths: the links' spans at q = 0 (all straight)."""
    zero, _ = _native_shapes(text, np.zeros((1, columns)), 2)
    lengths: np.ndarray = np.linalg.norm(zero[0, :, -1, :] - zero[0, :, 0, :], axis=-1)
    return lengths


def _nearest(t: np.ndarray, times: np.ndarray) -> np.ndarray:
    """The index of the sample of ``t`` nearest each of ``times`` (clamped to the record)."""
    if len(t) == 1:
        return np.zeros(len(times), dtype=int)
    right = np.clip(np.searchsorted(t, times), 1, len(t) - 1)
    left = right - 1
    return np.where(np.abs(times - t[left]) <= np.abs(t[right] - times), left, right)


def _magnified(points: np.ndarray, motor: Optional[np.ndarray], names: Sequence[str],
               magnify: float) -> "Tuple[np.ndarray, Optional[np.ndarray]]":
    """The shapes with their bending drawn ``magnify`` times: each point moved ``magnify``
    times as far from the chord (the straight line from the body's joint to its end) — each link
    of a flexible arm (modal coordinates ``deltaij``), the whole chain of a jointed arm with a
    spring (the two-segment arm's ``delta``). Joints and tips stay where they are. For elastic
    joints the motor directions are turned ``magnify`` times as far from their links'."""
    if magnify == 1.0:
        return points, motor
    out = np.array(points, dtype=np.float64)
    modal = any(len(n) > 5 and n.startswith("delta") and n[5:].isdigit() for n in names)
    if modal or "delta" in names:
        # The bodies: each link (modal), else the chain of every link (a spring between rigid
        # segments); the abscissa fraction of each point along its body.
        samples, links, count, _ = out.shape
        per_link = np.linspace(0.0, 1.0, count)
        if modal:
            bodies = out.reshape(samples * links, count, 2)
            fraction = per_link
        else:
            bodies = out.reshape(samples, links * count, 2)
            fraction = (np.arange(links)[:, None] + per_link[None, :]).reshape(-1) / links
        start, end = bodies[:, :1, :], bodies[:, -1:, :]
        chord = start + fraction[None, :, None] * (end - start)
        bodies[...] = chord + magnify * (bodies - chord)
        out = bodies.reshape(samples, links, count, 2)
    if motor is not None:
        axis = out[:, :, -1, :] - out[:, :, 0, :]
        along = np.arctan2(axis[..., 1], axis[..., 0])
        off = np.angle(np.exp(1j * (motor - along)))
        motor = along + magnify * off
    return out, motor


def _pose(angles: np.ndarray, names: Sequence[str], columns: int) -> np.ndarray:
    """The undeformed configurations whose first coordinates are ``angles`` (elastic joints:
    the motors at their links' angles)."""
    q = np.zeros((len(angles), columns))
    q[:, : angles.shape[1]] = angles
    for j, name in enumerate(names):
        if name.startswith("motor") and "link" + name[len("motor"):] in names:
            q[:, j] = q[:, list(names).index("link" + name[len("motor"):])]
    return q


def _frame_times(runs: Sequence[Result], fps: float, speed: float) -> np.ndarray:
    start = min(float(r.t[0]) for r in runs)
    end = max(float(r.t[-1]) for r in runs)
    duration = end - start
    frames = max(1, int(round(duration * fps / speed)))
    if frames == 1:
        return np.array([start])
    return np.linspace(start, end, frames)


def frame_count(result: Union[Result, Sequence[Result]], fps: float = FPS,
                speed: float = 1.0) -> int:
    """How many frames :func:`animate` draws: round(duration · fps / speed), at least 1, the
    duration the span of the recorded times (the longest run's)."""
    runs = [result] if isinstance(result, Result) else list(result)
    return len(_frame_times(runs, fps, speed))


def _durations_ms(frames: int, fps: float) -> List[int]:
    """Per-frame GIF delays in whole centiseconds (the format's unit) that add up to the real
    playing time, k / fps after frame k."""
    ends = [int(round((k + 1) * 100.0 / fps)) for k in range(frames)]
    starts = [0] + ends[:-1]
    return [max(1, e - s) * 10 for s, e in zip(starts, ends)]


def animate(
    results: Union[Result, Sequence[Result]],
    path: Union[str, "os.PathLike[str]"],
    fps: float = FPS,
    speed: float = 1.0,
    magnify: float = 1.0,
    labels: Optional[Sequence[str]] = None,
    scenario: Any = None,
    points_per_link: int = 21,
    size_px: Tuple[int, int] = SIZE_PX,
    title: Optional[str] = None,
    format: Optional[str] = None,
) -> Path:
    """Write an animation of the arm moving and bending to ``path`` and return it.

    ``path`` ends in ``.gif`` (written with Pillow) or ``.mp4`` (ffmpeg, which must be on
    PATH; a clear error otherwise). Each frame draws the deformed links (joints as dots, elastic
    joints' motor angles as ticks), the tip's trace so far, the reference — the target pose of
    the arm when the output is angles (set point or trajectory), the reference path and point
    when it is the tip — and the time. The animation plays ``speed`` times faster than real time
    at ``fps`` frames per second: round(duration · fps / speed) frames, each showing the sample
    nearest its time (the GIF encoder merges identical consecutive frames, adding their
    delays). ``magnify`` draws the bending that many times larger and says so on the frame:
    each flexible link's (the two-segment arm's chain's) distance from the straight line joining
    its ends, each elastic joint's motor tick's angle from its link; joints and tip stay where
    they are, so the tip trace still ends at the drawn tip.

    ``results`` may be several runs (e.g. shaped and unshaped, PD+ and LQR): they are drawn on
    one axis, in their own colours, labelled by ``labels`` (default: their names). ``scenario``
    stands in for a result's ``scenario`` (one result only). ``size_px`` is the frame's
    (width, height) in pixels; ``format`` (``"gif"`` or ``"mp4"``) overrides the suffix.
    """
    runs_in = [results] if isinstance(results, Result) else list(results)
    if not runs_in:
        raise ValueError("animate: no results to draw")
    if scenario is not None and len(runs_in) != 1:
        raise ValueError("animate: scenario= stands in for one result's; give each Result "
                         "its scenario (result.scenario) to draw several")
    for i, r in enumerate(runs_in):
        if len(r.t) == 0:
            raise ValueError(f"animate: result {i} ({r.name or 'unnamed'}) has no samples "
                             "(it diverged before the first)")
    if not (fps > 0 and np.isfinite(fps)):
        raise ValueError(f"animate: fps must be > 0, got {fps}")
    if not (speed > 0 and np.isfinite(speed)):
        raise ValueError(f"animate: speed must be > 0, got {speed}")
    if not (magnify > 0 and np.isfinite(magnify)):
        raise ValueError(f"animate: magnify must be > 0, got {magnify}")
    if labels is not None and len(labels) != len(runs_in):
        raise ValueError(f"animate: {len(labels)} labels for {len(runs_in)} results")
    out = Path(path)
    kind = out.suffix.lower() if format is None else "." + format.lower().lstrip(".")
    if kind not in (".gif", ".mp4"):
        given = out.suffix if format is None else format
        raise ValueError(f"animate: unknown format {given!r} of {str(out)!r} "
                         "(use .gif or .mp4)")
    _need("matplotlib", "flexarm.animate")
    if kind == ".gif":
        _need("PIL", "flexarm.animate to a GIF")
    ffmpeg = ""
    if kind == ".mp4":
        found = shutil.which(_ffmpeg())
        if found is None:
            raise RuntimeError(
                f"animate: writing {str(out)!r} (MP4) needs ffmpeg, not found on PATH "
                f"({_ffmpeg()!r}); install ffmpeg, or write a .gif (Pillow) instead")
        ffmpeg = found

    times = _frame_times(runs_in, fps, speed)
    runs = [_Run(r, scenario, times, magnify, points_per_link) for r in runs_in]
    names = list(labels) if labels is not None else [
        r.name or f"run {i + 1}" for i, r in enumerate(runs_in)]
    for i, r in enumerate(runs_in):
        if r.diverged:
            names[i] += (" (diverged)" if r.diverged_at is None
                         else f" (diverged at {r.diverged_at:.3g} s)")
    heading = title if title is not None else (
        names[0] if len(runs) == 1 else " vs ".join(names))
    frames = _Frames(*_figure(runs, names, heading, magnify, times, size_px))
    if kind == ".gif":
        _write_gif(frames, len(times), fps, out)
    else:
        _write_mp4(frames, len(times), fps, out, ffmpeg)
    return out


def _ffmpeg() -> str:
    from matplotlib import rcParams

    return str(rcParams["animation.ffmpeg_path"])


def _figure(runs: Sequence[_Run], names: Sequence[str], heading: str, magnify: float,
            times: np.ndarray, size_px: Tuple[int, int]) -> Tuple[Any, Any, List[Any]]:
    """The figure, ``draw(k)`` (which sets it to frame ``k``) and the artists that move."""
    from matplotlib.figure import Figure

    width, height = (int(v) for v in size_px)
    if width < 64 or height < 64:
        raise ValueError(f"animate: size_px must be at least 64 × 64, got {size_px}")
    fig = Figure(figsize=(width / _DPI, height / _DPI), dpi=_DPI)
    ax = fig.add_axes((0.13, 0.09, 0.83, 0.8))
    lo = np.min([r.bounds()[0] for r in runs], axis=0)
    hi = np.max([r.bounds()[1] for r in runs], axis=0)
    centre, half = (lo + hi) / 2, max(float(np.max(hi - lo)) / 2, 1e-3) * 1.18
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m)", fontsize=8)
    ax.set_ylabel("y (m)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(True, linewidth=0.4, alpha=0.4)
    ax.plot([0.0], [0.0], marker="s", markersize=7, color="0.25", zorder=5)
    fig.suptitle(heading, fontsize=9, y=0.985)

    artists = []
    for i, (run, name) in enumerate(zip(runs, names)):
        colour = f"C{i}"
        a = {
            "arm": ax.plot([], [], "-", color=colour, linewidth=2.2,
                           label=name if len(runs) > 1 else "arm",
                           solid_capstyle="round", zorder=4)[0],
            "joints": ax.plot([], [], "o", color=colour, markersize=4, zorder=5)[0],
            "tip": ax.plot([], [], "o", color=colour, markersize=5, markerfacecolor="white",
                           zorder=6)[0],
            "trace": ax.plot([], [], "-", color=colour, linewidth=0.9, alpha=0.55,
                             zorder=3, label="tip trace" if i == 0 else None)[0],
        }
        if run.motor is not None:
            a["motor"] = ax.plot([], [], "-", color="0.15", linewidth=1.6, zorder=6)[0]
        if run.ghost is not None:
            a["ghost"] = ax.plot([], [], "--", color=colour, linewidth=1.0, alpha=0.5,
                                 zorder=2,
                                 label="reference pose (links straight)" if i == 0 else None)[0]
        if run.path is not None:
            ax.plot(run.path[:, 0], run.path[:, 1], ":", color=colour, linewidth=1.0,
                    alpha=0.7, zorder=2, label="reference path" if i == 0 else None)
            a["target"] = ax.plot([], [], "x", color=colour, markersize=7, zorder=6)[0]
        artists.append(a)
    ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
    clock = fig.text(0.96, 0.915, "", ha="right", va="center", fontsize=9,
                     family="monospace")
    if magnify != 1.0:
        fig.text(0.13, 0.915, f"deflection drawn ×{magnify:g}", ha="left", va="center",
                 fontsize=8, color="firebrick")

    spacing = float(times[1] - times[0]) if len(times) > 1 else 1.0
    decimals = min(6, max(2, int(np.ceil(-np.log10(spacing))))) if spacing > 0 else 2

    def draw(k: int) -> None:
        clock.set_text(f"t = {times[k]:.{decimals}f} s")
        for run, a in zip(runs, artists):
            pts = run.points[k]
            arm = pts.reshape(-1, 2)
            a["arm"].set_data(arm[:, 0], arm[:, 1])
            a["joints"].set_data(pts[:, 0, 0], pts[:, 0, 1])
            a["tip"].set_data([pts[-1, -1, 0]], [pts[-1, -1, 1]])
            upto = int(run.index[k]) + 1
            step = max(1, upto // 1500)
            trace = run.tips[:upto:step]
            if (upto - 1) % step:
                trace = np.vstack([trace, run.tips[upto - 1]])
            a["trace"].set_data(trace[:, 0], trace[:, 1])
            if run.motor is not None:
                tick = 0.3 * run.link_lengths
                start = pts[:, 0, :]
                end = start + tick[:, None] * np.stack(
                    [np.cos(run.motor[k]), np.sin(run.motor[k])], axis=-1)
                seg = np.stack([start, end, np.full_like(start, np.nan)], axis=1).reshape(-1, 2)
                a["motor"].set_data(seg[:, 0], seg[:, 1])
            if run.ghost is not None:
                g = run.ghost[k].reshape(-1, 2)
                a["ghost"].set_data(g[:, 0], g[:, 1])
            if run.target is not None:
                a["target"].set_data([run.target[k, 0]], [run.target[k, 1]])

    moving = [clock] + [artist for a in artists for artist in a.values()]
    return fig, draw, moving


class _Frames:
    """Renders frames by blitting: the static figure (axes, ticks, legend, the reference path)
    is drawn once, each frame restores it and draws only what moves."""

    def __init__(self, fig: Any, draw: Any, moving: Sequence[Any]) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        self.fig, self.draw = fig, draw
        self.moving = sorted(moving, key=lambda a: a.get_zorder())
        for a in self.moving:
            a.set_animated(True)
        canvas: Any = FigureCanvasAgg(fig)
        canvas.draw()
        self.canvas = canvas
        self.background = canvas.copy_from_bbox(fig.bbox)
        self.size = canvas.get_width_height()

    def rgba(self, k: int) -> Any:
        """Frame ``k`` as the canvas's RGBA buffer (valid until the next frame)."""
        self.canvas.restore_region(self.background)
        self.draw(k)
        for a in self.moving:
            self.fig.draw_artist(a)
        return self.canvas.buffer_rgba()

    def rgb_image(self, k: int) -> Any:
        from PIL import Image

        image = Image.frombuffer("RGBA", self.size, self.rgba(k), "raw", "RGBA", 0, 1)
        return image.convert("RGB")


def _write_gif(frames: _Frames, count: int, fps: float, out: Path) -> None:
    from PIL import Image

    # One palette for every frame, from the last (which holds every colour drawn: the arm, the
    # whole trace, the reference), and no dithering: consecutive frames then differ only where
    # something moved, which Pillow's GIF encoder stores as small patches.
    palette = frames.rgb_image(count - 1).quantize(
        colors=128, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    images = [frames.rgb_image(k).quantize(palette=palette, dither=Image.Dither.NONE)
              for k in range(count)]
    images[0].save(out, format="GIF", save_all=True, append_images=images[1:], loop=0,
                   duration=_durations_ms(count, fps), optimize=True, disposal=1)


def _write_mp4(frames: _Frames, count: int, fps: float, out: Path, ffmpeg: str) -> None:
    import subprocess

    width, height = frames.size
    # Raw RGBA frames on ffmpeg's stdin, H.264 out; yuv420p (what players expect) needs even
    # sizes, so an odd one is padded by a pixel.
    command = [
        ffmpeg, "-y", "-loglevel", "error",
        "-f", "rawvideo", "-pix_fmt", "rgba", "-s", f"{width}x{height}",
        "-framerate", f"{fps:g}", "-i", "pipe:0",
        "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "h264", "-pix_fmt", "yuv420p",
        "-f", "mp4", os.fspath(out),
    ]
    # (-loglevel error keeps stderr short: it cannot fill its pipe while the frames go in.)
    proc = subprocess.Popen(command, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    stdin = proc.stdin
    if stdin is None:  # pragma: no cover - stdin=PIPE always gives one
        raise RuntimeError("animate: could not open a pipe to ffmpeg")
    try:
        for k in range(count):
            stdin.write(bytes(frames.rgba(k)))
    except BrokenPipeError:
        pass  # ffmpeg stopped reading: its message and exit status follow
    _, stderr = proc.communicate()
    error = stderr.decode(errors="replace").strip()
    if proc.returncode != 0:
        raise RuntimeError(f"animate: ffmpeg failed writing {str(out)!r} "
                           f"(exit status {proc.returncode}): {error or 'no message'}")
