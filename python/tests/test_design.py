"""flexarm.design: LQR and pole placement on the linearized arm, exported as a scenario and as
Rust constants (issue 13)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import flexarm
from flexarm import ScenarioError

scipy = pytest.importorskip("scipy")

POSE = {"q": [-math.pi / 4, 0.0]}          # eq. 8's set point
Q = np.diag([1e3] * 2 + [1e4] * 4 + [1.0] * 6)


@pytest.fixture(scope="module")
def plant() -> flexarm.LinearModel:
    return flexarm.linearize("deluca_siciliano_eq8", at=POSE)


def test_discrete_lqr_solves_its_riccati_equation_and_places_stable_poles(
        plant: flexarm.LinearModel) -> None:
    d = flexarm.design.lqr(plant, Q, np.eye(2), dt=1e-3)
    assert d.relative_residual < 1e-9
    assert d.gain.shape == (2, 12) and d.dt == 1e-3
    assert np.all(np.abs(d.poles) < 1.0)
    # A heavier angle weight gives a faster (smaller |z|) slowest pole.
    heavier = flexarm.design.lqr(plant, Q * np.diag([10.0] * 2 + [1.0] * 10), np.eye(2), dt=1e-3)
    assert np.max(np.abs(heavier.poles)) < np.max(np.abs(d.poles))


def test_continuous_lqr_residual_and_stability(plant: flexarm.LinearModel) -> None:
    d = flexarm.design.lqr(plant, Q, np.eye(2))
    assert d.dt is None and d.relative_residual < 1e-9
    assert np.all(d.poles.real < 0)


def test_the_exported_scenario_has_the_designed_poles(plant: flexarm.LinearModel) -> None:
    d = flexarm.design.lqr(plant, Q, np.eye(2), dt=1e-3)
    scenario = d.to_scenario("deluca_siciliano_eq8")
    assert scenario["controller"]["kind"] == "state_feedback"
    closed = flexarm.linearize(scenario, at="final", closed_loop=True, outputs=[])
    found = np.sort_complex(closed.poles())
    want = np.sort_complex(d.poles)
    assert found.shape == want.shape
    assert np.max(np.abs(found - want)) < 1e-8
    r = flexarm.simulate(scenario)
    assert not r.diverged
    assert np.max(np.abs(r.q[-1] - plant.operating_point.q)) < 1e-4


def test_pole_placement_puts_the_poles_where_asked(plant: flexarm.LinearModel) -> None:
    discrete = plant.discretize(1e-3)
    want = np.exp(1e-3 * np.array([-4.0, -4.5, -5.0, -5.5, -30, -31, -32, -33,
                                   -60, -61, -200, -201], dtype=complex))
    d = flexarm.design.place(discrete, want)
    assert np.max(np.abs(np.sort_complex(d.poles) - np.sort_complex(want))) < 1e-6


def test_rust_constants_carry_the_gain(plant: flexarm.LinearModel) -> None:
    d = flexarm.design.lqr(plant, Q, np.eye(2), dt=1e-3)
    text = d.to_rust("ARM")
    assert "pub const ARM_GAIN: [[f32; 12]; 2]" in text
    rows = re.findall(r"^    \[(.*)\],$", text, re.M)
    assert len(rows) == 2
    back = np.array([[float(v) for v in row.split(",")] for row in rows])
    assert np.array_equal(back, d.gain)   # 17 significant digits round-trip exactly
    with pytest.raises(ScenarioError) as e:
        d.to_rust(scalar="f16")
    assert e.value.path == "design.to_rust.scalar"


def test_bad_weights_name_the_field(plant: flexarm.LinearModel) -> None:
    with pytest.raises(ScenarioError) as e:
        flexarm.design.lqr(plant, np.eye(3), np.eye(2), dt=1e-3)
    assert e.value.path == "design.Q"
    with pytest.raises(ScenarioError) as e:
        flexarm.design.lqr(plant, Q, np.eye(3), dt=1e-3)
    assert e.value.path == "design.R"
