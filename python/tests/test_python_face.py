"""The Python face (issue 11 item 3): what `simulate` takes (a dict, a path, a shipped name — text
only through `from_toml` / `from_json`), the typed scenario mypy checks, the optional plot
extra, and each defect found by trying it as an adversarial user would, with its test."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any, Dict, List

import numpy as np
import pytest

import flexarm

from conftest import REPO, shipped, small

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

NAME = "feliu_joint_pd"


def quick(seconds: float = 0.05) -> Dict[str, Any]:
    """A shipped scenario as a dict, cut short."""
    return small(dict(flexarm.load_scenario(NAME)), seconds)


def strict_json(text: str) -> Any:
    """json.loads that refuses NaN / Infinity (Python's json accepts them; JSON has none)."""
    def refuse(token: str) -> Any:
        raise ValueError(f"not JSON: {token}")
    return json.loads(text, parse_constant=refuse)


def same(a: flexarm.Result, b: flexarm.Result) -> bool:
    return all(np.array_equal(x, y) for x, y in zip(a.arrays().values(), b.arrays().values()))


# ------------------------------------------------------------------ what simulate takes


def test_a_string_is_a_path_or_a_name_never_text(tmp_path: Path) -> None:
    text = (REPO / "scenarios" / f"{NAME}.toml").read_text()
    for given in (text, json.dumps(quick())):
        with pytest.raises(flexarm.ScenarioError) as e:
            flexarm.simulate(given)
        assert "flexarm.from_toml(text)" in str(e.value)  # says what to do instead
    assert flexarm.from_toml(text) == flexarm.load_scenario(NAME)
    as_json = json.dumps(flexarm.load_scenario(NAME))
    assert flexarm.from_json(as_json) == flexarm.load_scenario(NAME)
    for parse in (flexarm.from_toml, flexarm.from_json):
        with pytest.raises(flexarm.ScenarioError):
            parse(b"duration_s = 1")  # type: ignore[arg-type]


def test_simulate_many_takes_every_form_simulate_takes(tmp_path: Path) -> None:
    s = quick()
    toml_file = tmp_path / "s.toml"
    toml_file.write_text((REPO / "scenarios" / f"{NAME}.toml").read_text()
                         .replace("duration_s = 5.0", "duration_s = 0.05"))
    json_file = tmp_path / "s.json"
    json_file.write_text(json.dumps(s))
    forms: List[flexarm.Scenario] = [
        s, toml_file, str(toml_file), json_file, str(json_file),
        flexarm.from_toml(toml_file.read_text()), flexarm.from_json(json_file.read_text()),
    ]
    one_by_one = [flexarm.simulate(f) for f in forms]
    together = flexarm.simulate_many(forms, workers=2, progress=False)
    assert all(same(a, b) for a, b in zip(one_by_one, together))
    assert all(same(one_by_one[0], r) for r in together)
    by_name = flexarm.simulate_many([NAME], progress=False)[0]
    assert same(by_name, flexarm.simulate(REPO / "scenarios" / f"{NAME}.toml"))


# -------------------------------------------------------------------- the typed scenario


def test_simulate_is_typed_with_the_scenario_dict() -> None:
    import typing

    hints = typing.get_type_hints(flexarm.simulate)
    assert flexarm.ScenarioDict in typing.get_args(hints["scenario"])
    assert typing.get_type_hints(flexarm.load_scenario)["return"] is flexarm.ScenarioDict
    assert typing.get_type_hints(flexarm.from_toml)["return"] is flexarm.ScenarioDict


def _mypy(tmp_path: Path, source: str, name: str) -> "subprocess.CompletedProcess[str]":
    user = tmp_path / f"{name}.py"
    user.write_text(source)
    return subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--cache-dir", str(tmp_path / "cache"),
         "--hide-error-context", "--no-error-summary", str(user)],
        capture_output=True, text=True, cwd=tmp_path)


