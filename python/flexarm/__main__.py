"""``python -m flexarm``: run a scenario, list the shipped ones, validate against the papers, or
analyse an arm's linear model (``linearize``: matrices and poles; ``bode``: a frequency response).

A failure prints one ``error:`` line naming the input (the scenario, the folder, the output
file) to stderr and exits with status 2; the outputs of a run are written aside and renamed into
place together, so a failure leaves none of them behind. JSON outputs are strict JSON: a
non-finite number (a metric that overflowed) is written ``null``, never ``Infinity`` or ``NaN``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from ._core import (
    Result,
    _finite_or_none,
    _show,
    _Staged,
    load_scenario,
    shipped_scenarios_dir,
    simulate,
    to_json,
)
from ._errors import FlexarmError


class CliError(Exception):
    """A failure of the command line, printed as one ``error:`` line (exit status 2)."""


def find_scenarios_dir(given: Optional[str] = None) -> Path:
    """The ``scenarios/`` folder: ``given``, else ``$FLEXARM_SCENARIOS``, else the first
    ``scenarios/`` found from the current directory upwards (a checkout), else the scenarios
    shipped inside the installed package."""
    if given:
        return Path(given)
    env = os.environ.get("FLEXARM_SCENARIOS")
    if env:
        return Path(env)
    here = Path.cwd().resolve()
    for folder in (here, *here.parents):
        candidate = folder / "scenarios"
        if candidate.is_dir():
            return candidate
    shipped = shipped_scenarios_dir()
    if shipped.is_dir():
        return shipped
    raise FileNotFoundError(
        f"no scenarios/ folder here or above and none shipped at {shipped}; "
        "pass --dir or set FLEXARM_SCENARIOS"
    )


def scenario_files(folder: Path) -> List[Path]:
    """Every ``.toml`` scenario in ``folder``, sorted by name."""
    return sorted(p for p in folder.glob("*.toml") if p.is_file())


def _scenario_folder(given: Optional[str]) -> Tuple[Path, List[Path]]:
    """The scenario folder of ``list`` / ``validate`` and its files; CliError when it does
    not exist, is not a folder or holds no scenario."""
    try:
        folder = find_scenarios_dir(given)
    except FileNotFoundError as e:
        raise CliError(str(e)) from None
    origin = ("--dir " if given else
              "$FLEXARM_SCENARIOS=" if os.environ.get("FLEXARM_SCENARIOS") else "")
    where = f"{origin}{_show(str(folder))}"
    try:
        is_dir, exists = folder.is_dir(), folder.exists()
    except (OSError, ValueError) as e:
        raise CliError(f"{where}: cannot read: {e}") from None
    if not exists:
        raise CliError(f"{where}: no such folder")
    if not is_dir:
        raise CliError(f"{where}: not a folder")
    try:
        files = scenario_files(folder)
    except OSError as e:
        raise CliError(f"{where}: cannot read: {e.strerror or e}") from None
    if not files:
        raise CliError(f"{where}: no scenario files (*.toml) in this folder")
    return folder, files


def describe(path: Path) -> str:
    """A scenario's ``description`` field, else the first line of its header comment."""
    try:
        data = dict(load_scenario(path))
    except FlexarmError:
        data = {}
    if isinstance(data.get("description"), str):
        return str(data["description"])
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return "(unreadable)"
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("#") and stripped.lstrip("#").strip():
            return stripped.lstrip("#").strip()
        if stripped and not stripped.startswith("#"):
            break
    return ""


# ------------------------------------------------------------------------------ outputs


def _check_output(option: str, path: str) -> Path:
    """``path`` as an output of ``option``, checked before any work: CliError when it is a
    folder, its folder does not exist or it cannot be written."""
    out = Path(path)
    try:
        _Staged.check(out)
    except OSError as e:
        raise CliError(f"{option} {_show(path)}: cannot write: {e.strerror or e}") from None
    return out


def _distinct(outputs: Sequence[Tuple[str, Optional[str]]]) -> None:
    """CliError when two options name the same file (a device such as /dev/null may repeat)."""
    seen: Dict[str, str] = {}
    for option, path in outputs:
        if path is None:
            continue
        key = os.path.realpath(path)
        special = os.path.exists(key) and not os.path.isfile(key) and not os.path.isdir(key)
        if key in seen and not special:
            raise CliError(f"{option} {_show(path)}: the same file as {seen[key]}")
        seen[key] = option


