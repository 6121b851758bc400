"""``python -m flexarm validate``: every shipped paper experiment against the paper.

The checks live with the experiment: each scenario file ends with a ``[validation]`` table,

.. code-block:: toml

    [validation]
    source = "deluca_siciliano"            # one of SOURCES

    [[validation.checks]]
    id = "theta_settling"                  # unique in the file
    quantity = "time from which |θ − θ_des| ≤ 0.5° for good"
    measure = "settling_time"              # one of MEASURES
    params = { band = 0.5, unit = "deg" }  # the measure's parameters (window, band, ...)
    unit = "s"                             # unit of ours, paper and tolerance
    paper = 2.0                            # the paper's printed number (omit when it has none)
    paper_text = "\"well within 2 s\" (§V, Fig. 2)"
    tolerance = { le = 2.0 }               # omit: the row is only `reported`
    # relative_to = "<experiment>"         # ours = measure(this run) / measure(that run)
    # expect = "contradicts"               # the model contradicts the paper ...
    # note = "paper-notes.md#anchor"       # ... for the reason given there

and this module only evaluates them: the measures (keyed by id, with the parameters the file
gives) read "ours" from the result, and the tolerance is applied exactly as the file states it.
A row's status is

* ``pass`` — it has a tolerance and ours meets it;
* ``fail`` — it has a tolerance and ours misses it (or could not be measured, or the run
  diverged where it should not have), or it expects ``contradicts`` but now meets the paper;
* ``reported`` — no tolerance: a figure shown, not checked, and never counted as passing;
* ``contradicts`` — ours misses the paper and the file says the model contradicts the paper,
  with the reason in ``docs/paper-notes.md`` at ``note``.

A scenario without a ``[validation]`` table gets one ``reported`` row (nothing is checked).
"""

from __future__ import annotations

import copy
import json
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, cast

import numpy as np

from . import _native
from ._core import Result, load_scenario, simulate, simulate_many
from .scenario_types import ScenarioDict

Row = Dict[str, Any]

#: The five source papers (and input-shaping theory, for the shaped moves of issue 13), by the
#: key a ``[validation]`` table names.
SOURCES = {
    "deluca_siciliano": "De Luca & Siciliano 1993, Regulation of flexible arms under gravity",
    "cheong_chung_youm": "Cheong, Chung & Youm, Cartesian nonlinear PD of flexible arms",
    "deluca_lanari_ulivi": "De Luca, Lanari & Ulivi, output regulation of a two-segment "
    "flexible arm",
    "feliu": "Feliu, Rattan & Brown, Control of flexible arms with friction in the joints",
    "taghirad_khosravi": "Taghirad & Khosravi (with Spong), composite control of flexible "
    "joint robots",
    "input_shaping": "Input shaping: Singer & Seering 1990 (ZV, ZVD), Singhose et al. 1994–97 "
    "(EI); issue 13's bounds",
    "kane_ryan_banerjee": "Kane, Ryan & Banerjee 1987, Dynamics of a cantilever beam attached "
    "to a moving base (the spin-up beam)",
}

STATUSES = ("pass", "fail", "reported", "contradicts")

_DEG = 180.0 / math.pi


class ValidationSpecError(ValueError):
    """A ``[validation]`` table that cannot be evaluated as written (names the file)."""


# --------------------------------------------------------------------------------- tolerances


