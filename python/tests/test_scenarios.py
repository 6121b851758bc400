"""Every shipped scenario runs from Python and equals the Rust CLI's result bit for bit;
the same scenario twice gives identical arrays; every input form gives the same result."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict

import numpy as np
import pytest

import flexarm

from conftest import ids, run_cli, shipped

ARRAYS = ("t", "q", "qd", "u", "tip", "reference", "error", "energy")


def as_array(value: Any) -> np.ndarray:
    """A CLI JSON field (a list, or a row-major ``{columns, data}`` table) as numpy."""
    if isinstance(value, dict):
        data = np.asarray(value["data"], dtype=np.float64)
        columns = int(value["columns"])
        return data.reshape(-1, columns) if columns else data.reshape(0, 0)
    return np.asarray(value, dtype=np.float64)


def assert_bit_identical(a: np.ndarray, b: np.ndarray, what: str) -> None:
    assert a.shape == b.shape, f"{what}: shape {a.shape} != {b.shape}"
    assert a.tobytes() == b.tobytes(), f"{what}: values differ (max |Δ| {np.nanmax(abs(a - b))})"


@pytest.mark.parametrize("path", shipped(), ids=ids(shipped()))
def test_python_equals_rust_cli_bit_for_bit(path: Path, cli: Path, tmp_path: Path) -> None:
    ours = flexarm.simulate(path)
    theirs = run_cli(cli, path, tmp_path / "cli.json")
    for key in ARRAYS:
        assert_bit_identical(getattr(ours, key), as_array(theirs[key]), key)
    assert ours.coordinate_names == theirs["coordinate_names"]
    assert ours.diverged == theirs["diverged"]
    assert ours.diverged_at == theirs["diverged_at"]
    for name, value in ours.metrics.to_dict().items():
        assert value == theirs["metrics"][name], name


@pytest.mark.parametrize("path", shipped(), ids=ids(shipped()))
def test_shipped_scenario_shapes_and_finite(path: Path) -> None:
    r = flexarm.simulate(path)
    n = len(r.t)
    assert n > 0
    assert r.t.ndim == 1 and r.energy.shape == (n,)
    for key in ("q", "qd", "u", "tip", "reference", "error"):
        array = getattr(r, key)
        assert array.ndim == 2 and array.shape[0] == n, key
        assert np.isfinite(array).all(), key
    assert r.q.shape == r.qd.shape
    assert r.q.shape[1] == len(r.coordinate_names)
    assert r.tip.shape == r.reference.shape == r.error.shape
    assert np.all(np.diff(r.t) > 0)
    assert r.q.dtype == np.float64 and r.q.flags.c_contiguous


def test_same_scenario_twice_identical_arrays(base_scenario: Dict[str, Any]) -> None:
    a = flexarm.simulate(base_scenario)
    b = flexarm.simulate(base_scenario)
    for key in ARRAYS:
        assert_bit_identical(getattr(a, key), getattr(b, key), key)
    assert a.metrics == b.metrics


@pytest.mark.parametrize("path", shipped()[:1], ids=ids(shipped()[:1]))
def test_every_input_form_gives_the_same_result(path: Path, tmp_path: Path) -> None:
    import json

    by_path = flexarm.simulate(path)
    by_str_path = flexarm.simulate(str(path))
    by_toml_text = flexarm.simulate(flexarm.from_toml(path.read_text()))
    as_dict = flexarm.load_scenario(path)
    by_dict = flexarm.simulate(as_dict)
    json_file = tmp_path / "s.json"
    json_file.write_text(json.dumps(as_dict))
    by_json_file = flexarm.simulate(json_file)
    by_json_text = flexarm.simulate(flexarm.from_json(json.dumps(as_dict)))
    for other in (by_str_path, by_toml_text, by_dict, by_json_file, by_json_text):
        for key in ARRAYS:
            assert_bit_identical(getattr(by_path, key), getattr(other, key), key)


def test_numpy_arrays_accepted_in_dicts(base_scenario: Dict[str, Any]) -> None:
    def to_arrays(v: Any) -> Any:
        if isinstance(v, dict):
            return {k: to_arrays(x) for k, x in v.items()}
        if isinstance(v, list) and v and all(isinstance(x, float) for x in v):
            return np.asarray(v)
        return v

    a = flexarm.simulate(base_scenario)
    b = flexarm.simulate(to_arrays(base_scenario))
    assert_bit_identical(a.q, b.q, "q")


def test_save_npz_and_csv(base_scenario: Dict[str, Any], tmp_path: Path) -> None:
    r = flexarm.simulate(base_scenario)
    npz = r.save(tmp_path / "r.npz")
    with np.load(npz) as data:
        for key in ARRAYS:
            assert_bit_identical(data[key], getattr(r, key), key)
        assert list(data["coordinate_names"]) == r.coordinate_names
    csv = r.save(tmp_path / "r.csv")
    header = csv.read_text().splitlines()[0].split(",")
    table = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
    assert header[0] == "t" and header[-1] == "energy"
    assert table.shape == (len(r.t), len(header))
    assert_bit_identical(table[:, 0], r.t, "t (csv, %.17g round-trips)")
    assert_bit_identical(table[:, 1:1 + r.q.shape[1]], r.q, "q (csv)")
    with pytest.raises(ValueError):
        r.save(tmp_path / "r.xlsx")


def test_result_arrays_are_read_only(base_scenario: Dict[str, Any]) -> None:
    r = flexarm.simulate(base_scenario)
    with pytest.raises(ValueError):
        r.q[0, 0] = 1.0


def test_implicit_friction_integrator_from_python() -> None:
    # The Feliu joint PD with `integrator = "imex_friction"` at its 8 sub-steps follows the RK4
    # run to within the sub-step convergence tolerance (both converged), and differs from it
    # (a different method, not a relabelled RK4).
    rk4 = flexarm.simulate("feliu_joint_pd")
    s = flexarm.load_scenario("feliu_joint_pd")
    s["integrator"] = "imex_friction"
    imex = flexarm.simulate(s)
    dq = float(np.max(np.abs(imex.q - rk4.q)))
    assert 0.0 < dq < 1e-6, dq
    # Too stiff for its fixed Newton count: one sub-step with v_s = 1e-5 rad/s.
    s["substeps"] = 1
    s["plant"]["joint_friction"][0]["velocity_scale_rad_s"] = 1e-5
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.simulate(s)
    assert e.value.path == "integrator" and "velocity_scale_rad_s" in str(e.value)