def _write(staged: _Staged, option: str, out: Path, writer: Callable[[Path], None]) -> None:
    try:
        writer(staged.target(out))
    except OSError as e:
        raise CliError(f"{option} {_show(str(out))}: cannot write: {e.strerror or e}") from None


def _write_text(text: str) -> Callable[[Path], None]:
    def write(file: Path) -> None:
        with open(file, "w", encoding="utf-8") as f:
            f.write(text)
    return write


def _flush_stdout() -> None:
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as e:
        raise CliError(f"standard output: cannot write: {e.strerror or e}") from None


# ------------------------------------------------------------------------------ commands


def _simulate(scenario: str) -> Result:
    try:
        return simulate(scenario)
    except FlexarmError as e:
        text, shown = str(e), _show(scenario)
        if text.startswith(shown) or text.startswith("unknown scenario name"):
            raise CliError(text) from None
        raise CliError(f"{shown}: {text}") from None


def _cmd_run(args: argparse.Namespace) -> int:
    # Every output is checked before the run and written aside, then renamed into place with
    # the others: a failure (a bad suffix, a folder, a full disk) leaves no output behind.
    _distinct([("--json", args.json), ("--out", args.out), ("--plot", args.plot),
               ("--animate", args.animate)])
    json_out = _check_output("--json", args.json) if args.json else None
    out = _check_output("--out", args.out) if args.out else None
    out_format = out.suffix.lower() if out else ""
    if out is not None and out_format not in (".npz", ".csv"):
        raise CliError(f"--out {_show(args.out)}: unknown format {out.suffix!r} "
                       "(use .npz or .csv)")
    plot_out = _check_output("--plot", args.plot) if args.plot else None
    plot_format = ""
    if plot_out is not None:
        try:
            from .plotting import figure_format

            plot_format = figure_format(plot_out)
        except ImportError as e:
            raise CliError(f"--plot {_show(args.plot)}: {e}") from None
        except ValueError as e:
            raise CliError(f"--plot {e}") from None
    movie_out = _check_output("--animate", args.animate) if args.animate else None
    movie_format = movie_out.suffix.lower().lstrip(".") if movie_out else ""
    if movie_out is not None and movie_format not in ("gif", "mp4"):
        raise CliError(f"--animate {_show(args.animate)}: unknown format "
                       f"{movie_out.suffix!r} (use .gif or .mp4)")

    result = _simulate(args.scenario)
    summary = to_json(result.summary(), indent=2)
    with _Staged() as staged:
        if json_out is not None:
            _write(staged, "--json", json_out, _write_text(summary + "\n"))
        if out is not None:
            _write(staged, "--out", out, lambda f: result._write(f, out_format))
        if plot_out is not None:
            from .plotting import DPI, plot

            figure = plot(result)
            _write(staged, "--plot", plot_out,
                   lambda f: figure.savefig(f, format=plot_format, dpi=DPI))
        if movie_out is not None:
            _write(staged, "--animate", movie_out, lambda f: _animate(result, f, movie_format,
                                                                      args))
        print(summary)
        _flush_stdout()
    if plot_out is not None:
        print(f"plot written to {plot_out}", file=sys.stderr)
    if movie_out is not None:
        print(f"animation written to {movie_out}", file=sys.stderr)
    return 0


def _animate(result: Result, file: Path, movie_format: str, args: argparse.Namespace) -> None:
    from .animation import animate

    try:
        animate(result, file, fps=args.fps, speed=args.speed, magnify=args.magnify,
                format=movie_format)
    except (ImportError, RuntimeError, ValueError) as e:
        raise CliError(f"--animate {_show(args.animate)}: {e}") from None


def _cmd_list(args: argparse.Namespace) -> int:
    _, files = _scenario_folder(args.dir)
    width = max((len(p.stem) for p in files), default=0)
    for p in files:
        print(f"{p.stem:<{width}}  {describe(p)}")
    return 0


def _made_dirs(folder: Path) -> List[Path]:
    """Create ``folder`` and its missing parents; the ones created, outermost first."""
    missing: List[Path] = []
    for f in (folder, *folder.parents):
        if f.exists():
            break
        missing.append(f)
    created: List[Path] = []
    for f in reversed(missing):
        f.mkdir()
        created.append(f)
    return created


def _remove_empty(folders: List[Path]) -> None:
    for f in reversed(folders):
        try:
            f.rmdir()
        except OSError:
            pass