@dataclass(frozen=True)
class Tolerance:
    """One bound, as written in the file: ``le``/``lt``/``ge``/``gt`` a value, ``between``
    [lo, hi] (inclusive), ``abs`` (|ours − paper| ≤ a) or ``rel`` (|ours − paper| ≤ r·|paper|)."""

    kind: str
    value: Tuple[float, ...]

    KINDS = ("le", "lt", "ge", "gt", "between", "abs", "rel")

    @classmethod
    def parse(cls, spec: Any, where: str, paper: Optional[float]) -> "Tolerance":
        if not isinstance(spec, Mapping) or len(spec) != 1:
            raise ValidationSpecError(
                f"{where}: tolerance must be a table with exactly one of {cls.KINDS}, "
                f"got {spec!r}")
        ((kind, raw),) = spec.items()
        if kind not in cls.KINDS:
            raise ValidationSpecError(
                f"{where}: unknown tolerance kind {kind!r}, expected one of {cls.KINDS}")
        values = raw if isinstance(raw, list) else [raw]
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
            raise ValidationSpecError(f"{where}: tolerance {kind} must be numbers, got {raw!r}")
        numbers = tuple(float(v) for v in values)
        if not all(math.isfinite(v) for v in numbers):
            raise ValidationSpecError(f"{where}: tolerance {kind} must be finite, got {raw!r}")
        if kind == "between":
            if len(numbers) != 2 or not numbers[0] <= numbers[1]:
                raise ValidationSpecError(
                    f"{where}: tolerance between must be [lo, hi] with lo <= hi, got {raw!r}")
        elif len(numbers) != 1 or isinstance(raw, list):
            raise ValidationSpecError(f"{where}: tolerance {kind} takes one number, got {raw!r}")
        if kind in ("abs", "rel"):
            if paper is None:
                raise ValidationSpecError(
                    f"{where}: tolerance {kind} is relative to the paper's value; give `paper`")
            if numbers[0] < 0:
                raise ValidationSpecError(f"{where}: tolerance {kind} must be >= 0")
        return cls(kind, numbers)

    def holds(self, ours: float, paper: Optional[float]) -> bool:
        """Whether ``ours`` meets the bound (NaN never does)."""
        if math.isnan(ours):
            return False
        v = self.value
        if self.kind == "le":
            return ours <= v[0]
        if self.kind == "lt":
            return ours < v[0]
        if self.kind == "ge":
            return ours >= v[0]
        if self.kind == "gt":
            return ours > v[0]
        if self.kind == "between":
            return v[0] <= ours <= v[1]
        assert paper is not None  # parse() guarantees it
        half = v[0] if self.kind == "abs" else v[0] * abs(paper)
        # Only the rounding of the subtraction itself is forgiven (a few ulps), so that
        # 0.16 is within 0.15 ± 0.01 as written.
        rounding = 4 * sys.float_info.epsilon * max(abs(ours), abs(paper), half)
        return abs(ours - paper) <= half + rounding

    def describe(self, unit: str = "") -> str:
        """The bound as text, from the same numbers :meth:`holds` uses."""
        u = "" if unit in ("", "×") else f" {unit}"
        v = [_num(x) for x in self.value]
        if self.kind in ("le", "lt", "ge", "gt"):
            op = {"le": "≤", "lt": "<", "ge": "≥", "gt": ">"}[self.kind]
            return f"{op} {v[0]}{u}"
        if self.kind == "between":
            return f"{v[0]} … {v[1]}{u}"
        if self.kind == "abs":
            return f"paper ± {v[0]}{u}"
        return f"paper ± {_num(100.0 * self.value[0])} %"


def _num(x: float) -> str:
    """A number as the paper would print it: positional, shortest round-trip digits (2.0 as
    2, 7.6e-05 as 0.000076)."""
    if not math.isfinite(x) or (x != 0 and not 1e-7 <= abs(x) < 1e15):
        return repr(x)
    return str(np.format_float_positional(x, trim="-"))


# ----------------------------------------------------------------------------------- measures


@dataclass
class Context:
    """What a measure may read: the run, its scenario, and further runs of variants of it."""

    result: Result
    scenario: Mapping[str, Any]
    name: str
    cache: Dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Measure:
    """A measure: ``fn(ctx, **params)`` in SI units (angles in rad); ``angles`` says that
    ``unit = "deg"`` (of the check or of a band parameter) converts it; ``through_divergence``
    that it is meaningful on a run that diverged (the others fail such a row)."""

    fn: Callable[..., float]
    params: Tuple[str, ...]
    doc: str
    angles: bool = True
    through_divergence: bool = False


def _window(r: Result, t0: float = 0.0, t1: Optional[float] = None,
            open_end: bool = False) -> np.ndarray:
    """Samples with t0 ≤ t ≤ t1 (t < t1 with ``open_end``); t1 = None: to the end."""
    keep = r.t >= t0 - 1e-9
    if t1 is not None:
        keep &= (r.t < t1 - 1e-9) if open_end else (r.t <= t1 + 1e-9)
    return keep


def _deflection_columns(r: Result) -> List[int]:
    return [j for j, n in enumerate(r.coordinate_names) if n.startswith("delta")]


def _max_abs_error(ctx: Context, t0: float = 0.0, t1: Optional[float] = None,
                   open_end: bool = False) -> float:
    e = np.abs(ctx.result.error[_window(ctx.result, t0, t1, open_end)])
    return float(e.max()) if e.size else math.nan


def _max_error_norm(ctx: Context, t0: float = 0.0, t1: Optional[float] = None,
                    open_end: bool = False) -> float:
    e = ctx.result.error[_window(ctx.result, t0, t1, open_end)]
    return float(np.linalg.norm(e, axis=1).max()) if e.size else math.nan


