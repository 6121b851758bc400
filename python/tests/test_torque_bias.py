"""The torque-bias estimate through Python (``estimator.torque_bias``, docs/estimation.md):
``Result.estimate_torque_bias`` is there for a run that estimates it, one column per joint and
a row per sample, and ``None`` otherwise; while the joint slides, the bias is the joint
friction's torque with its sign (the Rust side, ``tests/luenberger_and_torque_bias.rs``,
bounds how closely)."""

from __future__ import annotations

import numpy as np

import flexarm


def test_the_estimated_bias_is_recorded_per_joint_and_sample() -> None:
    r = flexarm.simulate("feliu_joint_pd_estimated")
    assert r.estimate_torque_bias is not None
    assert r.estimate_torque_bias.shape == (len(r.t), 1)
    assert not r.estimate_torque_bias.flags.writeable
    # The first slide toward the set point (θ̇ > 0.02 rad/s = 20 v_s, 0.35-0.45 s): friction
    # −F_c tanh(θ̇ / v_s) = −0.4 N m; measured |d̂ + 0.4| ≤ 0.0056 N m there.
    window = (r.t >= 0.35) & (r.t <= 0.45)
    assert np.all(r.qd[window, 0] > 0.02)
    assert np.all(np.abs(r.estimate_torque_bias[window, 0] + 0.4) < 0.01)
    assert flexarm.simulate("feliu_joint_pd").estimate_torque_bias is None
    assert flexarm.simulate("deluca_siciliano_eq8_estimated").estimate_torque_bias is None