def _cmd_validate(args: argparse.Namespace) -> int:
    from .validation import ValidationSpecError, run_validation, summary_line, write_report

    folder, _ = _scenario_folder(args.dir)
    _distinct([("--report", args.report), ("--json", args.json)])
    outputs = [(o, p) for o, p in (("--report", args.report), ("--json", args.json)) if p]
    for option, path in outputs:
        # The folder of an output may not exist yet: it is created.
        out = Path(path)
        if out.is_dir():
            raise CliError(f"{option} {_show(path)}: cannot write: is a folder")
        if out.exists():
            _check_output(option, path)
    if args.report and not args.no_plots:
        try:
            from .plotting import file_types

            file_types()
        except ImportError as e:
            raise CliError(f"--report {_show(args.report)}: the plots: {e} "
                           "(or pass --no-plots)") from None
    try:
        rows, results = run_validation(folder, workers=args.workers)
    except ValidationSpecError as e:
        raise CliError(str(e)) from None

    created: List[Path] = []
    try:
        with _Staged() as staged:
            if args.json:
                out = Path(args.json)
                created += _made_dirs(out.parent)
                text = json.dumps(_finite_or_none(list(rows)), indent=2, ensure_ascii=False,
                                  allow_nan=False) + "\n"
                _write(staged, "--json", out, _write_text(text))
            if args.report:
                report = Path(args.report)
                created += _made_dirs(report.parent)
                _stage_report(staged, report, lambda r: write_report(
                    rows, results, r, None, plots=not args.no_plots), created)
    except BaseException:
        _remove_empty(created)
        raise
    for r in rows:
        mark = r["status"].upper()
        print(f"{mark:<11} {r['experiment']:<34} {r['check']:<28} ours={r['ours']}"
              + (f"  ({r['reason']})" if r["status"] == "fail" else ""))
    print(summary_line(rows))
    # Only a failed row fails the run: `reported` checks nothing and `contradicts` is a
    # documented disagreement with the paper (docs/paper-notes.md).
    return 1 if any(r["status"] == "fail" for r in rows) else 0


def _stage_report(staged: _Staged, report: Path, write: Callable[[Path], None],
                  created: List[Path]) -> None:
    """Write the report (and its ``validation/`` plots) into a scratch folder next to it, then
    stage every file it wrote for its place beside ``report``."""
    try:
        scratch = tempfile.mkdtemp(prefix=".flexarm-validate-", dir=report.parent)
    except OSError as e:
        raise CliError(f"--report {_show(str(report))}: cannot write: {e.strerror or e}") \
            from None
    try:
        try:
            write(Path(scratch) / report.name)
        except OSError as e:
            raise CliError(f"--report {_show(str(report))}: cannot write: {e.strerror or e}") \
                from None
        for root, _, names in os.walk(scratch):
            relative = Path(root).relative_to(scratch)
            if names and relative != Path("."):
                try:
                    created += _made_dirs(report.parent / relative)
                except OSError as e:
                    raise CliError(f"--report {_show(str(report))}: cannot write "
                                   f"{report.parent / relative}: {e.strerror or e}") from None
            for name in names:
                made = Path(root) / name
                final = report if relative == Path(".") and name == report.name else (
                    report.parent / relative / name)
                _write(staged, "--report", final, _copy_from(made))
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def _copy_from(source: Path) -> Callable[[Path], None]:
    def copy(file: Path) -> None:
        shutil.copyfile(source, file)
    return copy


# ------------------------------------------------------------------------------ linear analysis


def _parse_at(text: str) -> Any:
    """``--at``: ``initial``, ``final``, or JSON — ``{"q": [...]}`` or a bare list of the
    pose's angles (rad)."""
    if text in ("initial", "final"):
        return text
    try:
        value = json.loads(text)
    except ValueError:
        raise CliError(f"--at {_show(text)}: not 'initial', 'final' or JSON such as "
                       "'{\"q\": [0.0, 1.57]}'") from None
    if isinstance(value, list):
        return {"q": value}
    if isinstance(value, (dict, str)):
        return value
    raise CliError(f"--at {_show(text)}: not 'initial', 'final' or a pose "
                   "('{\"q\": [...]}' or '[...]')")


def _parse_outputs(text: Optional[str]) -> Optional[List[str]]:
    if text is None:
        return None
    names = [n.strip() for n in text.split(",")]
    if not all(names):
        raise CliError(f"--outputs {_show(text)}: an empty name (names are separated by "
                       "commas: tip_x,tip_y)")
    return names


