"""simulate, simulate_many, load_scenario and the Result they return."""

from __future__ import annotations

import concurrent.futures as cf
import importlib.resources
import json
import math
import os
import re
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _native
from ._errors import ScenarioError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on 3.9/3.10 only
    import tomli as tomllib

#: What :func:`simulate` accepts: a dict, a path to a .toml/.json file, the name of a shipped
#: scenario (``"deluca_siciliano_eq30"``), or TOML/JSON text.
Scenario = Union[Mapping[str, Any], str, "os.PathLike[str]"]

# A shipped scenario's name: one bare word (letters, digits, ``_``, ``-``). Such a string is
# never a scenario as TOML (a key needs ``= value``) or JSON (a scenario is an object), so
# reading it as a name takes nothing away from the text forms.
_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_-]*")

_ARRAYS = ("t", "q", "qd", "u", "tip", "reference", "error", "energy")


@dataclass(frozen=True)
class Metrics:
    """Summary figures of a run (see ``src/result.rs``)."""

    max_error: float
    rms_error: float
    error_2norm: float
    settling_time: Optional[float]
    peak_torque: float
    final_energy: float

    def to_dict(self) -> Dict[str, Optional[float]]:
        """The metrics as a plain dict (JSON-ready)."""
        return asdict(self)


class Result:
    """One simulation: numpy arrays, one row per control sample, plus metrics.

    ``t`` and ``energy`` are 1-D; ``q``, ``qd``, ``u``, ``tip``, ``reference`` and ``error``
    are 2-D (samples × columns). ``diverged`` says the state stopped being finite before the
    end; the arrays then stop at ``diverged_at``, the time of the last finite sample.
    ``terms`` holds what each part of the law did, one 2-D array per name (samples ×
    actuators or axes): ``unsaturated`` (the command before the actuator limits) and the law's
    own terms (``proportional``, ``gravity``, ``fast``, …; flags as 0/1). ``scenario`` is the
    scenario run, as a dict (set by :func:`simulate`, else ``None``): what :func:`flexarm.shapes`
    and :func:`flexarm.animate` rebuild the plant from.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    u: np.ndarray
    tip: np.ndarray
    reference: np.ndarray
    error: np.ndarray
    energy: np.ndarray
    coordinate_names: List[str]
    terms: Dict[str, np.ndarray]
    metrics: Metrics
    diverged: bool
    diverged_at: Optional[float]
    name: str
    scenario: Optional[Dict[str, Any]]

    def __init__(self, raw: Mapping[str, Any], name: str = "",
                 scenario: Optional[Mapping[str, Any]] = None) -> None:
        for key in _ARRAYS:
            array = np.asarray(raw[key], dtype=np.float64)
            array.flags.writeable = False
            setattr(self, key, array)
        self.coordinate_names = list(raw["coordinate_names"])
        self.terms = {}
        for key, value in dict(raw.get("terms", {})).items():
            array = np.asarray(value, dtype=np.float64)
            array.flags.writeable = False
            self.terms[str(key)] = array
        self.metrics = Metrics(**raw["metrics"])
        self.diverged = bool(raw["diverged"])
        self.diverged_at = raw["diverged_at"]
        self.name = name
        self.scenario = None if scenario is None else dict(scenario)

    def __repr__(self) -> str:
        if not self.diverged:
            state = "finished"
        elif self.diverged_at is None:
            state = "diverged before the first sample"
        else:
            state = f"diverged at {self.diverged_at} s"
        label = f" {self.name!r}" if self.name else ""
        return (
            f"<flexarm.Result{label}: {len(self.t)} samples, "
            f"q {self.q.shape[1]} columns, {state}>"
        )

    def arrays(self) -> Dict[str, np.ndarray]:
        """The arrays by name."""
        return {key: getattr(self, key) for key in _ARRAYS}

    def summary(self) -> Dict[str, Any]:
        """Metrics, divergence and size, JSON-ready."""
        return {
            "name": self.name,
            "samples": int(len(self.t)),
            "duration_s": float(self.t[-1]) if len(self.t) else 0.0,
            "coordinate_names": self.coordinate_names,
            "metrics": self.metrics.to_dict(),
            "diverged": self.diverged,
            "diverged_at": self.diverged_at,
        }

    def save(self, path: Union[str, "os.PathLike[str]"]) -> Path:
        """Write the result to ``.npz`` (arrays + metrics) or ``.csv`` (one row per sample)."""
        out = Path(path)
        suffix = out.suffix.lower()
        if suffix == ".npz":
            payload: Dict[str, Any] = dict(self.arrays())
            payload.update({f"terms/{k}": v for k, v in self.terms.items()})
            payload["coordinate_names"] = np.array(self.coordinate_names, dtype=str)
            payload["summary"] = np.array(json.dumps(self.summary()))
            np.savez(out, **payload)
        elif suffix == ".csv":
            header, columns = self._csv_columns()
            table = np.column_stack(columns) if columns else np.empty((0, 0))
            np.savetxt(out, table, delimiter=",", header=",".join(header), comments="",
                       fmt="%.17g")
        else:
            raise ValueError(f"save: unknown format {suffix!r} (use .npz or .csv)")
        return out

    def _csv_columns(self) -> "tuple[list[str], list[np.ndarray]]":
        names = self.coordinate_names or [f"q{i}" for i in range(self.q.shape[1])]
        header = ["t"]
        columns = [self.t]
        groups = [
            ("", self.q, names),
            ("d_", self.qd, names),
            ("u", self.u, None),
            ("tip", self.tip, None),
            ("reference", self.reference, None),
            ("error", self.error, None),
        ]
        for prefix, array, labels in groups:
            for j in range(array.shape[1]):
                header.append(f"{prefix}{labels[j]}" if labels else f"{prefix}{j}")
                columns.append(array[:, j])
        header.append("energy")
        columns.append(self.energy)
        return header, columns


def _check_finite(value: Any, path: str) -> Any:
    """A JSON-ready copy of ``value``; non-finite floats and non-JSON values raise
    ScenarioError naming their path (json.dumps would emit NaN, which is not JSON)."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    elif isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, int):
        return value
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ScenarioError(f"{path or '<root>'}: must be finite, got {value!r}",
                                path, f"must be finite, got {value!r}")
        return value
    if isinstance(value, Mapping):
        out = {}
        for key, item in value.items():
            if not isinstance(key, str):
                message = f"keys must be strings, got {key!r}"
                raise ScenarioError(f"{path or '<root>'}: {message}", path, message)
            out[key] = _check_finite(item, f"{path}.{key}" if path else key)
        return out
    if isinstance(value, (list, tuple)):
        return [_check_finite(item, f"{path}[{i}]") for i, item in enumerate(value)]
    message = f"not a scenario value: {type(value).__name__} {value!r}"
    raise ScenarioError(f"{path or '<root>'}: {message}", path, message)


