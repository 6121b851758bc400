"""`python -m flexarm validate` can fail and compares like with like.

The checks are each scenario file's `[validation]` table; these tests show that a row with a
tolerance fails as soon as its value leaves the tolerance the file states (one row of each of
the five source papers), that `reported` rows are never counted as passing, that a
`contradicts` row is reported as such (and fails once the model stops contradicting), that the
tables are strict, and that `docs/validation.md` is the report of the files as shipped."""

from __future__ import annotations

import copy
import json
import math
import re
import shutil
from pathlib import Path
from typing import Any, Dict, Iterator, List, Optional, Tuple

import numpy as np
import pytest

import flexarm
from flexarm import validation as v
from flexarm.__main__ import main

from conftest import REPO, shipped

NOTES = REPO / "docs" / "paper-notes.md"


@pytest.fixture(scope="module")
def shipped_run() -> Tuple[List[Dict[str, Any]], Dict[str, flexarm.Result]]:
    return v.run_validation(REPO / "scenarios")


@pytest.fixture(scope="module")
def contexts(
    shipped_run: Tuple[List[Dict[str, Any]], Dict[str, flexarm.Result]]
) -> Dict[str, v.Context]:
    _, results = shipped_run
    return {p.stem: v.Context(results[p.stem], flexarm.load_scenario(p), p.stem)
            for p in shipped()}


def check(name: str, cid: str) -> v.Check:
    _, checks = v.checks_for(flexarm.load_scenario(REPO / "scenarios" / f"{name}.toml"), name)
    (found,) = [c for c in checks if c.id == cid]
    return found


def outside(c: v.Check) -> List[float]:
    """Values just outside the tolerance the file states, on every side it has."""
    assert c.tolerance is not None
    kind, bound = c.tolerance.kind, c.tolerance.value
    eps = 1e-6 * max(1.0, *(abs(b) for b in bound), abs(c.paper or 0.0))
    if kind in ("le", "lt"):
        return [bound[0] + eps, bound[0] + 0.5 * abs(bound[0]) + eps]
    if kind in ("ge", "gt"):
        return [bound[0] - eps, bound[0] - 0.5 * abs(bound[0]) - eps]
    if kind == "between":
        return [bound[0] - eps, bound[1] + eps]
    assert c.paper is not None
    half = bound[0] if kind == "abs" else bound[0] * abs(c.paper)
    return [c.paper - half - eps, c.paper + half + eps]


def evaluate(c: v.Check, contexts: Dict[str, v.Context]) -> Dict[str, Any]:
    other = contexts[c.relative_to] if c.relative_to else None
    return v.evaluate(c, contexts[c.experiment], other, "src")


def raw_ours(c: v.Check, contexts: Dict[str, v.Context]) -> float:
    """Ours at full precision (the row shows 4 digits)."""
    value = c.measure_on(contexts[c.experiment])
    return value / c.measure_on(contexts[c.relative_to]) if c.relative_to else value


def moved(c: v.Check, contexts: Dict[str, v.Context], target: float,
          monkeypatch: pytest.MonkeyPatch) -> Dict[str, Any]:
    """The row of ``c`` when its measure on this run is moved so that ours = ``target``:
    the real run, measure, unit conversion, ratio and tolerance, with this run's measured
    value scaled."""
    ours = raw_ours(c, contexts)
    assert math.isfinite(ours) and ours != 0.0
    factor = target / ours
    original = v.MEASURES[c.measure]

    def shifted(ctx: v.Context, **params: Any) -> float:
        value = original.fn(ctx, **params)
        return float(value * factor) if ctx.name == c.experiment else float(value)

    with monkeypatch.context() as m:
        m.setitem(v.MEASURES, c.measure, v.Measure(shifted, original.params, original.doc,
                                                   original.angles,
                                                   original.through_divergence))
        return evaluate(c, contexts)