def _signal(text: str) -> Any:
    """An input or output given on the command line: an index (digits) or a name."""
    return int(text) if text.isdigit() else text


def _linearize(scenario: str, at: Any, outputs: Optional[List[str]], closed_loop: bool,
               options: Dict[str, str]) -> Any:
    """:func:`flexarm.linearize`; an error of the operating point or an output names the
    command-line option that gave it (``options``: ``at`` / ``outputs`` → ``--at ...``)."""
    from .linear import linearize
    from ._errors import ScenarioError

    try:
        return linearize(scenario, at=at, outputs=outputs, closed_loop=closed_loop)
    except FlexarmError as e:
        if isinstance(e, ScenarioError):
            for field, option in options.items():
                if e.path.startswith(f"linearize.{field}"):
                    raise CliError(f"{option}: {e}") from None
        text, shown = str(e), _show(scenario)
        if text.startswith(shown) or text.startswith("unknown scenario name"):
            raise CliError(text) from None
        raise CliError(f"{shown}: {text}") from None


def _number(value: float, digits: int = 6) -> str:
    return "nan" if value != value else f"{value:.{digits}g}"


def _model_summary(model: Any, at: Any) -> List[str]:
    from .linear import LinearModel

    assert isinstance(model, LinearModel)
    time = "continuous time" if model.dt is None else f"discrete time, dt = {model.dt:g} s"
    kind = "closed loop" if model.kind == "closed_loop" else "plant"
    where = at if isinstance(at, str) else json.dumps(at)
    point = model.operating_point
    lines = [f"{model.name or 'scenario'}: {kind}, {time}, at {where}"
             + (f" (t = {point.time_s:g} s, residual {point.residual:.3g})" if point else "")]
    for label, names in (("states", model.state_names), ("inputs", model.input_names),
                         ("outputs", model.output_names)):
        lines.append(f"{len(names)} {label}: {', '.join(names)}")
    table = model.pole_table()
    stable = model.is_stable()
    lines.append(f"{len(table)} poles ({'stable' if stable else 'UNSTABLE'}; "
                 f"{'|z| < 1' if model.dt is not None else 'Re s < 0'} for every pole"
                 f"{'' if stable else ' fails'}), by frequency:")
    mag = "|z|" if model.dt is not None else "|s|"
    lines.append(f"  {'real':>13} {'imag':>13} {mag:>11} {'f (Hz)':>11} {'zeta':>9}")
    for row in table:
        lines.append(f"  {row['real']:>13.6g} {row['imag']:>13.6g} {row['magnitude']:>11.6g} "
                     f"{_number(row['frequency_hz']):>11} {_number(row['damping_ratio'], 4):>9}")
    return lines


def _cmd_linearize(args: argparse.Namespace) -> int:
    at = _parse_at(args.at)
    outputs = _parse_outputs(args.outputs)
    json_out = _check_output("--json", args.json) if args.json else None
    options = {"at": f"--at {_show(args.at)}"}
    if args.outputs is not None:
        options["outputs"] = f"--outputs {_show(args.outputs)}"
    model = _linearize(args.scenario, at, outputs, args.closed_loop, options)
    data = model.to_dict()
    data["poles"] = model.pole_table()
    data["stable"] = model.is_stable()
    text = "\n".join(_model_summary(model, at))
    with _Staged() as staged:
        if json_out is not None:
            _write(staged, "--json", json_out, _write_text(to_json(data, indent=2) + "\n"))
        print(text)
        _flush_stdout()
    if json_out is not None:
        print(f"model written to {json_out}", file=sys.stderr)
    return 0


def _peaks(magnitude: Any) -> List[int]:
    """Indices of the local maxima of a sampled magnitude (resonances)."""
    m = list(magnitude)
    return [i for i in range(1, len(m) - 1) if m[i] > m[i - 1] and m[i] >= m[i + 1]]