def shipped_scenarios_dir() -> Path:
    """The folder of the scenario files shipped inside the package (``flexarm/scenarios``,
    one per paper experiment); the checkout's top-level ``scenarios/`` links to it."""
    # The package holds a compiled extension, so it is always installed as files on disk (an
    # extension cannot be imported from a zip): the resource is a real directory.
    return Path(str(importlib.resources.files("flexarm") / "scenarios"))


def shipped_scenarios() -> Dict[str, Path]:
    """The scenarios shipped with flexarm, name (the file stem) → file, sorted by name; each
    name is accepted by :func:`simulate` and :func:`load_scenario`."""
    return {p.stem: p for p in sorted(shipped_scenarios_dir().glob("*.toml")) if p.is_file()}


def _shipped_file(name: str) -> Path:
    """The file of the shipped scenario ``name``, else a ScenarioError listing the names."""
    known = shipped_scenarios()
    if name in known:
        return known[name]
    message = (
        f"unknown scenario name {name!r}: not one of the {len(known)} shipped scenarios "
        f"({', '.join(known) or 'none found in ' + str(shipped_scenarios_dir())}; "
        "`python -m flexarm list` describes them); a file path must end in .toml or .json"
    )
    raise ScenarioError(message, "", message)


def _named_file(text: str) -> Optional[Path]:
    """The file a bare word stands for: an existing file of that name (a suffix-less path,
    which load_scenario has always read), else the shipped scenario of that name; None when
    ``text`` is not a bare word."""
    if _NAME.fullmatch(text) is None:
        return None
    return Path(text) if Path(text).is_file() else _shipped_file(text)


def _looks_like_path(text: str) -> bool:
    return "\n" not in text and text.strip().lower().endswith((".toml", ".json"))


def _read_source(scenario: Scenario) -> "tuple[str, str, str]":
    """(format, text, name) of a scenario given as dict, path or text."""
    if isinstance(scenario, Mapping):
        payload = _check_finite(scenario, "")
        return "json", json.dumps(payload, allow_nan=False), str(scenario.get("name", ""))
    if isinstance(scenario, os.PathLike) or (
        isinstance(scenario, str) and _looks_like_path(scenario)
    ):
        path = Path(os.fspath(scenario))
        text = path.read_text(encoding="utf-8")
        fmt = "json" if path.suffix.lower() == ".json" else "toml"
        return fmt, text, path.stem
    named = _named_file(scenario) if isinstance(scenario, str) else None
    if named is not None:
        return "toml", named.read_text(encoding="utf-8"), named.stem
    if isinstance(scenario, str):
        fmt = "json" if scenario.lstrip().startswith("{") else "toml"
        return fmt, scenario, ""
    message = (
        "a scenario is a dict, a path to a .toml/.json file, a shipped scenario's name or "
        f"TOML/JSON text, got {type(scenario).__name__}"
    )
    raise ScenarioError(message, "", message)