def _rms_error_norm(ctx: Context, t0: float = 0.0, t1: Optional[float] = None,
                    open_end: bool = False) -> float:
    e = ctx.result.error[_window(ctx.result, t0, t1, open_end)]
    return float(np.sqrt(np.mean(np.sum(e * e, axis=1)))) if e.size else math.nan


def _max_estimate_error(ctx: Context, prefix: str = "", t0: float = 0.0,
                        t1: Optional[float] = None) -> float:
    """max |q̂_j − q_j| over [t0, t1] and the coordinates named ``prefix…`` (NaN without an
    estimator)."""
    r = ctx.result
    if r.estimate_error_q is None:
        return math.nan
    cols = [j for j, n in enumerate(r.coordinate_names) if n.startswith(prefix)]
    data = r.estimate_error_q[_window(r, t0, t1)][:, cols]
    return float(np.abs(data).max()) if data.size else math.nan


def _error_2norm(ctx: Context, t0: float = 0.0, t1: Optional[float] = None,
                 open_end: bool = False) -> float:
    r = ctx.result
    e = r.error[_window(r, t0, t1, open_end)]
    if not e.size or len(r.t) < 2:
        return math.nan
    dt = float(r.t[1] - r.t[0])
    return float(math.sqrt(float((e * e).sum()) * dt))


def _settle(t: np.ndarray, x: np.ndarray, band: float) -> float:
    """First t_k from which x_j ≤ band for every later sample; inf when the last is out."""
    if not x.size:
        return math.nan
    outside = np.nonzero(x > band)[0]
    if not outside.size:
        return float(t[0])
    k = int(outside[-1]) + 1
    return float(t[k]) if k < len(t) else math.inf


def _settling_time(ctx: Context, band: Optional[float] = None,
                   fraction: Optional[float] = None, unit: str = "", t0: float = 0.0,
                   t1: Optional[float] = None) -> float:
    """First time in [t0, t1] from which max_i |e_i| stays ≤ band (in ``unit``), or ≤
    fraction · (its maximum over [t0, t1]), up to t1."""
    r = ctx.result
    keep = _window(r, t0, t1)
    x = np.abs(r.error[keep]).max(axis=1) if keep.any() else np.empty(0)
    if band is not None and fraction is None:
        limit = band / _DEG if unit == "deg" else float(band)
    elif fraction is not None and band is None:
        limit = float(fraction) * float(x.max()) if x.size else math.nan
    else:
        raise ValidationSpecError("settling_time: give exactly one of band, fraction")
    return _settle(r.t[keep], x, limit)


def _max_abs_coordinate(ctx: Context, prefix: str, rate: bool = False, t0: float = 0.0,
                        t1: Optional[float] = None) -> float:
    """max |q_j| (|q̇_j| with ``rate``) over the coordinates named ``prefix…``."""
    r = ctx.result
    cols = [j for j, n in enumerate(r.coordinate_names) if n.startswith(prefix)]
    if not cols:
        return math.nan
    data = (r.qd if rate else r.q)[_window(r, t0, t1)][:, cols]
    return float(np.abs(data).max()) if data.size else math.nan


def _peak_torque(ctx: Context, t0: float = 0.0, t1: Optional[float] = None) -> float:
    u = np.abs(ctx.result.u[_window(ctx.result, t0, t1)])
    return float(u.max()) if u.size else math.nan


def _potential_probe(ctx: Context, q: np.ndarray) -> float:
    """The model's energy at rest at configuration q: a one-period run of the same plant
    started there, its first energy sample (the kinetic part is zero)."""
    s = {k: copy.deepcopy(v) for k, v in ctx.scenario.items() if k != "validation"}
    s["duration_s"] = 1.0 / float(s["control_rate_hz"])
    s["initial_state"] = {"q": [float(x) for x in q], "qd": [0.0] * len(q)}
    s.pop("sensors", None)
    return float(simulate(cast(ScenarioDict, s)).energy[0])