def _cmd_bode(args: argparse.Namespace) -> int:
    import numpy as np

    at = _parse_at(args.at)
    if not (args.fmin > 0 and args.fmin == args.fmin and args.fmin != float("inf")):
        raise CliError(f"--fmin {args.fmin:g}: must be a frequency > 0 (Hz)")
    if args.fmax is not None and not (args.fmax > args.fmin and args.fmax != float("inf")):
        raise CliError(f"--fmax {args.fmax:g}: must be a frequency above --fmin "
                       f"{args.fmin:g} (Hz)")
    if args.points < 2:
        raise CliError(f"--points {args.points}: must be >= 2")
    _distinct([("--json", args.json), ("--plot", args.plot)])
    json_out = _check_output("--json", args.json) if args.json else None
    plot_out = _check_output("--plot", args.plot) if args.plot else None
    plot_format = ""
    if plot_out is not None:
        try:
            from .plotting import figure_format

            plot_format = figure_format(plot_out)
        except ImportError as e:
            raise CliError(f"--plot {_show(args.plot)}: {e}") from None
        except ValueError as e:
            raise CliError(f"--plot {e}") from None
    output = _signal(args.output)
    # A named output is linearized on its own (any output name works, not only the defaults).
    model = _linearize(args.scenario, at, [output] if isinstance(output, str) else None,
                       args.closed_loop, {"at": f"--at {_show(args.at)}",
                                          "outputs": f"--output {_show(args.output)}"})
    try:
        i = model.input_index(_signal(args.input))
    except (ValueError, TypeError) as e:
        raise CliError(f"--input {_show(args.input)}: {e}") from None
    try:
        o = model.output_index(output)
    except (ValueError, TypeError) as e:
        raise CliError(f"--output {_show(args.output)}: {e}") from None
    fmax = 100.0 if args.fmax is None else args.fmax
    if model.dt is not None:
        nyquist = 0.5 / model.dt
        if args.fmax is not None and args.fmax > nyquist:
            raise CliError(f"--fmax {args.fmax:g}: above the Nyquist frequency {nyquist:g} Hz "
                           f"of the closed loop (dt = {model.dt:g} s)")
        fmax = min(fmax, 0.999 * nyquist)
        if not fmax > args.fmin:
            raise CliError(f"--fmin {args.fmin:g}: at or above the Nyquist frequency "
                           f"{nyquist:g} Hz of the closed loop")
    freqs = np.logspace(np.log10(args.fmin), np.log10(fmax), args.points)
    magnitude, phase = model.frequency_response(freqs, i, o)
    name_in, name_out = model.input_names[i], model.output_names[o]
    lines = [f"{model.name or 'scenario'}: {name_in} -> {name_out}, "
             f"{'closed loop' if model.kind == 'closed_loop' else 'plant'}, "
             f"{args.fmin:g}-{fmax:g} Hz ({args.points} points)"]
    peaks = _peaks(magnitude)
    lines.append(f"{len(peaks)} resonance peak(s) (local maxima of the magnitude):"
                 if peaks else "no resonance peak in the range")
    for k in peaks:
        lines.append(f"  {freqs[k]:>11.6g} Hz  {magnitude[k]:>9.4g} dB  {phase[k]:>9.4g} deg")
    data = {"scenario": model.name, "kind": model.kind, "dt": model.dt, "input": name_in,
            "output": name_out, "frequency_hz": freqs.tolist(),
            "magnitude_db": magnitude.tolist(), "phase_deg": phase.tolist()}
    with _Staged() as staged:
        if json_out is not None:
            _write(staged, "--json", json_out, _write_text(to_json(data, indent=2) + "\n"))
        if plot_out is not None:
            from .linear_plots import plot_bode
            from .plotting import DPI

            figure = plot_bode(model, i, o, freqs_hz=freqs)
            _write(staged, "--plot", plot_out,
                   lambda f: figure.savefig(f, format=plot_format, dpi=DPI))
        print("\n".join(lines))
        _flush_stdout()
    if plot_out is not None:
        print(f"plot written to {plot_out}", file=sys.stderr)
    return 0


