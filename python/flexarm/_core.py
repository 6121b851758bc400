"""simulate, simulate_many, load_scenario, from_toml / from_json and the Result they return."""

from __future__ import annotations

import concurrent.futures as cf
import errno
import importlib.resources
import json
import math
import os
import re
import reprlib
import secrets
import stat
import sys
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import (Any, Dict, Iterable, List, Mapping, Optional, Sequence, Set, Union,
                    cast)

import numpy as np

from . import _native
from ._errors import ScenarioError
from .scenario_types import ScenarioDict

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - exercised on 3.9/3.10 only
    import tomli as tomllib

#: What :func:`simulate` accepts: a scenario dict, a path (``str`` or ``os.PathLike``) to a
#: .toml/.json file, or the name of a shipped scenario (``"deluca_siciliano_eq30"``). TOML or
#: JSON text goes through :func:`from_toml` / :func:`from_json`, which return the dict.
Scenario = Union[ScenarioDict, str, "os.PathLike[str]"]

# A shipped scenario's name: one bare word (letters, digits, ``_``, ``-``).
_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_-]*")

#: The extra that brings the optional dependencies (matplotlib for plots, tqdm for progress).
PLOT_EXTRA = "flexarm[plot]"


def _optional(module: str, feature: str) -> Any:
    """Import ``module`` (an optional dependency), else ImportError saying which extra to
    install."""
    import importlib

    package = module.split(".")[0]
    try:
        return importlib.import_module(module)
    except ImportError as e:
        raise ImportError(
            f"{feature} needs {package}, which flexarm does not install by default: "
            f"pip install '{PLOT_EXTRA}'", name=package) from e