# One passing row with a tolerance from each source paper (and each kind of bound).
ONE_PER_SOURCE = [
    ("deluca_siciliano_eq8", "joint_settling"),                          # le, paper 2 s
    ("deluca_siciliano_eq8", "delta_des_21"),                            # abs around paper
    ("cheong_chung_youm_regulation_eps0", "regulation"),                 # le
    ("deluca_lanari_ulivi_indirect_quintic", "error_vanishes"),          # abs, both sides
    ("deluca_lanari_ulivi_indirect_cubic", "peak_error_vs_quintic"),     # ratio, abs
    ("deluca_lanari_ulivi_linear", "peak_error_vs_nonlinear"),           # ratio, between
    ("feliu_joint_pd", "friction_dead_band"),                            # le 0.01714
    ("feliu_nested_loops", "friction_eliminated"),                       # ratio, le
    ("taghirad_khosravi_spong_nominal", "tracks"),                       # lt
    ("taghirad_khosravi_robust_worst_case_stretched_time", "two_norm_reduced"),  # ratio, lt
    ("taghirad_khosravi_rigid_pid", "unbounded"),                        # ge
    ("shaping_feliu_zvd", "residual_vibration"),                         # ratio, le 5 %
    ("shaping_two_segment_zvd_low", "residual_vibration"),               # ratio, le 15 %
    ("shaping_deluca_siciliano_zv", "move_time"),                        # abs, theory
    ("spin_up_stiffened_6", "peak_tip_deflection"),                      # le, closed form
    ("spin_up_unstiffened_4", "divergence_rate"),                        # between, diverged
    ("spin_up_unstiffened_4", "unstiffened_vs_stiffened_peak"),          # ratio, ge, diverged
]


def test_the_rows_cover_the_five_sources() -> None:
    sources = {v.checks_for(flexarm.load_scenario(REPO / "scenarios" / f"{n}.toml"), n)[0]
               for n, _ in ONE_PER_SOURCE}
    # The five papers, input-shaping theory (issue 13's shaped moves) and the spin-up beam
    # (issue 15).
    assert sources == set(v.SOURCES) and len(v.SOURCES) == 7


@pytest.mark.parametrize("name, cid", ONE_PER_SOURCE, ids=[f"{n}:{c}" for n, c in ONE_PER_SOURCE])
def test_a_row_fails_when_its_value_leaves_the_tolerance(
    name: str, cid: str, contexts: Dict[str, v.Context], monkeypatch: pytest.MonkeyPatch
) -> None:
    c = check(name, cid)
    assert c.tolerance is not None and c.expect is None
    row = evaluate(c, contexts)
    assert row["status"] == "pass", row
    for target in outside(c):
        bad = moved(c, contexts, target, monkeypatch)
        assert bad["status"] == "fail", (target, bad)
        assert bad["reason"] == "outside the tolerance"
    # Back inside: the same machinery passes again (the move, not the patch, made it fail).
    again = moved(c, contexts, raw_ours(c, contexts), monkeypatch)
    assert again["status"] == "pass"


def test_a_diverging_run_fails_a_row_that_needs_a_finite_one(
    contexts: Dict[str, v.Context]
) -> None:
    # The inversion run diverges; its own check is about divergence and passes ...
    assert evaluate(check("deluca_lanari_ulivi_inversion", "unbounded"), contexts)[
        "status"] == "pass"
    # ... but a bound on its error would be met by the finite prefix alone: it fails instead.
    c = v.Check("deluca_lanari_ulivi_inversion", "x", "max |e| on [0, 0.05] s",
                "max_abs_error", {"t1": 0.05}, "deg", tolerance=v.Tolerance("le", (90.0,)))
    row = evaluate(c, contexts)
    assert row["status"] == "fail" and row["reason"] == "the run diverged"


def test_the_stated_tolerance_is_the_tested_one(
    contexts: Dict[str, v.Context], monkeypatch: pytest.MonkeyPatch
) -> None:
    """The joint PD's dead band is stated as 0.01714 rad: tested at 0.01714, not at 1.8e-2."""
    c = check("feliu_joint_pd", "friction_dead_band")
    row = evaluate(c, contexts)
    assert row["tolerance"] == "≤ 0.01714 rad"
    assert c.tolerance == v.Tolerance("le", (0.01714,))
    assert moved(c, contexts, 0.01714, monkeypatch)["status"] == "pass"
    assert moved(c, contexts, 0.017141, monkeypatch)["status"] == "fail"
    assert moved(c, contexts, 0.0179, monkeypatch)["status"] == "fail"


@pytest.mark.parametrize("spec, ours, paper, holds", [
    ({"le": 1.0}, 1.0, None, True), ({"le": 1.0}, 1.0 + 1e-12, None, False),
    ({"lt": 1.0}, 1.0, None, False), ({"ge": 2.0}, 2.0, None, True),
    ({"gt": 2.0}, 2.0, None, False), ({"between": [1.0, 2.0]}, 2.0, None, True),
    ({"between": [1.0, 2.0]}, 0.999, None, False), ({"abs": 0.01}, 0.16, 0.15, True),
    ({"abs": 0.01}, 0.1601, 0.15, False), ({"rel": 0.05}, 0.42, 0.4, True),
    ({"rel": 0.05}, 0.3799, 0.4, False), ({"le": 1.0}, math.nan, None, False),
])
def test_tolerances_hold_exactly_as_written(spec: Dict[str, Any], ours: float,
                                            paper: Optional[float], holds: bool) -> None:
    assert v.Tolerance.parse(spec, "t", paper).holds(ours, paper) is holds


