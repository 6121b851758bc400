"""``flexarm.Simulator``: stepped one period at a time it is ``simulate``, bit for bit; a
Python controller drives it through ``step(u=...)``; open-loop signals run at the stage times."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

import flexarm
from flexarm.simulator import Simulator

from conftest import ids, shipped

SHIPPED = shipped()


@pytest.mark.parametrize("path", SHIPPED, ids=ids(SHIPPED))
def test_stepping_one_period_at_a_time_is_simulate_bit_for_bit(path) -> None:
    r = flexarm.simulate(str(path))
    sim = Simulator(str(path))
    for k in range(len(r.t)):
        assert sim.t == r.t[k]
        assert np.array_equal(sim.q, r.q[k]), (k, sim.q, r.q[k])
        assert np.array_equal(sim.qd, r.qd[k]), k
        assert np.array_equal(sim.output, r.tip[k]), k
        assert sim.step() == 1
    # A diverged run stops where simulate stopped, with the same reason.
    if r.diverged:
        assert sim.step() == 0 and sim.diverged
        assert sim.diverged_reason == r.diverged_reason
    # reset: the same first samples again.
    sim.reset()
    assert not sim.diverged and sim.t == 0.0 and np.array_equal(sim.q, r.q[0])
    sim.step(min(5, len(r.t) - 1))
    assert np.array_equal(sim.q, r.q[min(5, len(r.t) - 1)])


def test_a_python_pd_plus_reproduces_deluca_siciliano_eq8() -> None:
    r = flexarm.simulate("deluca_siciliano_eq8")
    gravity = r.terms["gravity"][0]
    kp, kd = np.array([18.0, 18.0]), np.array([10.0, 2.0])
    theta_des = np.array([-math.pi / 4, 0.0])
    sim = Simulator("deluca_siciliano_eq8")
    worst = 0.0
    for k in range(len(r.t)):
        worst = max(worst, float(np.abs(sim.q - r.q[k]).max()))
        theta, rate = sim.q[:2], sim.qd[:2]
        u = kp * (theta_des - theta) - kd * rate + gravity
        assert sim.step(u=u) == 1
    assert worst <= 1e-9, worst
    assert len(r.t) == 6001


def test_sensors_are_what_the_law_reads_with_the_scenarios_noise() -> None:
    s = flexarm.load_scenario("deluca_siciliano_eq8")
    s["sensors"] = {"seed": 7, "noise_std": {"theta_rad": 1e-3}}
    s["duration_s"] = 0.05
    r = flexarm.simulate(s)
    sim = Simulator(s)
    first = sim.sensors()
    assert set(first) == {"theta_rad", "theta_rate_rad_s", "deflection_m"}
    # Noisy: not the state itself; read twice, the same draw.
    assert not np.array_equal(first["theta_rad"], sim.q[:2])
    assert np.array_equal(sim.sensors()["theta_rad"], first["theta_rad"])
    for k in range(len(r.t)):
        assert np.array_equal(sim.q, r.q[k]), k
        sim.sensors()  # looking does not change what the law reads
        sim.step()


def test_bad_inputs_are_named_errors() -> None:
    sim = Simulator("deluca_siciliano_eq8")
    with pytest.raises(ValueError, match="u: expected 2 torques"):
        sim.step(u=[1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="n must be an integer"):
        sim.step(-1)
    with pytest.raises(flexarm.ScenarioError) as e:
        Simulator({**flexarm.load_scenario("deluca_siciliano_eq8"), "control_rate_hz": 0.1})
    assert e.value.path == "control_rate_hz"


def test_open_loop_single_link_matches_scipy_dop853() -> None:
    integrate = pytest.importorskip("scipy.integrate")
    scenario = {
        "plant": {"kind": "single_link_elastic_joint", "preset": "nominal"},
        "controller": {"kind": "open_loop", "signals": [
            {"kind": "sinusoid", "amplitude": 2.0, "angular_frequency_rad_s": 3.0}]},
        "control_rate_hz": 1000.0,
        "duration_s": 3.0,
    }
    r = flexarm.simulate(scenario)
    assert not r.diverged and len(r.t) == 3001
    # Seed 004 eq. 60, Table 1 nominal: I q1'' + M g L sin q1 + k (q1 - q2) = 0,
    # J q2'' - k (q1 - q2) = u, M = 2, L = 1, I = J = 1.5, k = 100, g = 9.8.
    m, length, inertia, motor, k, g = 2.0, 1.0, 1.5, 1.5, 100.0, 9.8

    def f(t, x):
        q1, q2, v1, v2 = x
        u = 2.0 * math.sin(3.0 * t)
        return [v1, v2, (-m * g * length * math.sin(q1) - k * (q1 - q2)) / inertia,
                (k * (q1 - q2) + u) / motor]

    sol = integrate.solve_ivp(f, (0.0, 3.0), [0.0, 0.0, 0.0, 0.0], method="DOP853",
                              rtol=1e-11, atol=1e-13, t_eval=r.t, dense_output=False)
    assert sol.success
    err = np.abs(sol.y[:2].T - r.q).max()
    assert err <= 1e-6, err
    # The recorded torque is the signal at the sample times, not a held value.
    np.testing.assert_allclose(r.u[:, 0], 2.0 * np.sin(3.0 * r.t), atol=1e-12)
    # Held over the period instead (a zero-order hold of the same signal, sampled by a
    # Python controller), the error is far larger: the stage times matter.
    sim = Simulator({**scenario, "controller": {"kind": "open_loop", "signals": [
        {"kind": "constant", "value": 0.0}]}})
    held = []
    for t in r.t[:-1]:
        sim.step(u=[2.0 * math.sin(3.0 * t)])
        held.append(sim.q.copy())
    held_err = np.abs(np.array(held) - sol.y[:2].T[1:]).max()
    assert held_err > 100 * err, (held_err, err)


def test_step_n_releases_the_gil() -> None:
    import threading
    import time

    sim = Simulator("deluca_siciliano_eq8")
    ticks = 0
    running = True

    def tick() -> None:
        nonlocal ticks
        while running:
            ticks += 1
            time.sleep(0.0005)

    thread = threading.Thread(target=tick)
    t0 = time.perf_counter()
    thread.start()
    try:
        sim.step(200_000)
    finally:
        elapsed = time.perf_counter() - t0
        running = False
        thread.join()
    # The call takes a few tenths of a second (asserted, so the check below means something);
    # a thread ticking every 0.5 ms keeps running through it only if the GIL is released.
    assert elapsed > 0.1, elapsed
    assert ticks >= 0.2 * elapsed / 0.0005, (ticks, elapsed)


def test_a_run_that_blows_up_is_flagged_not_finished() -> None:
    # Issue 11's report: the worst-case Spong run at a 10 Hz control rate "finished" with
    # max |q| = 3e141 rad. The divergence bound (metrics.divergence_bound, 1e6) flags it.
    s = flexarm.load_scenario("taghirad_khosravi_spong_worst_case_real_time")
    s["control_rate_hz"] = 10.0
    r = flexarm.simulate(s)
    assert r.diverged
    assert "divergence_bound" in (r.diverged_reason or "")
    assert np.abs(r.q).max() <= 1e6 and np.abs(r.qd).max() <= 1e6
    assert r.diverged_at == r.t[-1] < s["duration_s"]
    # A looser bound lets it run further before it is flagged; a bound that is not > 0 is an
    # error naming the field.
    loose = copy.deepcopy(s)
    loose["metrics"] = {"divergence_bound": 1e12}
    assert flexarm.simulate(loose).diverged_at > r.diverged_at
    bad = copy.deepcopy(s)
    bad["metrics"] = {"divergence_bound": 0.0}
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.simulate(bad)
    assert e.value.path == "metrics.divergence_bound"
