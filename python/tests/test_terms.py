"""``Result.terms``: what each part of a law did, recorded per sample."""

from __future__ import annotations

import numpy as np

import flexarm


def test_deluca_siciliano_terms_add_up_to_the_command() -> None:
    r = flexarm.simulate("deluca_siciliano_eq8")
    terms = r.terms
    assert {"unsaturated", "proportional", "derivative", "gravity"} <= set(terms)
    for name in ("unsaturated", "proportional", "derivative", "gravity"):
        assert terms[name].shape == r.u.shape, name
    total = terms["proportional"] + terms["derivative"] + terms["gravity"]
    # Eq. 8: u = K_P (θ_des − θ) − K_D θ̇ + g(θ_des, δ_des); no actuator limit in this scenario.
    np.testing.assert_allclose(total, terms["unsaturated"], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(terms["unsaturated"], r.u)
    # The feedforward is constant (eq. 8) and the proportional term starts at K_P · 45°.
    assert np.ptp(terms["gravity"], axis=0).max() == 0.0
    np.testing.assert_allclose(terms["proportional"][0], [18.0 * np.pi / 4, 0.0], atol=1e-12)


def test_a_saturated_law_records_the_command_before_the_limit() -> None:
    r = flexarm.simulate("taghirad_khosravi_two_link_composite")
    before = r.terms["unsaturated"]
    assert np.abs(r.u).max() <= 100.0
    clipped = np.abs(before) > 100.0
    # The scenario's ±100 N m limit is active at the start (the paper's torque clip), and the
    # applied torque is the command clipped there and equal to it elsewhere.
    assert clipped.any()
    np.testing.assert_array_equal(r.u[clipped], np.clip(before, -100.0, 100.0)[clipped])
    np.testing.assert_array_equal(r.u[~clipped], before[~clipped])
    assert {"rigid", "fast", "eta"} <= set(r.terms)