def test_mypy_checks_a_users_scenario_dicts(tmp_path: Path) -> None:
    # Every shipped scenario, written out as a dict literal, type-checks as a ScenarioDict...
    literals = "\n".join(
        f"s{i}: ScenarioDict = {flexarm.load_scenario(p)!r}" for i, p in enumerate(shipped()))
    good = _mypy(tmp_path, "from flexarm import ScenarioDict, simulate\n" + literals
                 + "\nsimulate(s0)\n", "shipped")
    assert good.returncode == 0, good.stdout + good.stderr
    # ... and each mistake below is an error on its own line.
    bad = textwrap.dedent("""\
        import flexarm

        ok: flexarm.ScenarioDict = {
            "plant": {"kind": "two_segment", "preset": "de_luca_lanari_ulivi"},
            "controller": {"kind": "linear_regulator"},
            "control_rate_hz": 1000.0, "duration_s": 1.0,
        }
        flexarm.simulate(ok)
        flexarm.simulate({"plant": {"kind": "two_segment"}, "controller": {"kind": "inversion", "position_gain": -1.0, "rate_gain": -1.0}, "control_rate_hz": 1000.0, "duraton_s": 1.0})
        flexarm.simulate({"plant": {"kind": "two_segment"}, "controller": {"kind": "inversion", "position_gain": -1.0, "rate_gain": -1.0}, "control_rate_hz": 1000.0, "duration_s": "1 s"})
        flexarm.simulate({"plant": {"kind": "banana_arm"}, "controller": {"kind": "inversion", "position_gain": -1.0, "rate_gain": -1.0}, "control_rate_hz": 1000.0, "duration_s": 1.0})
        flexarm.simulate({"plant": {"kind": "two_segment"}, "controller": {"kind": "inversion", "position_gain": -1.0}, "control_rate_hz": 1000.0, "duration_s": 1.0})
        flexarm.simulate({"plant": {"kind": "two_segment"}, "controller": {"kind": "inversion", "position_gain": -1.0, "rate_gain": -1.0}, "control_rate_hz": 1000.0, "duration_s": 1.0, "reference": {"kind": "set_point", "position": ["up"]}})
        s = flexarm.load_scenario("feliu_joint_pd")
        s["duration_s"] = 0.5
        s["bogus_field"] = 1
    """)
    run = _mypy(tmp_path, bad, "mistakes")
    lines = {int(line.split(":")[1]) for line in run.stdout.splitlines() if ": error:" in line}
    assert lines == {9, 10, 11, 12, 13, 16}, run.stdout


# ------------------------------------------------------------------------ the plot extra


def test_pip_install_flexarm_needs_only_numpy() -> None:
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    names = [d.split(";")[0].split(">")[0].split("=")[0].strip() for d in project["dependencies"]
             if "python_version < '3.11'" not in d]
    assert names == ["numpy"]
    plot = " ".join(project["optional-dependencies"]["plot"])
    assert "matplotlib" in plot and "tqdm" in plot
    assert '".[plot]"' in (REPO / "scripts" / "demo.sh").read_text()


BLOCKED = "import sys; sys.modules['matplotlib'] = None; sys.modules['tqdm'] = None\n"


