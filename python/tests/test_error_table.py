"""The error table of ``docs/scenarios.md``, rule by rule, through Python.

The test reads the table itself: every example path it lists must have a case below under its
rule, every case must be listed, and each case must raise ``flexarm.ScenarioError`` whose
``path`` is exactly the listed one. A path the Rust side builds from a core's field name (the
constructors' ``ParamError``, placed by each plant family's table) is covered the same way, so
renaming a field in a core without updating its family fails here, not silently in a user's
error message.
"""

from __future__ import annotations

import copy
import math
import re
from pathlib import Path
from typing import Any, Callable, Dict, List, Tuple

import pytest

import flexarm

DOC = Path(__file__).resolve().parents[2] / "docs" / "scenarios.md"

Scenario = Dict[str, Any]
Mutation = Callable[[Scenario], None]


def set_(keys: Tuple[Any, ...], value: Any) -> Mutation:
    def apply(s: Scenario) -> None:
        node: Any = s
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = copy.deepcopy(value)
    return apply


def delete(keys: Tuple[Any, ...]) -> Mutation:
    def apply(s: Scenario) -> None:
        node: Any = s
        for k in keys[:-1]:
            node = node[k]
        del node[keys[-1]]
    return apply


def both(*mutations: Mutation) -> Mutation:
    def apply(s: Scenario) -> None:
        for m in mutations:
            m(s)
    return apply


DS = "deluca_siciliano_eq8"
CCY = "cheong_chung_youm_regulation_eps05"
REG = "deluca_lanari_ulivi_direct"
SPONG = "taghirad_khosravi_spong_nominal"
RIGID_PID = "taghirad_khosravi_rigid_pid"
RIGID_CT = "taghirad_khosravi_rigid_computed_torque"
TWO_LINK = "taghirad_khosravi_two_link_composite"
FELIU = "feliu_nested_loops"
DS_EST = "deluca_siciliano_eq8_estimated"
CCY_EST = "cheong_chung_youm_regulation_estimated"
LQR = "shaping_feliu_lqr"
SPIN = "spin_up_stiffened_4"

# The links of the `de_luca_siciliano` and `feliu_light_arm` presets, written out.
DS_LINK = {"length_m": 0.5, "density_kg_m": 1.0, "mass_kg": 0.5, "com_m": 0.25,
           "inertia_kg_m2": 0.5 * 0.5**2 / 3.0, "flexural_rigidity_nm2": 10.0,
           "hub_mass_kg": 1.0, "hub_inertia_kg_m2": 0.1}
FELIU_LINK = {"length_m": 1.0, "density_kg_m": 0.1, "mass_kg": 0.1, "com_m": 0.5,
              "inertia_kg_m2": 0.1 / 3.0, "flexural_rigidity_nm2": 6.5,
              "hub_mass_kg": 0.0, "hub_inertia_kg_m2": 0.1}
JOINT = {"stiffness_nm_per_rad": 100.0, "motor_inertia_kg_m2": 1.0}