def test_reported_rows_are_not_counted_as_passing(
    shipped_run: Tuple[List[Dict[str, Any]], Dict[str, flexarm.Result]]
) -> None:
    rows, _ = shipped_run
    counts = v.summary(rows)
    reported = [r for r in rows if r["status"] == "reported"]
    assert reported, "the shipped files report some figures without a tolerance"
    assert all(r["tolerance"] == "—" and r["tolerance_spec"] is None for r in reported)
    # Every row with a tolerance is pass, fail or contradicts; none without one is.
    assert all((r["tolerance_spec"] is None) == (r["status"] == "reported") for r in rows)
    assert counts["pass"] == sum(1 for r in rows if r["status"] == "pass")
    assert sum(counts.values()) == len(rows)
    line = v.summary_line(rows)
    assert line.startswith(f"{counts['pass']} pass, {counts['fail']} fail, "
                           f"{counts['contradicts']} contradicts the paper, "
                           f"{counts['reported']} reported")
    # A folder whose only row is reported passes nothing.
    c = v.Check("x", "y", "a figure", "max_abs_error", {})
    lone = v.row_of(c, 1.0, *v.status_of(c, 1.0), "src")
    assert lone["status"] == "reported" and v.summary([lone])["pass"] == 0
    assert v.summary_line([lone]).startswith("0 pass, 0 fail, 0 contradicts the paper, "
                                             "1 reported")


def test_a_contradicts_row_is_reported_as_such(
    shipped_run: Tuple[List[Dict[str, Any]], Dict[str, flexarm.Result]],
    contexts: Dict[str, v.Context], monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
) -> None:
    rows, results = shipped_run
    (row,) = [r for r in rows if r["experiment"] == "deluca_siciliano_eq8"
              and r["check"] == "delta_des_11"]
    # The paper's printed −0.15 m beside our δ_eq of eq. 9, −0.1659 m.
    assert row["paper"] == -0.15 and row["ours"] == pytest.approx(-0.1659, abs=1e-4)
    assert row["status"] == "contradicts"
    assert row["note"] == "paper-notes.md#ds-static-deflection"
    v.write_report([row], results, tmp_path / "r.md", tmp_path / "r.json", plots=False)
    text = (tmp_path / "r.md").read_text()
    assert "contradicts ([why](paper-notes.md#ds-static-deflection))" in text
    assert "0 pass, 0 fail, 1 contradicts the paper" in text
    assert json.loads((tmp_path / "r.json").read_text())[0]["status"] == "contradicts"
    # Should the model come to agree with the paper, the row fails until the file is updated.
    c = check("deluca_siciliano_eq8", "delta_des_11")
    stale = moved(c, contexts, -0.15, monkeypatch)
    assert stale["status"] == "fail" and "declared `contradicts`" in stale["reason"]


def test_every_contradicts_row_has_its_reason_in_the_paper_notes(
    shipped_run: Tuple[List[Dict[str, Any]], Dict[str, flexarm.Result]]
) -> None:
    rows, _ = shipped_run
    anchors = set(re.findall(r'<a id="([^"]+)"></a>', NOTES.read_text(encoding="utf-8")))
    contradicts = [r for r in rows if r["status"] == "contradicts"]
    assert contradicts
    for r in contradicts:
        assert r["expect"] == "contradicts"
        assert r["note"].split("#", 1)[1] in anchors, r["note"]
    # ... and no fail hides behind an explanation: a failing row never expects contradicts,
    # unless it stopped contradicting.
    for r in rows:
        if r["status"] == "fail" and r["expect"] == "contradicts":
            assert "declared `contradicts`" in r["reason"]