def _finite_or_none(value: Any) -> Any:
    """``value`` with every non-finite float replaced by ``None`` (JSON ``null``)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_finite_or_none(v) for v in value]
    return value


def to_json(value: Any, indent: Optional[int] = None) -> str:
    """``json.dumps`` that writes strict JSON: a non-finite float (inf, NaN) becomes ``null``
    rather than ``Infinity`` / ``NaN``, which are not JSON."""
    return json.dumps(_finite_or_none(value), indent=indent, allow_nan=False)


_ARRAYS = ("t", "q", "qd", "u", "tip", "reference", "error", "energy")
#: Arrays only a run with an ``estimator`` has (None otherwise).
_ESTIMATE_ARRAYS = ("estimate_q", "estimate_qd", "estimate_error_q", "estimate_error_qd",
                    "estimate_torque_bias")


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
        """The metrics as a plain dict, JSON-ready: a non-finite value (a metric that
        overflowed, ``inf``) is ``None``, written ``null`` — ``Infinity`` is not JSON."""
        return cast(Dict[str, Optional[float]], _finite_or_none(asdict(self)))


class _Staged:
    """Output files written aside and moved into place together: all of them or none.

    :meth:`target` gives the file to write for an output: a new hidden file next to it
    (``.<name>.<random>.part``), renamed over the output when the ``with`` block ends without an
    exception and removed when it raises — so a failed write (a full disk, a later output that
    cannot be written) leaves nothing behind. An output that exists and is not a regular file (a
    device such as ``/dev/null`` or ``/dev/stdout``, a FIFO) is written directly; a directory
    raises ``IsADirectoryError``. Errors are ``OSError`` naming the output.
    """

    def __init__(self) -> None:
        self._pending: List["tuple[Path, Path]"] = []

    def __enter__(self) -> "_Staged":
        return self

    def __exit__(self, kind: Any, value: Any, traceback: Any) -> None:
        if kind is not None:
            self.discard()
            return
        try:
            while self._pending:
                part, final = self._pending[0]
                os.replace(part, final)
                self._pending.pop(0)
        finally:
            self.discard()

    def discard(self) -> None:
        for part, _ in self._pending:
            try:
                os.unlink(part)
            except OSError:
                pass
        self._pending.clear()

    @staticmethod
    def check(out: Path) -> Optional[os.stat_result]:
        """The output's stat (None when it does not exist yet); OSError naming ``out`` when it
        is a directory or cannot be written."""
        try:
            info = os.stat(out)
        except FileNotFoundError:
            if not os.path.isdir(os.path.dirname(os.path.abspath(out))):
                raise FileNotFoundError(errno.ENOENT, "No such directory to write into",
                                        str(out)) from None
            return None
        except (OSError, ValueError) as e:
            raise OSError(getattr(e, "errno", errno.EINVAL), getattr(e, "strerror", None)
                          or str(e), str(out)) from None
        if stat.S_ISDIR(info.st_mode):
            raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), str(out))
        if not os.access(out, os.W_OK):
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(out))
        return info

    def target(self, out: Path) -> Path:
        final = Path(os.path.realpath(out)) if os.path.islink(out) else out
        info = self.check(final)
        if info is not None and not stat.S_ISREG(info.st_mode):
            return final
        for _ in range(100):
            part = final.parent / f".{final.name[:64]}.{secrets.token_hex(4)}.part"
            try:
                fd = os.open(part, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
            except FileExistsError:
                continue
            except OSError as e:
                raise OSError(e.errno, e.strerror, str(out)) from None
            os.close(fd)
            break
        else:  # pragma: no cover - 100 collisions of 32 random bits
            raise FileExistsError(errno.EEXIST, "no free temporary name", str(out))
        self._pending.append((part, final))
        if info is not None:
            os.chmod(part, stat.S_IMODE(info.st_mode))
        return part


class Result:
    """One simulation: numpy arrays, one row per control sample, plus metrics.

    ``t`` and ``energy`` are 1-D; ``q``, ``qd``, ``u``, ``tip``, ``reference`` and ``error``
    are 2-D (samples × columns). ``diverged`` says the state stopped being finite before the
    end; the arrays then stop at ``diverged_at``, the time of the last finite sample.
    ``terms`` holds what each part of the law did, one 2-D array per name (samples ×
    actuators or axes): ``unsaturated`` (the command before the actuator limits) and the law's
    own terms (``proportional``, ``gravity``, ``fast``, …; flags as 0/1). With an
    ``estimator`` (the law on a state estimate from simulated sensors), ``estimate_q`` and
    ``estimate_qd`` are the estimate the law ran on at each sample and ``estimate_error_q``,
    ``estimate_error_qd`` the estimate minus the true state (samples × coordinates, the columns
    of ``q``); ``terms`` then also holds the ``readings`` and the observer's ``innovation``.
    With ``estimator.torque_bias``, ``estimate_torque_bias`` is the estimated torque bias per
    joint (samples × actuators, N m: the torque the joint receives beyond the command, e.g.
    its friction with sign). Without them they are ``None``. ``scenario`` is the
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
    estimate_q: Optional[np.ndarray]
    estimate_qd: Optional[np.ndarray]
    estimate_error_q: Optional[np.ndarray]
    estimate_error_qd: Optional[np.ndarray]
    estimate_torque_bias: Optional[np.ndarray]
    metrics: Metrics
    diverged: bool
    diverged_at: Optional[float]
    #: Why the run diverged (which check stopped it), or None.
    diverged_reason: Optional[str]
    name: str
    scenario: Optional[Dict[str, Any]]

    def __init__(self, raw: Mapping[str, Any], name: str = "",
                 scenario: Optional[Mapping[str, Any]] = None) -> None:
        for key in _ARRAYS:
            array = np.asarray(raw[key], dtype=np.float64)
            array.flags.writeable = False
            setattr(self, key, array)
        self.coordinate_names = list(raw["coordinate_names"])
        for key in _ESTIMATE_ARRAYS:
            value = raw.get(key)
            estimate = None if value is None else np.asarray(value, dtype=np.float64)
            if estimate is not None:
                estimate.flags.writeable = False
            setattr(self, key, estimate)
        self.terms = {}
        for key, value in dict(raw.get("terms", {})).items():
            array = np.asarray(value, dtype=np.float64)
            array.flags.writeable = False
            self.terms[str(key)] = array
        self.metrics = Metrics(**raw["metrics"])
        self.diverged = bool(raw["diverged"])
        self.diverged_at = raw["diverged_at"]
        self.diverged_reason = raw.get("diverged_reason")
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
        """Metrics, divergence and size, JSON-ready (non-finite numbers as ``None``, see
        :meth:`Metrics.to_dict`)."""
        return {
            "name": self.name,
            "samples": int(len(self.t)),
            "duration_s": float(self.t[-1]) if len(self.t) else 0.0,
            "coordinate_names": self.coordinate_names,
            "metrics": self.metrics.to_dict(),
            "diverged": self.diverged,
            "diverged_at": _finite_or_none(self.diverged_at),
            "diverged_reason": self.diverged_reason,
        }

    def save(self, path: Union[str, "os.PathLike[str]"]) -> Path:
        """Write the result to ``path``, by its suffix (any case): ``.npz`` (arrays, terms and
        the summary as JSON) or ``.csv`` (one row per sample); return ``Path(path)``, the file
        written. The file appears whole or not at all (written aside, then renamed)."""
        out = Path(path)
        fmt = out.suffix.lower()
        if fmt not in (".npz", ".csv"):
            raise ValueError(f"save: unknown format {out.suffix!r} of {str(out)!r} "
                             "(use .npz or .csv)")
        with _Staged() as staged:
            self._write(staged.target(out), fmt)
        return out

    def _write(self, file: Path, fmt: str) -> None:
        if fmt == ".npz":
            payload: Dict[str, Any] = dict(self.arrays())
            payload.update({f"terms/{k}": v for k, v in self.terms.items()})
            payload["coordinate_names"] = np.array(self.coordinate_names, dtype=str)
            payload["summary"] = np.array(to_json(self.summary()))
            # Through a file object: given a name, numpy appends ".npz" unless it ends so.
            with open(file, "wb") as f:
                np.savez(f, **payload)
        else:
            header, columns = self._csv_columns()
            table = np.column_stack(columns) if columns else np.empty((0, 0))
            with open(file, "w", encoding="utf-8", newline="") as f:
                np.savetxt(f, table, delimiter=",", header=",".join(header), comments="",
                           fmt="%.17g")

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


