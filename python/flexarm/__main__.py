"""``python -m flexarm``: run a scenario, list the shipped ones, or validate against the papers.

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
from typing import Callable, Dict, List, Optional, Sequence, Tuple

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

    run = sub.add_parser("run", help="simulate one scenario file or shipped scenario")
    run.add_argument("scenario", help="path to a .toml or .json scenario, or a shipped "
                     "scenario's name (see `list`)")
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

    lst = sub.add_parser("list", help="list the shipped scenarios")
    lst.add_argument("--dir", help="scenario folder (default: ./scenarios or above, else "
                     "the shipped ones)")
    lst.set_defaults(func=_cmd_list)

    val = sub.add_parser("validate", help="run every paper experiment against the paper")
    val.add_argument("--dir", help="scenario folder (default: ./scenarios or above, else "
                     "the shipped ones)")
    val.add_argument("--report", metavar="MD", help="write a Markdown table (and plots)")
    val.add_argument("--json", metavar="FILE", help="write the rows as a JSON list")
    val.add_argument("--workers", type=_workers, default=None,
                     help="threads, >= 1 (default: all cores)")
    val.add_argument("--no-plots", action="store_true", help="skip the per-experiment plots")
    val.set_defaults(func=_cmd_validate)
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