def equilibrium_deflection(ctx: Context) -> np.ndarray:
    """δ_eq at θ = θ_des (the set point): the deflections that minimise the model's own
    potential energy (elastic + gravity) with the joints held at θ_des, i.e. K δ + g_δ(θ_des, δ)
    = 0 (seed 001 eq. 9). Found by Newton steps on finite differences of the energy of
    one-period runs started at rest (exact in one step for the model's potential, which is
    quadratic in δ); independent of the closed-loop run and of its last sample."""
    if "delta_eq" in ctx.cache:
        return np.asarray(ctx.cache["delta_eq"])
    r = ctx.result
    cols = _deflection_columns(r)
    joints = [j for j in range(len(r.coordinate_names)) if j not in cols]
    target = ctx.scenario.get("reference", {}).get("position")
    if not cols or target is None or len(target) != len(joints):
        raise ValidationSpecError(
            f"{ctx.name}: equilibrium deflection needs delta* coordinates and a set point "
            "with one value per joint")
    q = np.zeros(len(r.coordinate_names))
    q[joints] = [float(x) for x in target]
    n, h = len(cols), 1e-3
    delta = np.zeros(n)

    def energy(d: np.ndarray) -> float:
        qq = q.copy()
        qq[cols] = d
        return _potential_probe(ctx, qq)

    for _ in range(4):
        e0 = energy(delta)
        grad, hess, unit = np.zeros(n), np.zeros((n, n)), np.eye(n) * h
        plus = [energy(delta + unit[i]) for i in range(n)]
        minus = [energy(delta - unit[i]) for i in range(n)]
        for i in range(n):
            grad[i] = (plus[i] - minus[i]) / (2 * h)
            hess[i, i] = (plus[i] + minus[i] - 2 * e0) / h ** 2
            for j in range(i + 1, n):
                hess[i, j] = hess[j, i] = (
                    energy(delta + unit[i] + unit[j]) - energy(delta + unit[i] - unit[j])
                    - energy(delta - unit[i] + unit[j]) + energy(delta - unit[i] - unit[j])
                ) / (4 * h * h)
        step = np.linalg.solve(hess, -grad)
        delta = delta + step
        if float(np.abs(step).max()) < 1e-12:
            break
    ctx.cache["delta_eq"] = delta.tolist()
    return delta


def _equilibrium_deflection(ctx: Context, coordinate: str) -> float:
    names = [ctx.result.coordinate_names[j] for j in _deflection_columns(ctx.result)]
    if coordinate not in names:
        raise ValidationSpecError(f"{ctx.name}: no deflection coordinate {coordinate!r} "
                                  f"(have {names})")
    return float(equilibrium_deflection(ctx)[names.index(coordinate)])


def _deflection_settling_time(ctx: Context, band: float, t0: float = 0.0,
                              t1: Optional[float] = None) -> float:
    """First time from which max_j |δ_j − δ_eq,j| stays ≤ band (m)."""
    r = ctx.result
    keep = _window(r, t0, t1)
    d = np.abs(r.q[keep][:, _deflection_columns(r)] - equilibrium_deflection(ctx)).max(axis=1)
    return _settle(r.t[keep], d, band)


def _max_deflection_from_equilibrium(ctx: Context, t0: float = 0.0,
                                     t1: Optional[float] = None) -> float:
    """max over [t0, t1] and j of |δ_j − δ_eq,j| (m)."""
    r = ctx.result
    d = r.q[_window(r, t0, t1)][:, _deflection_columns(r)] - equilibrium_deflection(ctx)
    return float(np.abs(d).max()) if d.size else math.nan


def _error_growth_per_second(ctx: Context) -> float:
    """How fast the error grows, per second: (max ‖e‖ over the last window recorded / max ‖e‖
    over the window before)^(1/Δ), the two windows Δ = min(1 s, a quarter of the recorded
    span) long. A run that diverged (stopped at ``metrics.divergence_bound`` or a non-finite
    state) is measured on what it recorded; +inf when nothing was before the last window."""
    r = ctx.result
    if len(r.t) < 2:
        return math.inf if r.diverged else math.nan
    end, span = float(r.t[-1]), float(r.t[-1] - r.t[0])
    dt = min(1.0, span / 4.0)
    norms = np.linalg.norm(r.error, axis=1)
    last = norms[_window(r, end - dt, end)].max()
    before = norms[_window(r, end - 2.0 * dt, end - dt, open_end=True)].max()
    if not before > 0:
        return math.inf
    return float((last / before) ** (1.0 / dt))


def _move_end_time(ctx: Context) -> float:
    """The first recorded time from which the reference stays at its final value (to 1e-12
    relative): where a rest-to-rest move, shaped or not, comes to rest."""
    r = ctx.result
    ref = np.asarray(r.reference)
    if not len(r.t):
        return math.nan
    final = ref[-1]
    moved = np.nonzero((np.abs(ref - final) > 1e-12 * (1.0 + np.abs(final))).any(axis=1))[0]
    k = int(moved[-1]) + 1 if moved.size else 0
    return float(r.t[min(k, len(r.t) - 1)])


def _tip_positions(ctx: Context) -> np.ndarray:
    """The real tip (x, y) at every sample (m), from the plant's own kinematics (the last
    point of ``flexarm.shapes``)."""
    if "tip_xy" not in ctx.cache:
        text = json.dumps(dict(ctx.scenario), default=lambda x: x.tolist())
        q = np.ascontiguousarray(ctx.result.q, dtype=np.float64)
        points = np.asarray(_native.shapes(text, q, 2)["points"])
        ctx.cache["tip_xy"] = points[:, -1, -1, :]
    return np.asarray(ctx.cache["tip_xy"])