#: Deepest nesting of tables and arrays in a scenario (a real one is 5 levels deep; the Rust
#: parsers stop at about 80-128).
MAX_DEPTH = 64

#: Largest scenario file read (bytes): a scenario is a few kB, so this only stops a device or a
#: stray data file from being read whole.
MAX_FILE_BYTES = 64 * 1024 * 1024


def _error(text: str, path: str = "", message: Optional[str] = None) -> ScenarioError:
    """A ScenarioError; a field's error reads ``"<path>: <message>"``."""
    if message is None:
        return ScenarioError(text, path, text)
    return ScenarioError(text, path, message)


def _field_error(path: str, message: str) -> ScenarioError:
    return ScenarioError(f"{path or '<root>'}: {message}", path, message)


def _show(text: str) -> str:
    """``text`` for a message: as is when short and printable, else quoted and cut."""
    if len(text) <= 200 and text.isprintable():
        return text
    return _quote(text)


def _quote(text: str) -> str:
    """``repr(text)``, cut after 60 characters when longer than 200."""
    if len(text) <= 200:
        return repr(text)
    return f"{text[:60]!r}… ({len(text)} characters)"


def _check_text(text: str, path: str) -> str:
    """``text`` if it can be encoded as UTF-8 (no lone surrogate), else ScenarioError."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as e:
        raise _field_error(path, f"not valid Unicode text: lone surrogate "
                                 f"U+{ord(text[e.start]):04X} at index {e.start}") from None
    return text


def _plain(value: Any, path: str, depth: int = 0, inside: Optional[Set[int]] = None) -> Any:
    """A JSON-ready copy of ``value`` (numpy arrays and scalars as lists and floats). A value
    that is not one (non-finite float — json.dumps would write NaN, which is not JSON —, a key
    that is not a string, a lone surrogate, nesting deeper than :data:`MAX_DEPTH`, a dict or
    list that contains itself, another type) raises ScenarioError naming its path."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    elif isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, bool) or value is None:
        return value
    if isinstance(value, str):
        return _check_text(value, path)
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        if not math.isfinite(value):
            raise _field_error(path, f"must be finite, got {value!r}")
        return float(value)
    if not isinstance(value, (Mapping, list, tuple)):
        raise _field_error(path, f"not a scenario value: {type(value).__name__} "
                                 f"{reprlib.repr(value)}")
    if depth >= MAX_DEPTH:
        raise _field_error(path, f"nested deeper than {MAX_DEPTH} tables and arrays")
    inside = set() if inside is None else inside
    if id(value) in inside:
        raise _field_error(path, "contains itself (a dict or list that is its own element)")
    inside.add(id(value))
    try:
        if isinstance(value, Mapping):
            out = {}
            for key, item in value.items():
                if not isinstance(key, str):
                    raise _field_error(path, f"keys must be strings, got {reprlib.repr(key)}")
                _check_text(key, path)
                out[key] = _plain(item, f"{path}.{key}" if path else key, depth + 1, inside)
            return out
        return [_plain(item, f"{path}[{i}]", depth + 1, inside) for i, item in enumerate(value)]
    finally:
        inside.discard(id(value))


