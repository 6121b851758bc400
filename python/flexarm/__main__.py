"""``python -m flexarm``: run a scenario, list the shipped ones, or validate against the papers."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import List, Optional, Sequence

from ._core import _NAME, load_scenario, shipped_scenarios_dir, simulate
from ._errors import FlexarmError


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


def describe(path: Path) -> str:
    """A scenario's ``description`` field, else the first line of its header comment."""
    try:
        data = load_scenario(path)
    except FlexarmError:
        data = {}
    if isinstance(data.get("description"), str):
        return str(data["description"])
    for line in path.read_text(encoding="utf-8").splitlines():
        stripped = line.strip()
        if stripped.startswith("#") and stripped.lstrip("#").strip():
            return stripped.lstrip("#").strip()
        if stripped and not stripped.startswith("#"):
            break
    return ""


def _cmd_run(args: argparse.Namespace) -> int:
    # Any path stays a path (whatever its suffix); a bare word such as deluca_siciliano_eq30
    # goes to simulate as a string, which reads it as a shipped scenario's name (or the file of
    # that name, if there is one) and lists the known names when it is unknown.
    scenario = args.scenario if _NAME.fullmatch(args.scenario) else Path(args.scenario)
    result = simulate(scenario)
    summary = result.summary()
    print(json.dumps(summary, indent=2))
    if args.json:
        Path(args.json).write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    if args.out:
        result.save(args.out)
    if args.plot:
        from .plotting import plot

        plot(result, args.plot)
        print(f"plot written to {args.plot}", file=sys.stderr)
    if args.animate:
        from .animation import animate

        try:
            animate(result, args.animate, fps=args.fps, speed=args.speed, magnify=args.magnify)
        except (ImportError, RuntimeError, ValueError) as e:
            print(f"error: --animate {args.animate}: {e}", file=sys.stderr)
            return 2
        print(f"animation written to {args.animate}", file=sys.stderr)
    return 0


def _cmd_list(args: argparse.Namespace) -> int:
    folder = find_scenarios_dir(args.dir)
    files = scenario_files(folder)
    width = max((len(p.stem) for p in files), default=0)
    for p in files:
        print(f"{p.stem:<{width}}  {describe(p)}")
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from .validation import ValidationSpecError, run_validation, summary_line, write_report

    folder = find_scenarios_dir(args.dir)
    try:
        rows, results = run_validation(folder, workers=args.workers)
    except ValidationSpecError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    report = Path(args.report) if args.report else None
    write_report(rows, results, report, Path(args.json) if args.json else None,
                 plots=not args.no_plots)
    for r in rows:
        mark = r["status"].upper()
        print(f"{mark:<11} {r['experiment']:<34} {r['check']:<28} ours={r['ours']}"
              + (f"  ({r['reason']})" if r["status"] == "fail" else ""))
    print(summary_line(rows))
    # Only a failed row fails the run: `reported` checks nothing and `contradicts` is a
    # documented disagreement with the paper (docs/paper-notes.md).
    return 1 if any(r["status"] == "fail" for r in rows) else 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m flexarm", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="simulate one scenario file or shipped scenario")
    run.add_argument("scenario", help="path to a .toml or .json scenario, or a shipped "
                     "scenario's name (see `list`)")
    run.add_argument("--plot", metavar="PNG", help="write the figure here")
    run.add_argument("--json", metavar="FILE", help="write metrics and divergence here")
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
    val.add_argument("--workers", type=int, default=None, help="threads (default: all cores)")
    val.add_argument("--no-plots", action="store_true", help="skip the per-experiment plots")
    val.set_defaults(func=_cmd_validate)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Entry point of ``python -m flexarm`` and the ``flexarm`` console script."""
    args = build_parser().parse_args(argv)
    try:
        code: int = args.func(args)
    except FlexarmError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except FileNotFoundError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # The reader went away (`python -m flexarm list | head`): not an error of ours. Point
        # stdout at devnull so the interpreter's final flush does not raise again.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0
    return code


if __name__ == "__main__":
    sys.exit(main())