def _residual_vibration(ctx: Context, after_s: float = 0.0,
                        window_s: Optional[float] = None) -> float:
    """max ‖p_tip − p_tip(end of run)‖ (m) over [t_e + after_s, t_e + after_s + window_s],
    t_e the time the reference comes to rest (:func:`_move_end_time`): the vibration a move
    leaves, each run measured the same time after its own move ends."""
    r = ctx.result
    if r.diverged or not len(r.t):
        return math.nan
    t0 = _move_end_time(ctx) + float(after_s)
    keep = _window(r, t0, None if window_s is None else t0 + float(window_s))
    tip = _tip_positions(ctx)
    d = np.linalg.norm(tip[keep] - tip[-1], axis=1)
    return float(d.max()) if d.size else math.nan


def _tip_settling_time(ctx: Context, fraction: float = 0.01) -> float:
    """First time from which ‖p_tip − p_tip(end)‖ stays ≤ fraction · ‖p_tip(end) − p_tip(0)‖,
    the real tip from the plant's kinematics: when a rest-to-rest move, by any law, has
    settled within that fraction of its length."""
    r = ctx.result
    if r.diverged or not len(r.t):
        return math.nan
    tip = _tip_positions(ctx)
    length = float(np.linalg.norm(tip[-1] - tip[0]))
    return _settle(r.t, np.linalg.norm(tip - tip[-1], axis=1), float(fraction) * length)


#: Every measure a ``[[validation.checks]]`` entry may name, with its parameters.
MEASURES: Dict[str, Measure] = {
    "max_abs_error": Measure(
        _max_abs_error, ("t0", "t1", "open_end"),
        "max over the samples in [t0, t1] and the components of |reference − output|"),
    "max_error_norm": Measure(
        _max_error_norm, ("t0", "t1", "open_end"),
        "max over the samples in [t0, t1] of the Euclidean norm of the error vector"),
    "rms_error_norm": Measure(
        _rms_error_norm, ("t0", "t1", "open_end"),
        "√(mean over the samples in [t0, t1] of ‖e_k‖²): the RMS of the error vector's norm"),
    "max_estimate_error": Measure(
        _max_estimate_error, ("prefix", "t0", "t1"),
        "max |q̂_j − q_j| over [t0, t1] and the coordinates named prefix… (an estimator's run)",
        angles=False),
    "error_2norm": Measure(
        _error_2norm, ("t0", "t1", "open_end"),
        "√(Σ ‖e_k‖² Δt) over the samples in [t0, t1] (t < t1 with open_end)"),
    "settling_time": Measure(
        _settling_time, ("band", "fraction", "unit", "t0", "t1"),
        "first time from which max_i |e_i| stays within the band (or fraction of its peak)",
        angles=False),
    "max_abs_coordinate": Measure(
        _max_abs_coordinate, ("prefix", "rate", "t0", "t1"),
        "max |q_j| (or |q̇_j|) over the coordinates whose name starts with prefix"),
    "peak_torque": Measure(_peak_torque, ("t0", "t1"), "max |u| over [t0, t1]", angles=False),
    "equilibrium_deflection": Measure(
        _equilibrium_deflection, ("coordinate",),
        "δ_eq of one coordinate at the set point (model potential minimum, eq. 9)",
        angles=False),
    "deflection_settling_time": Measure(
        _deflection_settling_time, ("band", "t0", "t1"),
        "first time from which max_j |δ_j − δ_eq,j| stays ≤ band (m)", angles=False),
    "max_deflection_from_equilibrium": Measure(
        _max_deflection_from_equilibrium, ("t0", "t1"),
        "max over [t0, t1] of |δ_j − δ_eq,j| (m)", angles=False),
    "move_end_time": Measure(
        _move_end_time, (),
        "first time from which the reference stays at its final value (a move at rest)",
        angles=False),
    "residual_vibration": Measure(
        _residual_vibration, ("after_s", "window_s"),
        "max ‖p_tip − p_tip(end)‖ (m) over [t_e + after_s, t_e + after_s + window_s], t_e the "
        "move's end", angles=False),
    "tip_settling_time": Measure(
        _tip_settling_time, ("fraction",),
        "first time from which ‖p_tip − p_tip(end)‖ stays ≤ fraction · ‖p_tip(end) − p_tip(0)‖",
        angles=False),
    "error_growth_per_second": Measure(
        _error_growth_per_second, (),
        "max ‖e‖ over the last second / over the second before (inf: diverged)",
        angles=False, through_divergence=True),
    "max_abs_error_recorded": Measure(
        _max_abs_error, ("t0", "t1", "open_end"),
        "max_abs_error over what the run recorded, also when it diverged (a run that blew up "
        "by design, compared with one that did not)", through_divergence=True),
}