def _parsed(data: Any, what: str) -> "ScenarioDict":
    if not isinstance(data, dict):
        message = f"a scenario must be a table/object, got {type(data).__name__}"
        raise _error(f"{what}: {message}" if what else message)
    return cast("ScenarioDict", _plain(data, ""))


def _text_arg(text: Any, function: str) -> str:
    if not isinstance(text, str):
        message = f"{function} takes the text as a str, got {type(text).__name__}"
        raise _error(message)
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as e:
        line = text.count("\n", 0, e.start) + 1
        raise _error(f"not valid Unicode text: lone surrogate U+{ord(text[e.start]):04X} "
                     f"on line {line}") from None
    return text


def from_toml(text: str) -> "ScenarioDict":
    """The scenario written as TOML ``text``, as a dict to pass to :func:`simulate` (or to
    edit first). Raises :class:`ScenarioError`: for text that is not TOML (with its line), and
    for a NaN or infinite value (naming its field, ``controller.kp[0]``); the other fields are
    checked when the scenario runs."""
    text = _text_arg(text, "from_toml")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise _error(f"invalid TOML: {e}") from None
    except RecursionError:
        raise _error("invalid TOML: nested too deeply") from None
    return _parsed(data, "")


def from_json(text: str) -> "ScenarioDict":
    """The scenario written as JSON ``text`` (an object), as a dict to pass to
    :func:`simulate`. Raises :class:`ScenarioError`: for text that is not JSON (with its line
    and column), and for ``NaN`` / ``Infinity`` (not JSON, but written by ``json.dumps``),
    naming the field."""
    text = _text_arg(text, "from_json")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise _error(f"invalid JSON: {e}") from None
    except RecursionError:
        raise _error("invalid JSON: nested too deeply") from None
    return _parsed(data, "")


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
        f"unknown scenario name {_quote(name)}: not one of the {len(known)} shipped "
        f"scenarios ({', '.join(known) or 'none found in ' + str(shipped_scenarios_dir())}; "
        "`python -m flexarm list` describes them), nor a file"
    )
    raise _error(message)


def _exists(path: str) -> bool:
    try:
        os.stat(path)
    except (OSError, ValueError):
        return False
    return True


def _locate(scenario: Any) -> "tuple[Path, str]":
    """(file, how to name it in a message) of a path or a shipped scenario's name.

    A ``PathLike`` is a path. A ``str`` is a path too, except a bare word (letters, digits,
    ``_``, ``-``) naming nothing in the working directory, which is a shipped scenario's name.
    """
    if isinstance(scenario, os.PathLike):
        raw = os.fspath(scenario)
        shown = os.fsdecode(raw)
        return Path(shown), shown
    if isinstance(scenario, str):
        if _NAME.fullmatch(scenario) and not _exists(scenario):
            return _shipped_file(scenario), scenario
        return Path(scenario), scenario
    message = (
        "a scenario is a dict, a path (str or os.PathLike) to a .toml or .json file or a "
        f"shipped scenario's name, got {type(scenario).__name__}; TOML or JSON text goes "
        "through flexarm.from_toml(text) or flexarm.from_json(text)"
    )
    raise _error(message)