# rule (the table's first column without its remarks in parentheses) -> path -> (base, mutation)
CASES: Dict[str, Dict[str, Tuple[str, Mutation]]] = {
    "unknown kind, preset or option": {
        "plant.kind": (DS, set_(("plant", "kind"), "banana_arm")),
        "controller.kind": (DS, set_(("controller", "kind"), "magic")),
        "reference.kind": (DS, set_(("reference", "kind"), "zigzag")),
        "plant.preset": (DS, set_(("plant", "preset"), "no_such_arm")),
        "controller.model.preset": (DS, set_(("controller", "model"),
                                             {"kind": "flexible_arm", "preset": "nope"})),
        "controller.fast_gain_reading": (SPONG, set_(("controller", "fast_gain_reading"),
                                                     "sideways")),
        "controller.slow_law": (RIGID_PID, set_(("controller", "slow_law"), "fuzzy")),
    },
    "controller kind not for this plant / link count": {
        "controller.kind": (REG, set_(("controller",),
                                      {"kind": "deluca_siciliano", "kp": [1.0], "kd": [1.0]})),
        "plant.links": (CCY, set_(("plant",), {"kind": "flexible_arm",
                                               "preset": "feliu_light_arm"})),
    },
    "missing field": {
        "control_rate_hz": (DS, delete(("control_rate_hz",))),
        "controller.kp": (DS, delete(("controller", "kp"))),
        "plant.links": (DS, set_(("plant",), {"kind": "flexible_arm"})),
        "plant.com_distance_m": (SPONG, set_(("plant",), {"kind": "single_link_elastic_joint",
                                                          "mass_kg": 2.0})),
        "controller.fast_gain_reading": (SPONG, delete(("controller", "fast_gain_reading"))),
        "controller.ki": (RIGID_PID, delete(("controller", "ki"))),
        "controller.pose": (LQR, delete(("controller", "pose"))),
    },
    "unknown field": {
        "controller.ki": (RIGID_CT, set_(("controller", "ki"), [1.0])),
        "plant.joints[0].gear_ratio": (TWO_LINK, set_(("plant", "joints"),
                                                      [{**JOINT, "gear_ratio": 2.0}, JOINT])),
    },
    "wrong type": {
        "controller.kp[1]": (DS, set_(("controller", "kp"), [18.0, "eighteen"])),
    },
    "non-physical value": {
        "plant.links[1].length_m": (DS, set_(("plant", "links"),
                                             [DS_LINK, {**DS_LINK, "length_m": -0.5}])),
        "controller.epsilon": (CCY, set_(("controller", "epsilon"), -1.0)),
        "controller.poles[0]": (REG, set_(("controller", "poles"), [[5.0, 30.0], [-30.0, 25.0]])),
        "plant.mass_kg": (SPONG, set_(("plant", "mass_kg"), -2.0)),
        "plant.stiffness_nm_per_rad": (SPONG, set_(("plant", "stiffness_nm_per_rad"), -1.0)),
        "plant.joints[1].stiffness_nm_per_rad": (
            TWO_LINK, set_(("plant", "joints"), [JOINT, {**JOINT, "stiffness_nm_per_rad": -1.0}])),
        "controller.fast_kv[0]": (SPONG, set_(("controller", "fast_kv"), [-1.0])),
        "reference.time_constant_2_s": (TWO_LINK, set_(("reference", "time_constant_2_s"), -1.0)),
        "controller.gain.lqr.r[0]": (LQR, set_(("controller", "gain", "lqr", "r"), [0.0])),
    },
    "a law's parameter taken from the plant model": {
        "plant.links[0].hub_inertia_kg_m2": (FELIU, set_(("plant", "links"),
                                                         [{**FELIU_LINK,
                                                           "hub_inertia_kg_m2": 0.0}])),
        "plant.gravity_m_s2": (REG, set_(("plant", "gravity_m_s2"), 9.81)),
        "controller.model.gravity_m_s2": (REG, set_(("controller", "model"),
                                                    {"kind": "two_segment",
                                                     "preset": "de_luca_lanari_ulivi",
                                                     "gravity_m_s2": 9.81})),
        "controller.outer.damping_ratio": (FELIU, set_(("controller", "outer", "damping_ratio"),
                                                       -0.7)),
        "plant.damping.ratio": (DS, set_(("plant", "damping"), {"ratio": -0.1})),
    },
    "non-finite value: TOML `nan`/`inf`, a JSON/Python `null`/NaN/None, NaN in a Rust-built scenario": {
        "controller.kp[0]": (DS, set_(("controller", "kp"), [math.nan, 18.0])),
    },
    "rate outside 1 Hz – 100 kHz": {
        "control_rate_hz": (DS, set_(("control_rate_hz",), 0.5)),
    },
    "duration ≤ 0, or shorter than one control period": {
        "duration_s": (DS, set_(("duration_s",), -1.0)),
    },
    "vector length ≠ what the plant/law needs": {
        "initial_state.q": (DS, set_(("initial_state", "q"), [0.0])),
        "controller.kd": (DS, set_(("controller", "kd"), [1.0])),
        "reference.position": (DS, set_(("reference", "position"), [0.0])),
        "actuator.torque_limit_nm": (DS, set_(("actuator",), {"torque_limit_nm": [1.0]})),
        "plant.links": (TWO_LINK, set_(("plant", "links"),
                                       [{"mass_kg": 1.0, "length_m": 1.0, "com_distance_m": 0.5,
                                         "inertia_kg_m2": 1.0}])),
        "controller.fast_kp": (TWO_LINK, set_(("controller", "fast_kp"), [1.0])),
        "reference.weight_1": (TWO_LINK, set_(("reference", "weight_1"), [1.0])),
        "controller.gain.lqr.q": (LQR, set_(("controller", "gain", "lqr", "q"), [1.0, 1.0])),
    },
    "more than `MAX_SAMPLES` = 1 000 000 samples": {
        "duration_s": (DS, set_(("duration_s",), 2000.0)),
    },
    "sub-steps outside 1 ..= `MAX_SUBSTEPS` = 10 000": {
        "substeps": (DS, set_(("substeps",), 0)),
    },
    "unknown sensor channel, σ < 0, quantization step ≤ 0": {
        "sensors.noise_std.tip_position_m": (DS, set_(("sensors",),
                                                      {"noise_std": {"tip_position_m": 0.1}})),
    },
    "controller model of another kind / link count": {
        "controller.model.kind": (DS, set_(("controller", "model"),
                                           {"kind": "two_segment",
                                            "preset": "de_luca_lanari_ulivi"})),
        "controller.model.links": (DS, set_(("controller", "model"),
                                            {"kind": "flexible_arm",
                                             "preset": "feliu_light_arm"})),
    },
    "joint friction model": {
        "plant.joint_friction[0].velocity_scale_rad_s": (
            FELIU, set_(("plant", "joint_friction"),
                        [{"model": "stick_slip", "coulomb_nm": 0.4,
                          "velocity_scale_rad_s": 0.001}])),
        "plant.joint_friction[0].breakaway_nm": (
            FELIU, set_(("plant", "joint_friction"),
                        [{"coulomb_nm": 0.4, "velocity_scale_rad_s": 0.001,
                          "breakaway_nm": 0.5}])),
    },
    "modes per link or stiffening outside what is built": {
        "plant.modes_per_link": (FELIU, set_(("plant", "modes_per_link"), 7)),
        "plant.stiffening": (FELIU, set_(("plant", "stiffening"), "gyroscopic")),
    },
    "prescribed motion and the spin-up reference": {
        "initial_state.q[0]": (SPIN, set_(("initial_state",), {"q": [0.1] + [0.0] * 5})),
        "initial_state.qd[0]": (SPIN, set_(("initial_state",), {"qd": [1.0] + [0.0] * 5})),
        "disturbance": (SPIN, set_(("disturbance",),
                                   {"signals": [{"kind": "constant", "value": 1.0}]})),
        "actuator": (SPIN, set_(("actuator",), {"torque_limit_nm": [10.0]})),
        "plant.joint_friction[0].model": (
            SPIN, set_(("plant", "joint_friction"), [{"model": "stick_slip", "coulomb_nm": 0.1}])),
        "reference.omega_rad_s[0]": (SPIN, set_(("reference", "omega_rad_s"), [math.inf])),
        "reference.ramp_s": (SPIN, set_(("reference", "ramp_s"), 0.0)),
    },
    "estimator": {
        "estimator.sensors[0].joint": (DS_EST, set_(("estimator", "sensors", 0, "joint"), 2)),
        "estimator.sensors[2].x_m": (DS_EST, set_(("estimator", "sensors", 2, "x_m"), 0.9)),
        "estimator.sensors[3].half_thickness_m": (
            DS_EST, set_(("estimator", "sensors", 3, "half_thickness_m"), 0.0)),
        "estimator.sensors[0].counts_per_rev": (
            DS_EST, set_(("estimator", "sensors", 0, "counts_per_rev"), 0)),
        "estimator.sensors[2].noise_std": (
            DS_EST, set_(("estimator", "sensors", 2, "noise_std"), 0.0)),
        "estimator.process_accel_std": (DS_EST, set_(("estimator", "process_accel_std"), -1.0)),
        "estimator.at": (DS_EST, set_(("estimator", "at"), "nowhere")),
        "estimator.sensors[1].axis": (DS_EST, set_(
            ("estimator", "sensors", 1),
            {"kind": "accelerometer", "axis": "up", "noise_std": 0.01})),
        "estimator.sensors[1].kind": (DS_EST, set_(
            ("estimator", "sensors", 1), {"kind": "gyroscope", "noise_std": 0.01})),
        "estimator.sensors": (CCY_EST, set_(("estimator", "sensors"), [
            {"kind": "tachometer", "joint": 0, "noise_std": 1e-3},
            {"kind": "tachometer", "joint": 1, "noise_std": 1e-3},
            {"kind": "strain_gauge", "link": 0, "x_m": 0.05, "half_thickness_m": 1e-3,
             "noise_std": 1e-6},
            {"kind": "strain_gauge", "link": 1, "x_m": 0.05, "half_thickness_m": 1e-3,
             "noise_std": 1e-6}])),
        "sensors": (DS_EST, set_(("sensors",), {"noise_std": {"theta_rad": 0.1}})),
    },
    "estimator poles and torque bias": {
        "estimator.poles": (DS_EST, set_(("estimator", "poles"), [1.0])),
        "estimator.poles[1][1]": (DS_EST, both(
            set_(("estimator", "kind"), "luenberger"), delete(("estimator", "process_accel_std")),
            set_(("estimator", "poles"), [[4.0, 0.7], [5.0, 0.0]]))),
        "estimator.poles.speedup": (DS_EST, both(
            set_(("estimator", "kind"), "luenberger"), delete(("estimator", "process_accel_std")),
            set_(("estimator", "poles"), {"speedup": -1.0}))),
        "estimator.torque_bias": (DS_EST, set_(("estimator", "torque_bias"), True)),
        "estimator.torque_bias_drift_nm_s": (
            DS_EST, set_(("estimator", "torque_bias_drift_nm_s"), 1.0)),
    },
}