# ------------------------------------------------------------------------------------- checks


@dataclass(frozen=True)
class Check:
    """One ``[[validation.checks]]`` entry of one experiment, as the file states it."""

    experiment: str
    id: str
    quantity: str
    measure: str
    params: Mapping[str, Any]
    unit: str = ""
    paper: Optional[float] = None
    paper_text: str = ""
    tolerance: Optional[Tolerance] = None
    relative_to: Optional[str] = None
    expect: Optional[str] = None
    note: str = ""

    FIELDS = ("id", "quantity", "measure", "params", "unit", "paper", "paper_text",
              "tolerance", "relative_to", "expect", "note")

    def measure_on(self, ctx: Context) -> float:
        """The measure on one run, in the check's unit (deg when ``unit = "deg"``)."""
        m = MEASURES[self.measure]
        try:
            value = float(m.fn(ctx, **self.params))
        except ValidationSpecError as e:
            raise ValidationSpecError(f"{self.experiment}: check {self.id}: {e}") from e
        except (TypeError, ValueError) as e:
            raise ValidationSpecError(
                f"{self.experiment}: check {self.id}: measure {self.measure} cannot be "
                f"evaluated with params {dict(self.params)}: {e}") from e
        if m.angles and self.unit == "deg":
            value *= _DEG
        return value


def _string(entry: Mapping[str, Any], key: str, where: str, required: bool = False) -> str:
    value = entry.get(key, "")
    if required and not value:
        raise ValidationSpecError(f"{where}: `{key}` is required")
    if not isinstance(value, str):
        raise ValidationSpecError(f"{where}: `{key}` must be a string, got {value!r}")
    return value


def checks_for(scenario: Mapping[str, Any], name: str) -> Tuple[str, List[Check]]:
    """(source key, checks) of a scenario, read from its ``[validation]`` table; ("", [])
    without one. Raises :class:`ValidationSpecError` for a table that cannot be evaluated as
    written (unknown key, measure, parameter, tolerance kind; ``contradicts`` without a note)."""
    table = scenario.get("validation")
    if table is None:
        return "", []
    where = f"{name}: [validation]"
    if not isinstance(table, Mapping):
        raise ValidationSpecError(f"{where} must be a table")
    unknown = set(table) - {"source", "checks"}
    if unknown:
        raise ValidationSpecError(f"{where}: unknown keys {sorted(unknown)}")
    source = table.get("source")
    if source not in SOURCES:
        raise ValidationSpecError(
            f"{where}: source must be one of {sorted(SOURCES)}, got {source!r}")
    entries = table.get("checks", [])
    if not isinstance(entries, list) or not entries:
        raise ValidationSpecError(f"{where}: needs at least one [[validation.checks]] entry")
    checks: List[Check] = []
    seen = set()
    for i, entry in enumerate(entries):
        at = f"{where}.checks[{i}]"
        if not isinstance(entry, Mapping):
            raise ValidationSpecError(f"{at} must be a table")
        extra = set(entry) - set(Check.FIELDS)
        if extra:
            raise ValidationSpecError(f"{at}: unknown keys {sorted(extra)}")
        cid = _string(entry, "id", at, required=True)
        at = f"{where}.checks[{i}] ({cid})"
        if cid in seen:
            raise ValidationSpecError(f"{at}: duplicate id")
        seen.add(cid)
        measure = _string(entry, "measure", at, required=True)
        if measure not in MEASURES:
            raise ValidationSpecError(
                f"{at}: unknown measure {measure!r}, expected one of {sorted(MEASURES)}")
        params = entry.get("params", {})
        if not isinstance(params, Mapping):
            raise ValidationSpecError(f"{at}: params must be a table")
        bad = set(params) - set(MEASURES[measure].params)
        if bad:
            raise ValidationSpecError(
                f"{at}: measure {measure} takes {list(MEASURES[measure].params)}, "
                f"not {sorted(bad)}")
        paper = entry.get("paper")
        if paper is not None and (isinstance(paper, bool) or not isinstance(paper, (int, float))):
            raise ValidationSpecError(f"{at}: paper must be the paper's number, got {paper!r}")
        paper_value = None if paper is None else float(paper)
        tolerance = (Tolerance.parse(entry["tolerance"], at, paper_value)
                     if "tolerance" in entry else None)
        expect = entry.get("expect")
        note = _string(entry, "note", at)
        if expect is not None:
            if expect != "contradicts":
                raise ValidationSpecError(f"{at}: expect must be \"contradicts\", got {expect!r}")
            if tolerance is None:
                raise ValidationSpecError(f"{at}: expect = contradicts needs the tolerance "
                                          "the paper's claim sets")
            if not note.startswith("paper-notes.md#"):
                raise ValidationSpecError(
                    f"{at}: expect = contradicts needs note = \"paper-notes.md#<anchor>\"")
        relative_to = entry.get("relative_to")
        if relative_to is not None and not isinstance(relative_to, str):
            raise ValidationSpecError(f"{at}: relative_to must be an experiment's name")
        checks.append(Check(
            experiment=name, id=cid, quantity=_string(entry, "quantity", at, required=True),
            measure=measure, params=dict(params), unit=_string(entry, "unit", at),
            paper=paper_value, paper_text=_string(entry, "paper_text", at),
            tolerance=tolerance, relative_to=relative_to, expect=expect, note=note))
    return str(source), checks