def _workers(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m flexarm", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)

    # Arguments several commands share, declared once (argparse's parent parsers).
    scenario = argparse.ArgumentParser(add_help=False)
    scenario.add_argument("scenario", help="path to a .toml or .json scenario, or a shipped "
                          "scenario's name (see `list`)")
    folder = argparse.ArgumentParser(add_help=False)
    folder.add_argument("--dir", help="scenario folder (default: ./scenarios or above, else "
                        "the shipped ones)")
    at_help = ("the operating point: initial (the scenario's initial pose), final (where its "
               "run ends) or JSON, a pose '{\"q\": [...]}' or '[...]' (rad)")
    operating_point = argparse.ArgumentParser(add_help=False)
    operating_point.add_argument("--at", default="initial", help=at_help)

    run = sub.add_parser("run", help="simulate one scenario file or shipped scenario",
                         parents=[scenario])
    run.add_argument("--plot", metavar="FIGURE",
                     help="write the figure here (.png, .pdf, .svg, …; needs flexarm[plot])")
    run.add_argument("--json", metavar="FILE", help="write metrics and divergence here "
                     "(non-finite numbers as null)")
    run.add_argument("--out", metavar="FILE", help="write the arrays (.npz or .csv)")
    run.add_argument("--animate", metavar="MOVIE", help="write an animation of the arm here "
                     "(.gif, or .mp4 with ffmpeg; needs flexarm[plot])")
    run.add_argument("--fps", type=float, default=30.0, help="animation frames per second")
    run.add_argument("--speed", type=float, default=1.0,
                     help="animation speed, times real time")
    run.add_argument("--magnify", type=float, default=1.0,
                     help="draw the links' bending this many times larger")
    run.set_defaults(func=_cmd_run)

    lst = sub.add_parser("list", help="list the shipped scenarios", parents=[folder])
    lst.set_defaults(func=_cmd_list)

    val = sub.add_parser("validate", help="run every paper experiment against the paper",
                         parents=[folder])
    val.add_argument("--report", metavar="MD", help="write a Markdown table (and plots)")
    val.add_argument("--json", metavar="FILE", help="write the rows as a JSON list")
    val.add_argument("--workers", type=_workers, default=None,
                     help="threads, >= 1 (default: all cores)")
    val.add_argument("--no-plots", action="store_true", help="skip the per-experiment plots")
    val.set_defaults(func=_cmd_validate)

    lin = sub.add_parser("linearize", help="the linear model (A, B, C, D) of a scenario's arm "
                         "about an operating point, and its poles",
                         parents=[scenario, operating_point])
    lin.add_argument("--closed-loop", action="store_true", help="close the loop with the "
                     "scenario's law (discrete time at its control period)")
    lin.add_argument("--outputs", metavar="A,B", help="output names, comma-separated "
                     "(theta1, delta11, theta1_rate, tip_x, tip_y, tip_angle, "
                     "curvature1@0.5, moment1@0.5; default: every coordinate, tip_x, tip_y)")
    lin.add_argument("--json", metavar="FILE", help="write the matrices, names, operating "
                     "point and poles here")
    lin.set_defaults(func=_cmd_linearize)

    bode = sub.add_parser("bode", help="the frequency response of one input -> output pair "
                          "of the linear model", parents=[scenario, operating_point])
    bode.add_argument("--input", default="0", help="input index or name (default 0)")
    bode.add_argument("--output", default="tip_y", help="output name or index (default tip_y)")
    bode.add_argument("--closed-loop", action="store_true", help="the closed loop's response "
                      "to a torque added to the law's command")
    bode.add_argument("--fmin", type=float, default=0.1, help="lowest frequency, Hz (0.1)")
    bode.add_argument("--fmax", type=float, default=None, help="highest frequency, Hz (100, "
                      "or just below the Nyquist frequency of a closed loop)")
    bode.add_argument("--points", type=int, default=500, help="log-spaced frequencies (500)")
    bode.add_argument("--plot", metavar="FIGURE", help="write the Bode plot here (.png, .pdf, "
                      ".svg, …; needs flexarm[plot])")
    bode.add_argument("--json", metavar="FILE", help="write frequencies, magnitude (dB) and "
                      "phase (deg) here")
    bode.set_defaults(func=_cmd_bode)
    return parser


def _quiet_stdout() -> None:
    # Point stdout at devnull so the interpreter's final flush does not raise again.
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``python -m flexarm`` and the ``flexarm`` console script."""
    args = build_parser().parse_args(argv)
    try:
        code: int = args.func(args)
        _flush_stdout()
    except BrokenPipeError:
        # The reader went away (`python -m flexarm list | head`): not an error of ours.
        _quiet_stdout()
        return 0
    except (CliError, FlexarmError) as e:
        print(f"error: {e}", file=sys.stderr)
        if isinstance(e, CliError) and str(e).startswith("standard output"):
            _quiet_stdout()
        return 2
    except OSError as e:
        # Anything else the system refused (a folder that vanished mid-run, …): one line.
        print(f"error: {e}", file=sys.stderr)
        return 2
    return code


if __name__ == "__main__":
    sys.exit(main())
