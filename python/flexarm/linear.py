"""Linear analysis of an arm: its linear model about an operating point, poles, frequency
response and vibration modes (issue 12).

:func:`linearize` gives a :class:`LinearModel` — A, B, C, D about an operating point of a
scenario's plant (continuous time), or of its closed loop with the scenario's law at the control
period (discrete time, ``x[k+1] = A x[k] + B w[k]`` with ``w`` a torque added to the law's
command). :func:`modes` gives the vibration modes of the assembled arm at a pose, with the
joints clamped or free, and :func:`modes_sweep` their frequencies as one coordinate (an elbow
angle) sweeps. The linearization itself is done in Rust (``flexarm._native.linearize``,
``modes``, ``zoh``); everything here is numpy.

python-control is optional: :meth:`LinearModel.to_control` needs it
(``pip install control``, or ``pip install 'flexarm[linear]'``).
"""

from __future__ import annotations

import cmath
import importlib
import json
import math
import re
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._core import Scenario, _locate, _plain, _read_source, load_scenario
from ._errors import ScenarioError

__all__ = [
    "LinearModel",
    "Modes",
    "OperatingPoint",
    "continuous_equivalent",
    "linearize",
    "modes",
    "modes_sweep",
]

#: The extra that brings the optional dependencies of linear analysis (scipy, python-control).
LINEAR_EXTRA = "flexarm[linear]"

#: Where :func:`linearize` and :func:`modes` take the operating point: ``"initial"`` (the
#: scenario's initial pose), ``"final"`` (where its run ends), or a pose ``{"q": [...]}`` (the
#: pose coordinates — joint angles, or link angles of elastic joints — or every coordinate);
#: a bare sequence of numbers stands for ``{"q": [...]}``.
At = Union[str, Mapping[str, Any], Sequence[float], np.ndarray]

#: An input or output of a model, by name (``"tip_y"``) or by index.
Signal = Union[int, str]


def need(module: str, feature: str, package: Optional[str] = None) -> Any:
    """Import ``module`` (an optional dependency of linear analysis), else ImportError saying
    what to install."""
    package = package or module.split(".")[0]
    try:
        return importlib.import_module(module)
    except ImportError as e:
        raise ImportError(
            f"{feature} needs {package}, which flexarm does not install by default: "
            f"pip install {package} (or pip install '{LINEAR_EXTRA}')", name=package) from e


def _frozen(value: Any, ndim: int, what: str) -> np.ndarray:
    array = np.array(value, dtype=np.float64, copy=True)
    if ndim == 2 and array.ndim == 1 and array.size == 0:
        array = array.reshape(0, 0)
    if array.ndim != ndim:
        raise ValueError(f"{what} must be {ndim}-D, got shape {array.shape}")
    array.flags.writeable = False
    return array


@dataclass(frozen=True, eq=False)
class OperatingPoint:
    """Where a model was linearized: coordinates ``q``, rates ``qd``, actuator torques ``u``,
    the law's own states ``law_state`` (closed loop), the time ``time_s`` of the run it was
    taken from (0 for ``"initial"`` or a given pose) and ``residual``, how far the point is
    from an equilibrium (0 at one)."""

    q: np.ndarray
    qd: np.ndarray
    u: np.ndarray
    law_state: np.ndarray
    time_s: float
    residual: float

    @classmethod
    def from_dict(cls, raw: Mapping[str, Any]) -> "OperatingPoint":
        return cls(
            q=_frozen(raw.get("q", []), 1, "operating_point.q"),
            qd=_frozen(raw.get("qd", []), 1, "operating_point.qd"),
            u=_frozen(raw.get("u", []), 1, "operating_point.u"),
            law_state=_frozen(raw.get("law_state", []), 1, "operating_point.law_state"),
            time_s=float(raw.get("time_s", 0.0)),
            residual=float(raw.get("residual", 0.0)),
        )

    def to_dict(self) -> Dict[str, Any]:
        """The point as plain lists and floats (JSON-ready)."""
        return {"q": self.q.tolist(), "qd": self.qd.tolist(), "u": self.u.tolist(),
                "law_state": self.law_state.tolist(), "time_s": self.time_s,
                "residual": self.residual}