# ----------------------------------------------------------------------------------- evaluate


def status_of(check: Check, ours: float, diverged_where_not_allowed: bool = False
              ) -> Tuple[str, str]:
    """(status, reason) of one row with value ``ours``: exactly the tolerance the file states."""
    if check.tolerance is None:
        return "reported", ""
    if diverged_where_not_allowed:
        return "fail", "the run diverged"
    if math.isnan(ours):
        return "fail", "no value (empty window or missing data)"
    met = check.tolerance.holds(ours, check.paper)
    if check.expect == "contradicts":
        if met:
            return "fail", ("declared `contradicts` but meets the paper's value now: update "
                            f"the scenario file and {check.note}")
        return "contradicts", f"the model contradicts the paper: see {check.note}"
    return ("pass", "") if met else ("fail", "outside the tolerance")


def evaluate(check: Check, ctx: Context, other: Optional[Context] = None,
             source: str = "") -> Row:
    """The row of one check on one run (``other``: the run of ``relative_to``)."""
    r = ctx.result
    measure = MEASURES[check.measure]
    diverged = bool(r.diverged) and not measure.through_divergence
    if check.relative_to is not None:
        if other is None:
            ours = math.nan
        else:
            diverged = diverged or (bool(other.result.diverged)
                                    and not measure.through_divergence)
            ours = check.measure_on(ctx) / check.measure_on(other)
    else:
        ours = check.measure_on(ctx)
    status, reason = status_of(check, ours, diverged)
    if check.relative_to is not None and other is None:
        status, reason = "fail", f"relative_to {check.relative_to!r}: no such experiment run"
    return row_of(check, ours, status, reason, source, r)


def _fmt(x: float) -> Any:
    if math.isfinite(x):
        return float(f"{x:.4g}")
    return str(x)


def row_of(check: Check, ours: float, status: str, reason: str, source: str,
           result: Optional[Result] = None) -> Row:
    """The JSON row (also what the Markdown table is made of)."""
    shown = _fmt(ours)
    if result is not None and result.diverged and math.isinf(ours):
        when = "before the first sample" if result.diverged_at is None else \
            f"at {result.diverged_at:.4g} s"
        shown_text = f"diverged {when}"
    else:
        shown_text = f"{ours:.4g}"
    return {
        "experiment": check.experiment,
        "source": source,
        "source_paper": SOURCES.get(source, "—"),
        "check": check.id,
        "quantity": check.quantity,
        "measure": check.measure,
        "params": dict(check.params),
        "relative_to": check.relative_to,
        "paper": check.paper,
        "paper_text": check.paper_text,
        "ours": shown,
        "ours_text": shown_text,
        "unit": check.unit,
        "tolerance": check.tolerance.describe(check.unit) if check.tolerance else "—",
        "tolerance_spec": ({check.tolerance.kind: list(check.tolerance.value)}
                           if check.tolerance else None),
        "expect": check.expect,
        "note": check.note,
        "status": status,
        "reason": reason,
    }