def _read_file(path: Path, shown: str) -> str:
    """The text of a scenario file; a ScenarioError naming the file when it cannot be read
    (missing, a directory, unreadable, too large, not UTF-8 text)."""
    where = _show(shown)
    hint = ""
    if "\n" in shown or "=" in shown or shown.lstrip().startswith(("{", "[")):
        hint = ("; a str is a path or a shipped scenario's name: TOML or JSON text goes "
                "through flexarm.from_toml(text) or flexarm.from_json(text)")
    try:
        info = os.stat(path)
    except FileNotFoundError:
        raise _error(f"{where}: no such file{hint}") from None
    except ValueError:  # a NUL character
        raise _error(f"{where}: not a valid path (it contains a NUL character){hint}") \
            from None
    except OSError as e:
        raise _error(f"{where}: cannot read: {e.strerror or e}{hint}") from None
    if stat.S_ISDIR(info.st_mode):
        raise _error(f"{where}: is a directory, not a scenario file")
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as e:
        raise _error(f"{where}: cannot read: {e.strerror or e}") from None
    if len(data) > MAX_FILE_BYTES:
        raise _error(f"{where}: larger than {MAX_FILE_BYTES} bytes, not a scenario file")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise _error(f"{where}: not a text file (not UTF-8 at byte {e.start})") from None


def _is_json(path: Path) -> bool:
    return path.suffix.lower() == ".json"


def _read_source(scenario: Any) -> "tuple[str, str, str]":
    """(format, text, name) of a scenario given as dict, path or shipped name."""
    if isinstance(scenario, Mapping):
        payload = _plain(scenario, "")
        name = payload.get("name")
        return "json", json.dumps(payload, allow_nan=False), name if isinstance(name, str) else ""
    path, shown = _locate(scenario)
    text = _read_file(path, shown)
    if _is_json(path):
        # Parsed here rather than by Rust, so that a NaN (which json.dumps writes) is named.
        payload = from_json(text)
        return "json", json.dumps(payload, allow_nan=False), path.stem
    return "toml", text, path.stem


def simulate(scenario: Scenario) -> Result:
    """Run one scenario and return its :class:`Result`.

    ``scenario`` is one of

    - a dict (as in the TOML files; :class:`ScenarioDict` types it),
    - a path (``str`` or ``os.PathLike``) to a ``.json`` file (JSON) or any other file (TOML),
    - the name of a shipped scenario (a bare word such as ``"deluca_siciliano_eq30"``, see
      :func:`shipped_scenarios`), when nothing of that name is in the working directory.

    A string is never read as TOML or JSON text: pass ``flexarm.from_toml(text)`` or
    ``flexarm.from_json(text)``. The run itself happens in Rust with the GIL released. Raises
    :class:`ScenarioError` (a ``ValueError``) for a scenario that cannot be read or run as
    written — naming the field, or the file that cannot be read, or listing the shipped names
    for an unknown one — and :class:`SimulationError` for a failed run; divergence is not an
    error (``result.diverged``).
    """
    fmt, text, name = _read_source(scenario)
    raw = _native.simulate_json(text) if fmt == "json" else _native.simulate_toml(text)
    return Result(raw, name=name,
                  scenario=json.loads(text) if fmt == "json" else tomllib.loads(text))


def load_scenario(path: Union[str, "os.PathLike[str]"]) -> "ScenarioDict":
    """Read a ``.toml`` or ``.json`` scenario file, or a shipped scenario given by name
    (``"deluca_siciliano_eq30"``), into a dict (to edit and pass to :func:`simulate`); the
    same rules as :func:`simulate` pick the file and its format."""
    file, shown = _locate(path)
    text = _read_file(file, shown)
    try:
        return from_json(text) if _is_json(file) else from_toml(text)
    except ScenarioError as e:
        if e.path:
            raise
        raise _error(f"{_show(shown)}: {e}") from None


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
    takes more than a couple of seconds (``progress=False`` never, ``True`` always); the bar
    comes with the plot extra (``pip install 'flexarm[plot]'``, tqdm): without it there is none,
    and ``progress=True`` raises ImportError saying so. ``scenarios`` take every form
    :func:`simulate` takes. The first failing scenario's exception is raised after the others
    finish.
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
    if progress is None:
        try:
            from tqdm import tqdm  # type: ignore[import-untyped, unused-ignore]
        except ImportError:  # the plot extra is not installed: no bar unless asked for
            for f in done:
                yield index[f], f
            return
    else:
        tqdm = _optional("tqdm", "simulate_many(progress=True)").tqdm

    delay = 0.0 if progress else PROGRESS_AFTER_S
    with tqdm(total=total, delay=delay, unit="run", desc="flexarm",
              disable=None if progress is None else False) as bar:
        for f in done:
            bar.update(1)
            yield index[f], f