PATH = re.compile(r"^[a-z_0-9]+(\.[a-z_0-9]+|\[\d+\])*$")


def rule_key(cell: str) -> str:
    """The rule's name: the first column without its parenthesized remarks."""
    return re.sub(r"\s*\([^)]*\)", "", cell).strip()


def table() -> List[Tuple[str, List[str]]]:
    """(rule, example paths) of every row of the error table."""
    text = DOC.read_text(encoding="utf-8")
    start = text.index("| rule | example path |")
    rows = []
    for line in text[start:].splitlines()[2:]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        # The example paths, without the remarks in parentheses (`(no preset)`, the kind a
        # length rule applies to).
        examples = re.sub(r"\s*\([^)]*\)", "", cells[1])
        paths = [p for p in re.findall(r"`([^`]+)`", examples) if PATH.match(p)]
        rows.append((rule_key(cells[0]), paths))
    return rows


def test_the_table_and_the_cases_name_the_same_rules_and_paths() -> None:
    rows = table()
    assert len(rows) >= 15, rows
    listed = {(rule, path) for rule, paths in rows for path in paths}
    cased = {(rule, path) for rule, cases in CASES.items() for path in cases}
    assert listed - cased == set(), f"table paths without a case: {sorted(listed - cased)}"
    assert cased - listed == set(), f"cases not in the table: {sorted(cased - listed)}"


@pytest.mark.parametrize(
    "rule,path", [(rule, path) for rule, cases in CASES.items() for path in cases],
    ids=lambda x: x if isinstance(x, str) else "")
def test_each_rule_reaches_python_with_its_path(rule: str, path: str) -> None:
    base, mutate = CASES[rule][path]
    scenario = flexarm.load_scenario(base)
    scenario.pop("validation", None)
    # The unmutated base runs (shortened): the error below comes from the mutation alone.
    short = copy.deepcopy(scenario)
    short["duration_s"] = 0.01
    assert not flexarm.simulate(short).diverged
    mutate(scenario)
    with pytest.raises(flexarm.ScenarioError) as raised:
        flexarm.simulate(scenario)
    assert raised.value.path == path, f"{rule}: {raised.value}"