def run_validation(
    folder: Path, workers: Optional[int] = None
) -> Tuple[List[Row], Dict[str, Result]]:
    """Run every scenario in ``folder`` and evaluate the checks of its ``[validation]``."""
    files = sorted(p for p in folder.glob("*.toml") if p.is_file())
    scenarios = {p.stem: load_scenario(p) for p in files}
    specs = {name: checks_for(s, name) for name, s in scenarios.items()}
    results = dict(zip(scenarios, simulate_many(files, workers=workers, progress=False)))
    contexts = {name: Context(results[name], scenarios[name], name) for name in scenarios}
    rows: List[Row] = []
    for name, (source, checks) in specs.items():
        if not checks:
            placeholder = Check(name, "no_validation_table",
                                "no [validation] table: nothing checked (samples recorded)",
                                "max_abs_error", {})
            rows.append(row_of(placeholder, float(len(results[name].t)), "reported", "", "",
                               results[name]))
            continue
        for c in checks:
            other = contexts.get(c.relative_to) if c.relative_to is not None else None
            rows.append(evaluate(c, contexts[name], other, source))
    return rows, results


def summary(rows: Sequence[Row]) -> Dict[str, int]:
    """How many rows have each status (only ``pass`` rows pass)."""
    counts = {s: 0 for s in STATUSES}
    for r in rows:
        counts[r["status"]] += 1
    return counts


def summary_line(rows: Sequence[Row]) -> str:
    c = summary(rows)
    checked = c["pass"] + c["fail"] + c["contradicts"]
    return (f"{c['pass']} pass, {c['fail']} fail, {c['contradicts']} contradicts the paper, "
            f"{c['reported']} reported (no tolerance, not counted as passing) — "
            f"{len(rows)} rows, {checked} with a tolerance.")


def _paper_cell(r: Row) -> str:
    parts = []
    if r["paper"] is not None:
        parts.append(f"{_num(r['paper'])} {r['unit']}".strip() if r["unit"] != "×"
                     else f"{_num(r['paper'])}×")
    if r["paper_text"]:
        parts.append(r["paper_text"] if not parts else f"— {r['paper_text']}")
    return " ".join(parts) or "—"


def _status_cell(r: Row) -> str:
    if r["status"] == "pass":
        return "pass"
    if r["status"] == "reported":
        return "reported"
    if r["status"] == "contradicts":
        anchor = r["note"].split("#", 1)[1]
        return f"contradicts ([why](paper-notes.md#{anchor}))"
    return f"**FAIL** ({r['reason']})"


def write_report(
    rows: Sequence[Row],
    results: Dict[str, Result],
    report: Optional[Path],
    json_path: Optional[Path],
    plots: bool = True,
) -> None:
    """The Markdown table (with a plot per experiment next to it) and the JSON rows."""
    if json_path is not None:
        json_path.parent.mkdir(parents=True, exist_ok=True)
        json_path.write_text(json.dumps(list(rows), indent=2, ensure_ascii=False) + "\n",
                             encoding="utf-8")
    if report is None:
        return
    report.parent.mkdir(parents=True, exist_ok=True)
    plot_dir = report.parent / "validation"
    lines = [
        "# Validation: the paper experiments, theirs next to ours",
        "",
        "Generated by `python -m flexarm validate --report docs/validation.md --json "
        "validation.json` from the shipped `scenarios/`. Each experiment's checks are the "
        "`[validation]` table at the end of its scenario file: the measure (window, band), the "
        "paper's printed number (the *paper* column holds nothing else; a quotation where the "
        "paper gives no number) and the tolerance, which is tested exactly as written here. "
        "The rules for the tolerances, and the reason behind every `contradicts`, are in "
        "[`docs/paper-notes.md`](paper-notes.md#validation-rules).",
        "",
        "Status: **pass** / **FAIL** — a tolerance, met / missed; **reported** — a figure "
        "with no tolerance, never counted as passing; **contradicts** — the model misses the "
        "paper's value and the notes say why.",
        "",
        f"**{summary_line(rows)}**",
        "",
        "| experiment | source paper | quantity | paper | ours | tolerance | status |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        unit = r["unit"]
        ours = r["ours_text"] if unit == "" or r["ours_text"].startswith("diverged") else (
            f"{r['ours_text']}×" if unit == "×" else f"{r['ours_text']} {unit}")
        quantity = r["quantity"] + (f" (÷ {r['relative_to']})" if r["relative_to"] else "")
        cells = [r["experiment"], r["source_paper"], quantity, _paper_cell(r), ours,
                 r["tolerance"], _status_cell(r)]
        # |y − y_d| would end a Markdown cell.
        lines.append("| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |")
    lines += ["", summary_line(rows), ""]
    if plots:
        from .plotting import plot

        plot_dir.mkdir(parents=True, exist_ok=True)
        lines += ["## Plots", ""]
        for name, result in results.items():
            target = plot_dir / f"{name}.png"
            plot(result, target, title=name)
            lines += [f"### {name}", "", f"![{name}](validation/{name}.png)", ""]
    report.write_text("\n".join(lines), encoding="utf-8")