def continuous_equivalent(poles: Any, dt: Optional[float]) -> np.ndarray:
    """The continuous-time equivalents ``s`` of ``poles``: the poles themselves when ``dt`` is
    None, else ``s = ln(z) / dt`` (principal branch; ``z = 0`` gives ``s = -inf``)."""
    p = np.asarray(poles, dtype=np.complex128)
    if dt is None:
        return p.copy()
    out = np.empty_like(p)
    for i, z in np.ndenumerate(p):
        out[i] = complex(-math.inf, 0.0) if z == 0 else cmath.log(complex(z)) / dt
    return out


def _frequency_and_damping(s: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Natural frequency |s|/2π (Hz) and damping ratio −Re(s)/|s| of each ``s`` (NaN for
    s = 0; 1 for s = −inf)."""
    magnitude = np.abs(s)
    with np.errstate(invalid="ignore", divide="ignore"):
        zeta = np.where(magnitude > 0, -s.real / np.where(magnitude > 0, magnitude, 1.0),
                        math.nan)
    zeta = np.where(np.isinf(magnitude), np.where(s.real < 0, 1.0, -1.0), zeta)
    return magnitude / (2 * math.pi), zeta


def _index(which: Signal, names: Sequence[str], what: str) -> int:
    """The index of an input or output given by name or index; ValueError listing the names."""
    if isinstance(which, (int, np.integer)) and not isinstance(which, bool):
        if 0 <= int(which) < len(names):
            return int(which)
        raise ValueError(f"{what} index {int(which)} out of range: the model has "
                         f"{len(names)} ({', '.join(names)})")
    if isinstance(which, str):
        if which in names:
            return list(names).index(which)
        raise ValueError(f"unknown {what} {which!r}: the model's are {', '.join(names)}")
    raise TypeError(f"{what} must be a name (str) or an index (int), got "
                    f"{type(which).__name__}")


def _names(given: Optional[Sequence[str]], count: int, prefix: str, what: str) -> \
        Tuple[str, ...]:
    if given is None:
        return tuple(f"{prefix}{i}" for i in range(count))
    names = tuple(str(n) for n in given)
    if len(names) != count:
        raise ValueError(f"{what}: {len(names)} names for {count} {what.split('_')[0]}s")
    return names


@dataclass(frozen=True, eq=False)
class LinearModel:
    """A linear state-space model ``x' = A x + B u, y = C x + D u`` (continuous time, ``dt``
    None) or ``x[k+1] = A x[k] + B u[k], y[k] = C x[k] + D u[k]`` (discrete time, period
    ``dt`` s).

    :func:`linearize` makes one from a scenario; it can also be built by hand
    (``LinearModel(a, b, c, d)``, names made up when not given). The arrays are read-only
    float64 copies. ``kind`` is ``"plant"`` (the plant alone, inputs the actuator torques) or
    ``"closed_loop"`` (the plant with its law at the control period, inputs a torque added to
    the law's command); ``operating_point`` where it was linearized.
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    state_names: Tuple[str, ...] = ()
    input_names: Tuple[str, ...] = ()
    output_names: Tuple[str, ...] = ()
    dt: Optional[float] = None
    kind: str = "plant"
    operating_point: Optional[OperatingPoint] = None
    coordinate_names: Tuple[str, ...] = ()
    name: str = ""

    def __post_init__(self) -> None:
        a = _frozen(self.a, 2, "a")
        n = a.shape[0]
        if a.shape != (n, n):
            raise ValueError(f"a must be square, got shape {a.shape}")
        b = _frozen(self.b, 2, "b")
        if b.shape[0] != n:
            raise ValueError(f"b must have {n} rows (one per state), got shape {b.shape}")
        c = _frozen(self.c, 2, "c")
        if c.shape[1] != n:
            raise ValueError(f"c must have {n} columns (one per state), got shape {c.shape}")
        d = _frozen(self.d, 2, "d")
        if d.shape != (c.shape[0], b.shape[1]):
            raise ValueError(f"d must be outputs × inputs = {(c.shape[0], b.shape[1])}, got "
                             f"shape {d.shape}")
        dt = self.dt
        if dt is not None:
            dt = float(dt)
            if not (math.isfinite(dt) and dt > 0):
                raise ValueError(f"dt must be a period > 0 (s) or None, got {self.dt!r}")
        if self.kind not in ("plant", "closed_loop"):
            raise ValueError(f"kind must be 'plant' or 'closed_loop', got {self.kind!r}")
        setter = object.__setattr__
        for key, value in (("a", a), ("b", b), ("c", c), ("d", d), ("dt", dt)):
            setter(self, key, value)
        setter(self, "state_names",
               _names(self.state_names or None, n, "x", "state_names"))
        setter(self, "input_names",
               _names(self.input_names or None, b.shape[1], "u", "input_names"))
        setter(self, "output_names",
               _names(self.output_names or None, c.shape[0], "y", "output_names"))
        setter(self, "coordinate_names", tuple(str(x) for x in self.coordinate_names))

    # ------------------------------------------------------------------------- construction

    @classmethod
    def from_native(cls, raw: Mapping[str, Any], name: str = "") -> "LinearModel":
        """The model from the dict ``flexarm._native.linearize`` returns."""
        point = raw.get("operating_point")
        dt = raw.get("dt")
        return cls(
            a=raw["a"], b=raw["b"], c=raw["c"], d=raw["d"],
            state_names=tuple(raw["state_names"]), input_names=tuple(raw["input_names"]),
            output_names=tuple(raw["output_names"]),
            dt=None if dt is None else float(dt), kind=str(raw["kind"]),
            operating_point=None if point is None else OperatingPoint.from_dict(point),
            coordinate_names=tuple(raw.get("coordinate_names", ())), name=name,
        )

    @classmethod
    def from_control(cls, system: Any) -> "LinearModel":
        """A model from a python-control ``StateSpace`` (``dt`` 0 is continuous time; a
        discrete system must have a numeric period)."""
        dt = system.dt
        if dt is True or dt is None:
            raise ValueError("the system's period is unspecified (dt=True): give it a period")
        return cls(np.asarray(system.A), np.asarray(system.B), np.asarray(system.C),
                   np.asarray(system.D), state_names=tuple(system.state_labels),
                   input_names=tuple(system.input_labels),
                   output_names=tuple(system.output_labels),
                   dt=None if dt == 0 else float(dt))

    # ---------------------------------------------------------------------------- properties

    @property
    def n_states(self) -> int:
        return int(self.a.shape[0])

    @property
    def n_inputs(self) -> int:
        return int(self.b.shape[1])

    @property
    def n_outputs(self) -> int:
        return int(self.c.shape[0])

    @property
    def discrete(self) -> bool:
        """True for a discrete-time model (``dt`` set)."""
        return self.dt is not None

    def input_index(self, which: Signal) -> int:
        """The index of an input given by name or index (ValueError for an unknown one)."""
        return _index(which, self.input_names, "input")

    def output_index(self, which: Signal) -> int:
        """The index of an output given by name or index (ValueError for an unknown one)."""
        return _index(which, self.output_names, "output")

    def __repr__(self) -> str:
        time = "continuous" if self.dt is None else f"discrete, dt = {self.dt:g} s"
        label = f" {self.name!r}" if self.name else ""
        return (f"<flexarm.LinearModel{label}: {self.kind}, {time}, {self.n_states} states, "
                f"{self.n_inputs} inputs, {self.n_outputs} outputs>")

    # -------------------------------------------------------------------------------- poles

    def poles(self) -> np.ndarray:
        """The eigenvalues of A (numpy's order): s-plane poles of a continuous model, z-plane
        poles of a discrete one."""
        return np.asarray(np.linalg.eigvals(self.a), dtype=np.complex128)

    def continuous_poles(self) -> np.ndarray:
        """The poles' continuous-time equivalents ``s`` (the poles themselves when
        continuous, ``ln(z) / dt`` when discrete), in the order of :meth:`poles`."""
        return continuous_equivalent(self.poles(), self.dt)

    def is_stable(self) -> bool:
        """Every pole strictly inside the unit circle (discrete) or the left half-plane."""
        p = self.poles()
        if len(p) == 0:
            return True
        return bool(np.all(np.abs(p) < 1)) if self.discrete else bool(np.all(p.real < 0))

    def pole_table(self) -> List[Dict[str, float]]:
        """One row per pole, sorted by frequency: the pole (``real``, ``imag``, its
        ``magnitude``), and its continuous equivalent's natural frequency ``frequency_hz``
        (|s|/2π) and ``damping_ratio`` (−Re(s)/|s|; negative for an unstable pole, NaN for
        s = 0). JSON-ready except for NaN/inf (see :func:`flexarm._core.to_json`)."""
        p = self.poles()
        s = continuous_equivalent(p, self.dt)
        hz, zeta = _frequency_and_damping(s)
        order = np.lexsort((p.imag, hz))
        return [{"real": float(p[i].real), "imag": float(p[i].imag),
                 "magnitude": float(abs(p[i])), "frequency_hz": float(hz[i]),
                 "damping_ratio": float(zeta[i])} for i in order]

    def modes(self) -> "Modes":
        """The oscillatory poles (one per complex pair, Im > 0) as modes, ascending in
        frequency: natural frequency (Hz) and damping ratio of the continuous equivalents and
        the mode shapes, from the eigenvectors: the coordinates' part when the states begin
        with the coordinates (a mechanical model), else every state; each column turned real
        and scaled so that its largest entry is 1. ``tip`` is None."""
        values, vectors = np.linalg.eig(self.a)
        s = continuous_equivalent(values, self.dt)
        keep = [i for i in range(len(s)) if s[i].imag > 0 and np.isfinite(s[i])]
        hz, zeta = _frequency_and_damping(s[keep])
        order = np.argsort(hz, kind="stable")
        names = self.coordinate_names
        rows = len(names) if names and tuple(self.state_names[:len(names)]) == names else \
            self.n_states
        shapes = np.zeros((rows, len(keep)))
        for column, k in enumerate(np.asarray(keep, dtype=int)[order]):
            v = vectors[:rows, k]
            big = int(np.argmax(np.abs(v)))
            if abs(v[big]) > 0:
                real = (v * np.conj(v[big]) / abs(v[big])).real
                shapes[:, column] = real / real[big]
        return Modes(
            frequency_hz=hz[order], damping_ratio=zeta[order], shapes=shapes, tip=None,
            coordinate_names=tuple(names[:rows]) if rows == len(names) else
            tuple(self.state_names), operating_point=self.operating_point, joints="model")

    # ---------------------------------------------------------------------- frequency response

    def response(self, freqs_hz: Any, inputs: Optional[Sequence[Signal]] = None,
                 outputs: Optional[Sequence[Signal]] = None) -> np.ndarray:
        """The complex frequency response ``H = C (sI − A)⁻¹ B + D`` at ``freqs_hz`` (s =
        j2πf, or z = e^{j2πf dt} when discrete): an array frequencies × outputs × inputs
        (every input and output unless selected by name or index). At a frequency on a pole
        the entries are ``inf``."""
        f = np.atleast_1d(np.asarray(freqs_hz, dtype=np.float64))
        if f.ndim != 1:
            raise ValueError(f"freqs_hz must be 1-D, got shape {f.shape}")
        if not np.all(np.isfinite(f)):
            raise ValueError("freqs_hz must be finite")
        cols = [self.input_index(i) for i in inputs] if inputs is not None else \
            list(range(self.n_inputs))
        rows = [self.output_index(o) for o in outputs] if outputs is not None else \
            list(range(self.n_outputs))
        b = self.b[:, cols].astype(np.complex128)
        c = self.c[rows, :]
        d = self.d[np.ix_(rows, cols)]
        n = self.n_states
        if n == 0:
            return np.broadcast_to(d, (len(f), len(rows), len(cols))).astype(np.complex128)
        w = 2j * math.pi * f
        points = np.exp(w * self.dt) if self.dt is not None else w
        out = np.empty((len(f), len(rows), len(cols)), dtype=np.complex128)
        eye = np.eye(n)
        chunk = max(1, 4_000_000 // max(1, n * n))
        for start in range(0, len(f), chunk):
            p = points[start:start + chunk]
            m = p[:, None, None] * eye - self.a
            try:
                x = np.linalg.solve(m, np.broadcast_to(b, (len(p), n, len(cols))))
                out[start:start + chunk] = c @ x + d
            except np.linalg.LinAlgError:
                for k, pk in enumerate(p):
                    try:
                        xk = np.linalg.solve(pk * eye - self.a, b)
                        out[start + k] = c @ xk + d
                    except np.linalg.LinAlgError:
                        out[start + k] = complex(math.inf, 0.0)
        return out

    def frequency_response(self, freqs_hz: Any, input: Signal = 0,
                           output: Signal = 0) -> Tuple[np.ndarray, np.ndarray]:
        """Magnitude (dB, 20 log₁₀|H|) and phase (deg, unwrapped along ``freqs_hz``) of the
        response of ``output`` to ``input`` (each a name or an index) at ``freqs_hz``,
        computed as C (sI − A)⁻¹ B + D with s = j2πf (z = e^{j2πf dt} when discrete)."""
        h = self.response(freqs_hz, [input], [output])[:, 0, 0]
        return magnitude_db(h), phase_deg(h)

    # --------------------------------------------------------------------------- conversions

    def discretize(self, dt: float) -> "LinearModel":
        """The model sampled with a zero-order hold at period ``dt`` (exact: the block-matrix
        exponential, ``flexarm._native.zoh``); C and D are unchanged. ValueError for a model
        already discrete."""
        if self.dt is not None:
            raise ValueError(f"the model is already discrete (dt = {self.dt:g} s); "
                             "discretize a continuous one")
        period = float(dt)
        if not (math.isfinite(period) and period > 0):
            raise ValueError(f"dt must be a period > 0 (s), got {dt!r}")
        ad, bd = _native.zoh(np.ascontiguousarray(self.a), np.ascontiguousarray(self.b),
                             period)
        return LinearModel(np.asarray(ad), np.asarray(bd), self.c, self.d,
                           state_names=self.state_names, input_names=self.input_names,
                           output_names=self.output_names, dt=period, kind=self.kind,
                           operating_point=self.operating_point,
                           coordinate_names=self.coordinate_names, name=self.name)

    def select(self, inputs: Optional[Sequence[Signal]] = None,
               outputs: Optional[Sequence[Signal]] = None) -> "LinearModel":
        """The model with only some inputs and outputs (by name or index, in that order)."""
        cols = [self.input_index(i) for i in inputs] if inputs is not None else \
            list(range(self.n_inputs))
        rows = [self.output_index(o) for o in outputs] if outputs is not None else \
            list(range(self.n_outputs))
        return LinearModel(self.a, self.b[:, cols], self.c[rows, :],
                           self.d[np.ix_(rows, cols)], state_names=self.state_names,
                           input_names=tuple(self.input_names[i] for i in cols),
                           output_names=tuple(self.output_names[o] for o in rows),
                           dt=self.dt, kind=self.kind, operating_point=self.operating_point,
                           coordinate_names=self.coordinate_names, name=self.name)

    def to_control(self) -> Any:
        """The model as a python-control ``StateSpace`` (``dt`` 0 when continuous, else the
        period), with the state, input and output names as its labels — a ``.`` in a name
        (``curvature1@0.5``, ``law.integral``) becomes ``_`` (``curvature1@0_5``):
        python-control does not allow dots in signal names. Needs python-control:
        ``pip install control``."""
        control = need("control", "LinearModel.to_control", package="control")

        def label(names: Sequence[str]) -> List[str]:
            return [n.replace(".", "_") for n in names]

        return control.ss(self.a, self.b, self.c, self.d,
                          0 if self.dt is None else self.dt,
                          states=label(self.state_names), inputs=label(self.input_names),
                          outputs=label(self.output_names), name=self.name or None)

    def to_dict(self) -> Dict[str, Any]:
        """The model as plain lists, floats and strings (JSON-ready, see
        :func:`flexarm._core.to_json` for the non-finite numbers)."""
        return {
            "name": self.name, "kind": self.kind, "dt": self.dt,
            "a": self.a.tolist(), "b": self.b.tolist(), "c": self.c.tolist(),
            "d": self.d.tolist(), "state_names": list(self.state_names),
            "input_names": list(self.input_names), "output_names": list(self.output_names),
            "coordinate_names": list(self.coordinate_names),
            "operating_point": None if self.operating_point is None else
            self.operating_point.to_dict(),
        }


def magnitude_db(h: Any) -> np.ndarray:
    """20 log₁₀|h| (−inf where h = 0)."""
    with np.errstate(divide="ignore"):
        return np.asarray(20 * np.log10(np.abs(np.asarray(h))), dtype=np.float64)


def phase_deg(h: Any) -> np.ndarray:
    """The phase of ``h`` in degrees, unwrapped along its (last) axis."""
    return np.asarray(np.degrees(np.unwrap(np.angle(np.asarray(h)))), dtype=np.float64)


@dataclass(frozen=True, eq=False)
class Modes:
    """Vibration modes of an arm at a pose (see :func:`modes`), ascending in frequency.

    ``frequency_hz`` and ``damping_ratio`` (1-D, one per mode): the natural frequency |λ|/2π
    of each mode and its damping ratio; ``shapes`` (coordinates × modes): each column the
    mode's shape, scaled so that its largest entry is 1; ``tip`` (2 × modes, or None): the tip
    x, y displacement of the mass-normalised mode; ``coordinate_names`` the rows of
    ``shapes``; ``joints`` ``"clamped"`` or ``"free"`` (``"model"`` for the modes of a
    :class:`LinearModel`). A mode that is unstable (the pose is not a stable equilibrium: a
    negative stiffness) has a negative frequency, −√|ω²|/2π, and a NaN damping ratio;
    ``rigid_body_modes`` counts the zero-frequency modes left out.
    """

    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    shapes: np.ndarray
    tip: Optional[np.ndarray] = None
    coordinate_names: Tuple[str, ...] = ()
    operating_point: Optional[OperatingPoint] = None
    joints: str = "clamped"
    #: Rigid-body modes (zero frequency) left out of the arrays.
    rigid_body_modes: int = 0

    def __post_init__(self) -> None:
        setter = object.__setattr__
        setter(self, "frequency_hz", _frozen(self.frequency_hz, 1, "frequency_hz"))
        setter(self, "damping_ratio", _frozen(self.damping_ratio, 1, "damping_ratio"))
        setter(self, "shapes", _frozen(self.shapes, 2, "shapes"))
        if self.tip is not None:
            setter(self, "tip", _frozen(self.tip, 2, "tip"))
        setter(self, "coordinate_names", tuple(str(x) for x in self.coordinate_names))

    def __len__(self) -> int:
        return int(len(self.frequency_hz))

    def __repr__(self) -> str:
        hz = ", ".join(f"{f:.4g}" for f in self.frequency_hz[:6])
        more = ", …" if len(self) > 6 else ""
        return f"<flexarm.Modes ({self.joints}): {len(self)} modes, [{hz}{more}] Hz>"

    @classmethod
    def from_native(cls, raw: Mapping[str, Any], joints: str) -> "Modes":
        point = raw.get("operating_point")
        tip = raw.get("tip")
        return cls(frequency_hz=raw["frequency_hz"], damping_ratio=raw["damping_ratio"],
                   shapes=raw["shapes"], tip=None if tip is None else tip,
                   coordinate_names=tuple(raw.get("coordinate_names", ())),
                   operating_point=None if point is None else OperatingPoint.from_dict(point),
                   joints=joints, rigid_body_modes=int(raw.get("rigid_body_modes", 0)))


# ------------------------------------------------------------------------------ from a scenario


def _scenario_text(scenario: Scenario) -> Tuple[str, str]:
    """(JSON text, name) of a scenario given as :func:`flexarm.simulate` takes it; a
    ScenarioError as :func:`flexarm.simulate` raises it."""
    if isinstance(scenario, Mapping):
        _, text, name = _read_source(scenario)
        return text, name
    data = load_scenario(scenario)  # names the file, or lists the shipped names
    path, _ = _locate(scenario)
    return json.dumps(data, allow_nan=False), path.stem


def _at_json(at: Any, function: str) -> str:
    """The JSON text of an operating point ``at`` (see :data:`At`); ScenarioError naming
    ``<function>.at`` when it cannot be one."""
    path = f"{function}.at"
    if isinstance(at, np.ndarray) or (isinstance(at, (list, tuple)) and not isinstance(at, str)):
        at = {"q": at}
    if not isinstance(at, (str, Mapping)):
        message = ('must be "initial", "final" or a pose {"q": [...]}, got '
                   f"{type(at).__name__}")
        raise ScenarioError(f"{path}: {message}", path, message)
    return json.dumps(_plain(at, path), allow_nan=False)


def _outputs(outputs: Any) -> Optional[List[str]]:
    if outputs is None:
        return None
    path = "linearize.outputs"
    if isinstance(outputs, str):
        outputs = [outputs]
    if not isinstance(outputs, (list, tuple)):
        message = f"must be a list of output names, got {type(outputs).__name__}"
        raise ScenarioError(f"{path}: {message}", path, message)
    names: List[str] = []
    for i, name in enumerate(outputs):
        if not isinstance(name, str):
            message = f"an output is named by a str, got {type(name).__name__}"
            raise ScenarioError(f"{path}[{i}]: {message}", f"{path}[{i}]", message)
        names.append(name)
    return names


def linearize(scenario: Scenario, at: At = "initial", outputs: Optional[Sequence[str]] = None,
              closed_loop: bool = False) -> LinearModel:
    """The linear model of a scenario's arm about an operating point.

    ``scenario`` is taken as :func:`flexarm.simulate` takes it (a dict, a path, a shipped
    name). ``at`` is ``"initial"`` (the scenario's initial pose), ``"final"`` (where its run
    ends: the scenario is simulated first) or a pose ``{"q": [...]}`` — the pose coordinates
    (joint angles; link angles of elastic joints) or every coordinate; a list of numbers stands
    for ``{"q": list}``. At a pose the plant is linearized about its static equilibrium there
    (the deflections and the holding torque that keep it still under gravity).

    ``outputs`` names C's rows: a coordinate (``"theta1"``, ``"delta11"``, ``"link1"``), its
    rate (``"theta1_rate"``), ``"tip_x"``, ``"tip_y"``, ``"tip_angle"``, the curvature
    ``"curvature<i>@<x>"`` (1/m) or bending moment ``"moment<i>@<x>"`` (N m) of link i
    (1-based) at x (m); by default every coordinate and the tip (x, y).

    ``closed_loop=False`` gives the plant: continuous time, inputs the actuator torques.
    ``closed_loop=True`` closes it with the scenario's law at its control period: discrete
    time, ``x[k+1] = A x[k] + B w[k]`` with ``w`` a torque added to the law's command (the
    law's own states are states too). Raises :class:`ScenarioError` naming the field
    (``linearize.at``, ``linearize.outputs[2]``) or the scenario's own.
    """
    text, name = _scenario_text(scenario)
    if not isinstance(closed_loop, (bool, np.bool_)):
        message = f"must be True or False, got {type(closed_loop).__name__}"
        raise ScenarioError(f"linearize.closed_loop: {message}", "linearize.closed_loop",
                            message)
    raw = _native.linearize(text, _at_json(at, "linearize"), _outputs(outputs),
                            bool(closed_loop))
    return LinearModel.from_native(raw, name=name)


def _joints(joints: Any, function: str) -> str:
    if not isinstance(joints, str):
        path = f"{function}.joints"
        message = f'must be "clamped" or "free", got {type(joints).__name__}'
        raise ScenarioError(f"{path}: {message}", path, message)
    return joints


def _native_modes(text: str, at_json: str, joints: str, function: str) -> Dict[str, Any]:
    """``_native.modes``; its errors of the operating point and the joints (``modes.at``,
    ``modes.joints``; ``linearize.*`` from a build before they were renamed) named after the
    function called (``modes_sweep.joints``)."""
    try:
        return _native.modes(text, at_json, joints)
    except ScenarioError as e:
        for prefix in ("modes", "linearize"):
            for field in ("at", "joints"):
                native = f"{prefix}.{field}"
                if e.path == native or e.path.startswith((native + ".", native + "[")):
                    path = function + e.path[len(prefix):]
                    if path == e.path:
                        raise
                    raise ScenarioError(f"{path}: {e.message}", path, e.message) from None
        raise


def modes(scenario: Scenario, at: At = "initial", joints: str = "clamped") -> Modes:
    """The vibration modes of a scenario's assembled arm at a pose (``at`` as in
    :func:`linearize`), about its static equilibrium there: with the joints ``"clamped"``
    (the joint angles — motor angles of elastic joints — locked) or ``"free"`` (zero torque
    perturbation). Frequencies ascend; see :class:`Modes`. Raises :class:`ScenarioError`
    naming ``modes.at`` or ``modes.joints``."""
    text, _ = _scenario_text(scenario)
    joints = _joints(joints, "modes")
    raw = _native_modes(text, _at_json(at, "modes"), joints, "modes")
    return Modes.from_native(raw, joints)


_POSE = re.compile(r"(theta|link)\d*")


def modes_sweep(scenario: Scenario, coordinate: str, angles_rad: Any,
                joints: str = "clamped") -> np.ndarray:
    """The mode frequencies (Hz) as one pose coordinate sweeps: an array angles × modes, row
    k the frequencies of :func:`modes` at the pose with ``coordinate`` (a joint or link
    angle, ``"theta2"``) at ``angles_rad[k]`` and the other pose coordinates at the
    scenario's initial pose. Where a pose has fewer modes than another (a rigid-body mode left
    out) its row ends in NaN. Raises :class:`ScenarioError` naming ``modes_sweep.coordinate``
    for a coordinate that is not a pose coordinate."""
    text, _ = _scenario_text(scenario)
    joints = _joints(joints, "modes_sweep")
    angles = np.atleast_1d(np.asarray(angles_rad, dtype=np.float64))
    if angles.ndim != 1 or not np.all(np.isfinite(angles)):
        raise ScenarioError("modes_sweep.angles_rad: must be a 1-D sequence of finite angles",
                            "modes_sweep.angles_rad", "must be a 1-D sequence of finite angles")
    start = _native_modes(text, json.dumps("initial"), joints, "modes_sweep")
    names = list(start["coordinate_names"])
    pose = [i for i, n in enumerate(names) if _POSE.fullmatch(n)]
    if not isinstance(coordinate, str) or coordinate not in [names[i] for i in pose]:
        path = "modes_sweep.coordinate"
        message = (f"{coordinate!r} is not a pose coordinate of this arm (one of "
                   f"{', '.join(names[i] for i in pose)})")
        raise ScenarioError(f"{path}: {message}", path, message)
    q0 = np.asarray(start["operating_point"]["q"], dtype=np.float64)
    which = names.index(coordinate)
    rows = []
    for angle in angles:
        q = {i: float(q0[i]) for i in pose}
        q[which] = float(angle)
        raw = _native_modes(text, json.dumps({"q": [q[i] for i in pose]}), joints,
                            "modes_sweep")
        rows.append(np.asarray(raw["frequency_hz"], dtype=np.float64))
    if not rows:
        return np.empty((0, len(np.asarray(start["frequency_hz"]))))
    # The count can change along a sweep (a rigid-body mode is left out where it appears):
    # the missing entries are NaN.
    width = max(len(r) for r in rows)
    return np.vstack([np.concatenate([r, np.full(width - len(r), math.nan)]) for r in rows])