def simulate(scenario: Scenario) -> Result:
    """Run one scenario and return its :class:`Result`.

    ``scenario`` is a dict (as in the TOML files), a path (``str`` or ``Path``) to a
    ``.toml`` or ``.json`` file, the name of a shipped scenario (a bare word such as
    ``"deluca_siciliano_eq30"``, see :func:`shipped_scenarios`; an unknown name raises
    :class:`ScenarioError` listing the known ones), or TOML / JSON text. The run itself
    happens in Rust with the GIL released. Raises :class:`ScenarioError` (a ``ValueError`` naming the field) for an
    invalid scenario and :class:`SimulationError` for a failed run; divergence is not an
    error (``result.diverged``).
    """
    fmt, text, name = _read_source(scenario)
    raw = _native.simulate_json(text) if fmt == "json" else _native.simulate_toml(text)
    return Result(raw, name=name,
                  scenario=json.loads(text) if fmt == "json" else tomllib.loads(text))


def load_scenario(path: Union[str, "os.PathLike[str]"]) -> Dict[str, Any]:
    """Read a ``.toml`` or ``.json`` scenario file, or a shipped scenario given by name
    (``"deluca_siciliano_eq30"``), into a dict (to edit and pass to :func:`simulate`)."""
    named = _named_file(path) if isinstance(path, str) else None
    p = named if named is not None else Path(path)
    text = p.read_text(encoding="utf-8")
    try:
        if p.suffix.lower() == ".json":
            data = json.loads(text)
        else:
            data = tomllib.loads(text)
    except (ValueError, tomllib.TOMLDecodeError) as e:
        raise ScenarioError(f"{p}: cannot parse: {e}", "", f"cannot parse: {e}") from e
    if not isinstance(data, dict):
        raise ScenarioError(f"{p}: top level must be a table", "", "top level must be a table")
    return data


#: Sweeps expected to run longer than this (seconds) show a progress bar.
PROGRESS_AFTER_S = 2.0


def simulate_many(
    scenarios: Iterable[Scenario],
    workers: Optional[int] = None,
    executor: Optional[cf.Executor] = None,
    progress: Optional[bool] = None,
) -> List[Result]:
    """Run many scenarios in parallel; results in input order.

    By default a thread pool of ``workers`` threads (all cores when ``None``) runs them — the
    GIL is released during each run, so threads scale. Pass any
    :class:`concurrent.futures.Executor` as ``executor`` to run elsewhere: a process pool, or a
    Dask cluster with ``client.get_executor()``. A progress bar (tqdm) appears when the sweep
    takes more than a couple of seconds (``progress=False`` never, ``True`` always). The first
    failing scenario's exception is raised after the others finish.
    """
    items: Sequence[Scenario] = list(scenarios)
    if workers is not None and workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    own = executor is None
    pool: cf.Executor = (
        executor
        if executor is not None
        else cf.ThreadPoolExecutor(max_workers=workers or os.cpu_count() or 1)
    )
    try:
        futures = {pool.submit(simulate, s): i for i, s in enumerate(items)}
        results: List[Optional[Result]] = [None] * len(items)
        errors: Dict[int, BaseException] = {}
        for i, outcome in _progress(cf.as_completed(futures), futures, len(items), progress):
            error = outcome.exception()
            if error is not None:
                errors[i] = error
            else:
                results[i] = outcome.result()
    finally:
        if own:
            pool.shutdown(wait=True)
    if errors:
        raise errors[min(errors)]
    return [r for r in results if r is not None]


def _progress(
    done: Iterable["cf.Future[Result]"],
    index: Mapping["cf.Future[Result]", int],
    total: int,
    progress: Optional[bool],
) -> Iterable["tuple[int, cf.Future[Result]]"]:
    if progress is False or total == 0:
        for f in done:
            yield index[f], f
        return
    from tqdm import tqdm  # type: ignore[import-untyped, unused-ignore]

    delay = 0.0 if progress else PROGRESS_AFTER_S
    with tqdm(total=total, delay=delay, unit="run", desc="flexarm",
              disable=None if progress is None else False) as bar:
        for f in done:
            bar.update(1)
            yield index[f], f