def test_the_paper_column_holds_only_the_papers_numbers(
    shipped_run: Tuple[List[Dict[str, Any]], Dict[str, flexarm.Result]]
) -> None:
    rows, _ = shipped_run
    by = {(r["experiment"], r["check"]): r for r in rows}
    # Our own eq. 8 peak torque is not the paper's: eq. 30 is compared with it as a ratio.
    assert all(r["paper"] != pytest.approx(20.66, abs=0.01) for r in rows if r["paper"])
    eq30 = by[("deluca_siciliano_eq30", "initial_effort")]
    assert eq30["paper"] is None and eq30["relative_to"] == "deluca_siciliano_eq8"
    # The nested loops are held to a ratio of the joint PD, not to 1.23e-3 rad (PD / 10).
    nested = by[("feliu_nested_loops", "friction_eliminated")]
    assert nested["paper"] is None and nested["tolerance_spec"] == {"le": [0.1]}
    # The ∞-norm 0.447 is compared with our ∞-norm over the run, not the max after 3 s.
    inf = by[("taghirad_khosravi_robust_worst_case_stretched_time", "inf_norm")]
    assert inf["paper"] == 0.447 and inf["params"] == {"t0": 0.0, "t1": 10.0,
                                                       "open_end": True}
    assert inf["ours"] == pytest.approx(1.277, abs=1e-3) and inf["status"] == "contradicts"
    # The joint PD is held to its dead band as stated, 0.01714 rad.
    pd = by[("feliu_joint_pd", "friction_dead_band")]
    assert pd["tolerance_spec"] == {"le": [0.01714]} and pd["tolerance"] == "≤ 0.01714 rad"


def test_delta_is_compared_with_the_equilibrium_not_the_last_sample(
    contexts: Dict[str, v.Context]
) -> None:
    """δ_eq (model potential minimum at θ_des) is an equilibrium of the eq. 8 loop: started
    there at rest the arm does not move; the run's last sample is not it."""
    ctx = contexts["deluca_siciliano_eq8"]
    d_eq = v.equilibrium_deflection(ctx)
    # The paper notes' −K⁻¹ g_δ(θ_des) (tests/flexible_link_model.rs).
    assert d_eq == pytest.approx([-0.16590, -0.0060799, -0.0056170, -0.000075850], rel=1e-4)
    s = {k: val for k, val in copy.deepcopy(dict(ctx.scenario)).items() if k != "validation"}
    s["duration_s"] = 0.5
    s["initial_state"] = {"q": [*s["reference"]["position"], *d_eq], "qd": [0.0] * 6}
    still = flexarm.simulate(s)
    assert np.abs(still.q[:, 2:] - d_eq).max() < 1e-9
    assert np.abs(still.error).max() < 1e-9
    last = ctx.result.q[-1, 2:]
    assert np.abs(last - d_eq).max() > 1e-6  # the 6 s run has not fully settled


def test_the_tables_are_strict() -> None:
    base = flexarm.load_scenario(REPO / "scenarios" / "feliu_joint_pd.toml")

    def with_check(**changes: Any) -> Dict[str, Any]:
        s = copy.deepcopy(base)
        entry = s["validation"]["checks"][0]
        for key, value in changes.items():
            if value is None:
                entry.pop(key, None)
            else:
                entry[key] = value
        return s

    bad = [
        (with_check(tolerence={"le": 1.0}), "unknown keys ['tolerence']"),
        (with_check(measure="max_error"), "unknown measure 'max_error'"),
        (with_check(params={"t_start": 1.0}), "not ['t_start']"),
        (with_check(tolerance={"at_most": 1.0}), "unknown tolerance kind 'at_most'"),
        (with_check(tolerance={"le": 1.0, "ge": 0.0}), "exactly one"),
        (with_check(tolerance={"between": [2.0, 1.0]}), "lo <= hi"),
        (with_check(tolerance={"abs": 0.1}), "give `paper`"),
        (with_check(tolerance={"le": math.inf}), "must be finite"),
        (with_check(paper="0.15"), "paper must be the paper's number"),
        (with_check(expect="contradicts"), "needs note"),
        (with_check(expect="contradicts", note="see notes", tolerance={"le": 1.0}),
         "needs note"),
        (with_check(expect="contradicts", tolerance=None, note="paper-notes.md#x"),
         "needs the tolerance"),
        (with_check(expect="pass"), "expect must be"),
        (with_check(id=None), "`id` is required"),
    ]
    for scenario, message in bad:
        with pytest.raises(v.ValidationSpecError) as e:
            v.checks_for(scenario, "feliu_joint_pd")
        assert message in str(e.value) and "feliu_joint_pd" in str(e.value)
    s = copy.deepcopy(base)
    s["validation"]["source"] = "feliu_rattan"
    with pytest.raises(v.ValidationSpecError, match="source must be one of"):
        v.checks_for(s, "x")