def test_without_the_plot_extra_simulate_works_and_plots_say_what_to_install(
        tmp_path: Path) -> None:
    scenario = tmp_path / "s.json"
    scenario.write_text(json.dumps(quick()))
    code = BLOCKED + textwrap.dedent(f"""\
        import flexarm
        from flexarm.__main__ import main
        r = flexarm.simulate({str(scenario)!r})
        assert len(flexarm.simulate_many([r'{scenario}'] * 2)) == 2   # no bar, no error
        for call in (lambda: flexarm.plot(r), lambda: flexarm.plot(r, "a.png"),
                     lambda: flexarm.simulate_many([r'{scenario}'], progress=True)):
            try:
                call()
            except ImportError as e:
                assert "pip install 'flexarm[plot]'" in str(e), e
            else:
                raise AssertionError("no ImportError")
        assert main(["run", {str(scenario)!r}, "--json", "m.json"]) == 0
        assert main(["run", {str(scenario)!r}, "--plot", "a.png", "--json", "n.json"]) == 2
        print("ok")
    """)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=tmp_path)
    assert run.returncode == 0 and run.stdout.strip().endswith("ok"), run.stdout + run.stderr
    errors = [line for line in run.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and "--plot a.png" in errors[0] and "flexarm[plot]" in errors[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.json", "s.json"]


# ---------------------------------------------------------------------- defects, one each


def overflowing() -> Dict[str, Any]:
    """A run that finishes with an error of 1.7e308 for 3 s: rms 1.7e308 (finite, once the
    metrics no longer square it into inf), 2-norm 1.7e308·√3 = inf."""
    s = quick(3.0)
    s["reference"]["position"] = [1.7e308]
    return s


def test_a_huge_error_has_a_finite_rms_and_an_overflowing_metric_is_null(
        tmp_path: Path) -> None:
    r = flexarm.simulate(overflowing())
    assert not r.diverged
    assert math.isfinite(r.metrics.rms_error) and r.metrics.rms_error > 1e308
    assert r.metrics.error_2norm == math.inf  # a true norm beyond f64: inf in Python...
    assert r.metrics.to_dict()["error_2norm"] is None  # ... null in JSON
    strict_json(json.dumps(r.summary(), allow_nan=False))
    scenario = tmp_path / "huge.json"
    scenario.write_text(json.dumps(overflowing()))
    run = subprocess.run([sys.executable, "-m", "flexarm", "run", str(scenario), "--json",
                          "m.json", "--out", "r.npz"], capture_output=True, text=True,
                         cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    written = strict_json((tmp_path / "m.json").read_text())
    assert written["metrics"]["error_2norm"] is None
    assert written["metrics"]["rms_error"] == r.metrics.rms_error
    assert strict_json(run.stdout)["metrics"] == written["metrics"]
    with np.load(tmp_path / "r.npz") as saved:
        strict_json(str(saved["summary"]))


def nested(depth: int) -> Dict[str, Any]:
    node: Dict[str, Any] = {}
    top = node
    for _ in range(depth):
        node["a"] = {}
        node = node["a"]
    return top


def test_deep_or_self_containing_scenarios_are_scenario_errors() -> None:
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.simulate(nested(1000))  # type: ignore[arg-type]
    assert e.value.path.startswith("a.a.a") and "nested deeper" in str(e.value)
    loop: Dict[str, Any] = dict(quick())
    loop["validation"] = {"me": loop}
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.simulate(loop)  # type: ignore[arg-type]
    assert e.value.path == "validation.me" and "contains itself" in str(e.value)
    items: List[Any] = [1.0]
    items.append(items)
    s = quick()
    s["initial_state"] = {"q": items}
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.simulate(s)
    assert e.value.path == "initial_state.q[1]"
    for parse, text in ((flexarm.from_json, "[" * 100_000 + "]" * 100_000),
                        (flexarm.from_json, '{"a": ' * 5000 + "1" + "}" * 5000),
                        (flexarm.from_toml, "a = " + "[" * 100_000 + "]" * 100_000)):
        with pytest.raises(flexarm.ScenarioError):
            parse(text)


def test_a_name_too_long_for_the_file_system_is_a_scenario_error() -> None:
    for given in ("x" * 256, "x" * 300 + ".toml", "/" + "x" * 4096):
        for call in (flexarm.simulate, flexarm.load_scenario):
            with pytest.raises(flexarm.ScenarioError) as e:
                call(given)
            # The given name is echoed cut (60 characters and its length), not whole: the
            # message's length then depends on the shipped names it lists, not on the input.
            text = str(e.value)
            assert "x" * 40 in text and "x" * 61 not in text
            assert f"({len(given)} characters)" in text


def test_a_lone_surrogate_is_a_scenario_error() -> None:
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.from_toml('name = "\ud800"\n')
    assert "surrogate" in str(e.value) and "line 1" in str(e.value)
    with pytest.raises(flexarm.ScenarioError):
        flexarm.from_json('{"name": "\ud800"}')
    s = quick()
    s["name"] = "arm \udcff"
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.simulate(s)
    assert e.value.path == "name" and "surrogate" in str(e.value)


def test_nan_in_json_text_names_its_field(tmp_path: Path) -> None:
    s = quick()
    s["duration_s"] = math.nan
    s["controller"]["outer"]["damping_ratio"] = math.inf
    text = json.dumps(s)  # writes NaN and Infinity, which are not JSON
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.from_json(text)
    assert e.value.path in ("duration_s", "controller.outer.damping_ratio")
    assert str(e.value).startswith(e.value.path)
    file = tmp_path / "nan.json"
    file.write_text(text)
    for call in (flexarm.simulate, flexarm.load_scenario):
        with pytest.raises(flexarm.ScenarioError) as e:
            call(file)
        assert e.value.path in ("duration_s", "controller.outer.damping_ratio")


def test_files_that_cannot_be_read_are_scenario_errors_naming_the_file(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\x00\xff\xfe\x89PNG\r\n")
    folder = tmp_path / "somedir"
    folder.mkdir()
    cases = {
        str(tmp_path / "missing.toml"): "no such file",
        str(tmp_path / "missing.json"): "no such file",
        str(tmp_path / "missing"): "no such file",
        str(folder): "is a directory",            # no suffix: not read as TOML text
        "somedir": "is a directory",              # a bare word naming a folder here
        str(binary): "not a text file",
        "bad\0name.toml": "NUL",
    }
    for given, reason in cases.items():
        for call in (flexarm.simulate, flexarm.load_scenario):
            for form in (given, Path(given)) if "\0" not in given else (given,):
                with pytest.raises(flexarm.ScenarioError) as e:
                    call(form)  # type: ignore[operator]
                assert reason in str(e.value), (given, str(e.value))
                assert e.value.path == ""
                shown = given.rstrip("/") if "\0" not in given else "bad"
                assert shown.split("\0")[0] in str(e.value), str(e.value)


def test_the_sample_cap_message_counts_the_samples() -> None:
    s = quick()
    s["control_rate_hz"] = 1000.0
    s["duration_s"] = 1000.0  # 1 000 000 periods: 1 000 001 samples
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.simulate(s)
    assert "gives 1000001 samples, more than the cap of 1000000" in str(e.value)


def test_save_writes_the_path_it_is_given_in_any_case(tmp_path: Path) -> None:
    r = flexarm.simulate(quick())
    for name in ("UP.NPZ", "Mixed.Npz", "plain.npz", "UP.CSV"):
        out = r.save(tmp_path / name)
        assert out == tmp_path / name and out.is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["UP.NPZ", "Mixed.Npz", "plain.npz", "UP.CSV"])
    with np.load(tmp_path / "UP.NPZ") as saved:
        assert np.array_equal(saved["q"], r.q)
    with pytest.raises(ValueError):
        r.save(tmp_path / "out.txt")
    (tmp_path / "folder.npz").mkdir()
    with pytest.raises(IsADirectoryError):
        r.save(tmp_path / "folder.npz")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["UP.NPZ", "Mixed.Npz", "plain.npz", "UP.CSV", "folder.npz"])


# ----------------------------------------------------------------------- the CLI's failures


def python_cli(cwd: Path, *args: str) -> "subprocess.CompletedProcess[str]":
    return subprocess.run([sys.executable, "-m", "flexarm", *args], capture_output=True,
                          text=True, cwd=cwd)


@pytest.fixture
def workdir(tmp_path: Path) -> Path:
    """A folder holding a short scenario `s.toml`, a binary `binary.toml` and a folder
    `somedir`; a failing command must leave it as it is."""
    text = (REPO / "scenarios" / f"{NAME}.toml").read_text()
    (tmp_path / "s.toml").write_text(text.replace("duration_s = 5.0", "duration_s = 0.05"))
    (tmp_path / "binary.toml").write_bytes(bytes(range(256)))
    (tmp_path / "somedir").mkdir()
    return tmp_path


def listing(folder: Path) -> List[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


FAILURES = {
    "binary scenario file": (["run", "binary.toml"], "binary.toml"),
    "missing scenario file": (["run", "nope.toml", "--json", "m.json"], "nope.toml"),
    "a folder as the scenario": (["run", "somedir"], "somedir"),
    "300-character name": (["run", "n" * 300], "n" * 40),
    "--json to a folder": (["run", "s.toml", "--json", "somedir", "--out", "r.npz"],
                           "--json somedir"),
    "--json into a missing folder": (["run", "s.toml", "--json", "no/m.json"], "--json no/m.json"),
    "--json to a full device": (["run", "s.toml", "--out", "r.npz", "--plot", "p.png",
                                 "--json", "/dev/full"], "--json /dev/full"),
    "--out with an unknown suffix": (["run", "s.toml", "--json", "m.json", "--out", "out.txt"],
                                     "--out out.txt"),
    "--plot with an unknown suffix": (["run", "s.toml", "--json", "m.json", "--plot",
                                       "out.xyz"], "out.xyz"),
    "--plot to a folder": (["run", "s.toml", "--plot", "somedir"], "--plot somedir"),
    "--plot without a suffix": (["run", "s.toml", "--json", "m.json", "--plot", "figure"],
                                "figure"),
    "one file for two outputs": (["run", "s.toml", "--json", "x.npz", "--out", "x.npz"],
                                 "x.npz"),
    "validate --workers 0": (["validate", "--dir", ".", "--workers", "0"], "--workers"),
    "validate --dir missing": (["validate", "--dir", "nowhere"], "nowhere"),
    "list --dir missing": (["list", "--dir", "nowhere"], "nowhere"),
    "list --dir a file": (["list", "--dir", "s.toml"], "s.toml"),
    "validate --dir with no scenarios": (["validate", "--dir", "somedir", "--json", "v.json"],
                                         "somedir"),
    "validate --json to a folder": (["validate", "--dir", ".", "--json", "somedir"],
                                    "--json somedir"),
}


@pytest.mark.parametrize("case", list(FAILURES))
def test_every_cli_failure_is_one_error_line_naming_the_input_and_leaves_nothing(
        case: str, workdir: Path) -> None:
    args, named = FAILURES[case]
    if "/dev/full" in args and not Path("/dev/full").exists():
        pytest.skip("no /dev/full here")
    before = listing(workdir)
    run = python_cli(workdir, *args)
    assert run.returncode == 2, (run.returncode, run.stdout, run.stderr)
    assert "Traceback" not in run.stderr, run.stderr
    errors = [line for line in run.stderr.splitlines() if "error:" in line]
    assert len(errors) == 1, run.stderr
    assert named in errors[0], errors[0]
    assert run.stdout == ""
    assert listing(workdir) == before, f"left behind: {set(listing(workdir)) - set(before)}"


def test_plot_path_written_is_the_path_reported(workdir: Path) -> None:
    run = python_cli(workdir, "run", "s.toml", "--plot", "fig.PNG", "--json", "/dev/null")
    assert run.returncode == 0, run.stderr
    assert "plot written to fig.PNG" in run.stderr
    assert (workdir / "fig.PNG").stat().st_size > 10_000
    assert not list(workdir.glob("fig.PNG.*")) and not list(workdir.glob(".*part"))


def test_an_existing_output_is_replaced_whole_and_keeps_its_mode(workdir: Path) -> None:
    target = workdir / "m.json"
    target.write_text("old")
    target.chmod(0o640)
    run = python_cli(workdir, "run", "s.toml", "--json", "m.json")
    assert run.returncode == 0, run.stderr
    assert strict_json(target.read_text())["name"] == "s"
    assert (target.stat().st_mode & 0o777) == 0o640
    assert listing(workdir) == sorted(["binary.toml", "m.json", "s.toml", "somedir"])


def test_list_and_validate_on_a_missing_folder_fail(workdir: Path) -> None:
    from flexarm.__main__ import main

    assert main(["list", "--dir", str(workdir / "nowhere")]) == 2
    assert main(["validate", "--dir", str(workdir / "nowhere")]) == 2
    assert main(["list", "--dir", str(workdir)]) == 0  # s.toml and the unreadable binary.toml


def test_validate_writes_its_outputs_whole(workdir: Path) -> None:
    folder = workdir / "one"
    folder.mkdir()
    (folder / "s.toml").write_text((workdir / "s.toml").read_text())
    run = python_cli(workdir, "validate", "--dir", "one", "--workers", "1", "--json",
              "out/rows.json", "--report", "out/report.md")
    assert run.returncode in (0, 1), run.stderr
    rows = strict_json((workdir / "out" / "rows.json").read_text())
    assert {r["experiment"] for r in rows} == {"s"}
    assert (workdir / "out" / "validation" / "s.png").stat().st_size > 10_000
    assert "| experiment |" in (workdir / "out" / "report.md").read_text()
    assert sorted(p.name for p in (workdir / "out").iterdir()) == [
        "report.md", "rows.json", "validation"]


def test_the_rust_cli_writes_strict_json(cli: Path, tmp_path: Path) -> None:
    scenario = tmp_path / "huge.json"
    scenario.write_text(json.dumps(overflowing()))
    out = tmp_path / "r.json"
    subprocess.run([str(cli), "run", str(scenario), "--out", str(out)], check=True,
                   capture_output=True)
    data = strict_json(out.read_text())
    assert data["metrics"]["error_2norm"] is None
    assert data["metrics"]["rms_error"] == flexarm.simulate(overflowing()).metrics.rms_error