def test_every_shipped_scenario_carries_its_checks() -> None:
    names = {p.stem for p in shipped()}
    for p in shipped():
        source, checks = v.checks_for(flexarm.load_scenario(p), p.stem)
        assert source in v.SOURCES and checks, p.stem
        for c in checks:
            assert c.relative_to is None or c.relative_to in names, (p.stem, c.id)
    # The table is the file's last one, so the lines above it (hashed by the Rust test
    # tests/shipped_hashes.rs through their results) are untouched by it.
    for p in shipped():
        text = p.read_text(encoding="utf-8")
        tail = text[text.index("\n[validation]"):]
        assert re.findall(r"^\[(?!\[)([^\]]+)\]", tail, flags=re.M) == ["validation"], p.stem
        assert all(h.startswith("validation.") for h in
                   re.findall(r"^\[\[([^\]]+)\]\]", tail, flags=re.M)), p.stem


def test_checks_follow_the_file_not_its_name(tmp_path: Path) -> None:
    """Renamed, a scenario keeps its checks (no file-name matching); a ratio whose other
    experiment is missing fails and says why."""
    shutil.copy(REPO / "scenarios" / "deluca_siciliano_eq30.toml", tmp_path / "renamed.toml")
    rows, _ = v.run_validation(tmp_path)
    assert [r["check"] for r in rows] == ["joint_settling", "deflection_settling",
                                         "initial_effort"]
    assert all(r["experiment"] == "renamed" for r in rows)
    assert [r["status"] for r in rows[:2]] == ["contradicts", "pass"]
    assert rows[2]["status"] == "fail" and "deluca_siciliano_eq8" in rows[2]["reason"]


def strip_validation(path: Path, target: Path, extra: str = "") -> None:
    text = path.read_text(encoding="utf-8")
    marker = text.index("\n# ------------------------------------------------------------")
    target.write_text(text[:marker + 1] + extra, encoding="utf-8")


def test_the_command_fails_exactly_when_a_row_fails(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    good, bad, none = (tmp_path / d for d in ("good", "bad", "none"))
    for d in (good, bad, none):
        d.mkdir()
    src = REPO / "scenarios" / "feliu_joint_pd.toml"
    shutil.copy(src, good / "feliu_joint_pd.toml")
    # The same measure with a bound the run cannot meet.
    strip_validation(src, bad / "feliu_joint_pd.toml", extra=(
        '[validation]\nsource = "feliu"\n\n[[validation.checks]]\nid = "too_tight"\n'
        'quantity = "steady tip error"\nmeasure = "max_abs_error"\nparams = { t0 = 4.5 }\n'
        'unit = "rad"\ntolerance = { le = 1e-6 }\n'))
    strip_validation(src, none / "feliu_joint_pd.toml")
    assert main(["validate", "--dir", str(good), "--no-plots", "--json",
                 str(tmp_path / "g.json")]) == 0
    assert "1 pass, 0 fail" in capsys.readouterr().out
    assert main(["validate", "--dir", str(bad), "--no-plots", "--report",
                 str(tmp_path / "b.md")]) == 1
    assert "0 pass, 1 fail" in capsys.readouterr().out
    assert "**FAIL** (outside the tolerance)" in (tmp_path / "b.md").read_text()
    # No table: one reported row, nothing passes, nothing fails.
    assert main(["validate", "--dir", str(none), "--no-plots"]) == 0
    assert "0 pass, 0 fail, 0 contradicts the paper, 1 reported" in capsys.readouterr().out
    # A table that cannot be evaluated is an error, not a silent `reported`.
    (bad / "feliu_joint_pd.toml").write_text(
        (bad / "feliu_joint_pd.toml").read_text().replace("tolerance =", "tolerence ="))
    assert main(["validate", "--dir", str(bad), "--no-plots"]) == 2
    assert "unknown keys ['tolerence']" in capsys.readouterr().err


def table_lines(text: str) -> Iterator[str]:
    return (line for line in text.splitlines() if line.startswith("| "))


def test_docs_validation_is_the_report_of_the_shipped_files(
    shipped_run: Tuple[List[Dict[str, Any]], Dict[str, flexarm.Result]], tmp_path: Path
) -> None:
    """docs/validation.md was generated from the files as they are (regenerate with
    `python -m flexarm validate --report docs/validation.md --json /tmp/validation.json`)."""
    rows, results = shipped_run
    v.write_report(rows, results, tmp_path / "validation.md", None, plots=False)
    fresh = (tmp_path / "validation.md").read_text(encoding="utf-8")
    docs = (REPO / "docs" / "validation.md").read_text(encoding="utf-8")
    assert list(table_lines(docs)) == list(table_lines(fresh))
    assert f"**{v.summary_line(rows)}**" in docs
