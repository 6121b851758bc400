#!/usr/bin/env python3
"""Peers side by side on one plant: the single-link elastic-joint arm of seed 004 (eq. 60,
Table 1 nominal), open loop (u = 0) for 10 s at 1 kHz from a nonzero initial deflection.

    I q1'' + M g L sin q1 + k (q1 - q2) = 0
    J q2''               + k (q2 - q1) = u = 0
    M = 2 kg, L = 1 m, I = J = 1.5 kg m^2, k = 100 N m/rad, g = 9.8 m/s^2

Simulated by
  (a) flexarm: examples/peer_elastic_joint.rs (RK4, 1 ms, f64), built with cargo --release;
  (b) MuJoCo: two hinges coupled by a fixed tendon of stiffness k, RK4, 1 ms, contacts and
      constraints off, through mujoco.rollout;
  (c) scipy solve_ivp on the same equations (RK45 at its default tolerance and at 1e-9, 1e-10,
      1e-11, DOP853 at 1e-8, 1e-9, 1e-10, around where their errors come down to flexarm's;
      output on the 1 kHz grid), and which of them is the cheapest at least as accurate as
      flexarm ("equal accuracy");
against a reference: solve_ivp DOP853 at rtol = atol = 1e-12 (its own error is shown by a
second reference at 1e-13). Every figure comes from this one run: time per simulated second
(best of N repeats, the integration alone, no process start-up or model compilation) and the
largest deviation of the final state (q1, q2, q1', q2') from the reference, each also as a
ratio to flexarm's.

    pip install numpy scipy mujoco
    python3 benches/peers.py [--repeats N] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parent.parent

# Table 1 nominal (seed 004 §6.1).
M, L, I, J, K, G = 2.0, 1.0, 1.5, 1.5, 100.0, 9.8
Q0 = (0.3, 0.0)  # rad: link 0.3 rad from hanging, motor at 0 -> a 0.3 rad joint deflection
SECONDS = 10.0
DT = 1e-3
STEPS = int(round(SECONDS / DT))


def rhs(_t, x):
    q1, q2, v1, v2 = x
    spring = K * (q1 - q2)
    return [v1, v2, (-M * G * L * np.sin(q1) - spring) / I, spring / J]


def best_of(repeats, fn):
    """(best wall time, result of the last call)."""
    best = float("inf")
    out = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def run_flexarm(repeats):
    subprocess.run(
        ["cargo", "build", "--release", "--quiet", "--example", "peer_elastic_joint"],
        cwd=ROOT,
        check=True,
    )
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    exe = target / "release" / "examples" / "peer_elastic_joint"
    out = subprocess.run(
        [str(exe), str(Q0[0]), str(Q0[1]), str(SECONDS), str(repeats)],
        check=True,
        capture_output=True,
        text=True,
    )
    r = json.loads(out.stdout)
    assert r["steps"] == STEPS
    return r["wall_s_best"], np.array(r["final_q"] + r["final_qd"])


MJCF = f"""
<mujoco model="seed004_single_link_elastic_joint">
  <!-- RK4 at 1 ms; no contacts, no constraint solver: the plant is two hinges and a spring. -->
  <option timestep="{DT}" integrator="RK4" gravity="0 0 -{G}">
    <flag contact="disable" constraint="disable"/>
  </option>
  <worldbody>
    <!-- Link: hinge about y, q1 = 0 hanging. Table 1's I = 1.5 kg m^2 is below M L^2 = 2 (it
         breaks the parallel-axis bound), so no rigid body of mass 2 at 1 m has it. Only M L
         (gravity torque M g L sin q1) and I enter eq. 60, so an equivalent body is used:
         mass 2 M at L / 2 (same M L), inertia about its centre I - 2 M (L/2)^2 = 0.5. -->
    <body name="link">
      <joint name="q1" type="hinge" axis="0 1 0" pos="0 0 0" damping="0" armature="0"/>
      <inertial pos="0 0 -{L / 2}" mass="{2 * M}" diaginertia="{I - 2 * M * (L / 2) ** 2} {I - 2 * M * (L / 2) ** 2} {I - 2 * M * (L / 2) ** 2}"/>
    </body>
    <!-- Motor rotor: centre of mass on the axis (no gravity torque), inertia J about it. -->
    <body name="motor">
      <joint name="q2" type="hinge" axis="0 1 0" pos="0 0 0" damping="0" armature="0"/>
      <inertial pos="0 0 0" mass="1" diaginertia="{J} {J} {J}"/>
    </body>
  </worldbody>
  <tendon>
    <!-- length q1 - q2, spring k (q1 - q2) to rest length 0: the elastic joint. -->
    <fixed name="joint_spring" stiffness="{K}" springlength="0">
      <joint joint="q1" coef="1"/>
      <joint joint="q2" coef="-1"/>
    </fixed>
  </tendon>
</mujoco>
"""


def run_mujoco(repeats):
    import mujoco
    from mujoco import rollout

    model = mujoco.MjModel.from_xml_string(MJCF)
    data = mujoco.MjData(model)
    data.qpos[:] = Q0
    data.qvel[:] = 0.0
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    x0 = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, x0, spec)
    # Preallocated output, checks skipped in the timed calls: the integration, not the wrapper.
    state = np.empty((1, STEPS, x0.size))
    rollout.rollout(model, data, x0[None, :], nstep=STEPS, state=state)  # warm-up, checked
    wall, _ = best_of(
        repeats,
        lambda: rollout.rollout(
            [model], [data], x0[None, :], nstep=STEPS, state=state, skip_checks=True
        ),
    )
    mujoco.mj_setState(model, data, state[0, -1], spec)
    assert abs(data.time - SECONDS) < 1e-9, data.time
    return wall, np.concatenate([data.qpos, data.qvel]), mujoco.__version__


def run_scipy(repeats, method, rtol, atol):
    t_eval = np.linspace(0.0, SECONDS, STEPS + 1)
    kw = dict(method=method, t_eval=t_eval)
    if rtol is not None:
        kw.update(rtol=rtol, atol=atol)

    def go():
        return solve_ivp(rhs, (0.0, SECONDS), [Q0[0], Q0[1], 0.0, 0.0], **kw)

    wall, sol = best_of(repeats, go)
    assert sol.success, sol.message
    return wall, sol.y[:, -1], sol.nfev


def machine():
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = ", load average %.2f %.2f %.2f" % os.getloadavg() if hasattr(os, "getloadavg") else ""
    return f"{os.cpu_count()} cores, {cpu}, {platform.system()} {platform.release()}{load}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=10)
    ap.add_argument("--json", type=Path, help="also write the results here")
    args = ap.parse_args()
    n = args.repeats

    ref_wall, ref, ref_nfev = run_scipy(1, "DOP853", 1e-12, 1e-12)
    _, ref_check, _ = run_scipy(1, "DOP853", 1e-13, 1e-13)

    rows = []
    wall, final = run_flexarm(max(n, 20))
    rows.append(("flexarm (RK4, 1 ms, f64)", wall, final, "10000 steps"))
    wall, final, mj_version = run_mujoco(n)
    rows.append((f"MuJoCo {mj_version} (RK4, 1 ms, rollout)", wall, final, "10000 steps"))
    wall, final, nfev = run_scipy(n, "RK45", None, None)
    rows.append(("scipy solve_ivp RK45 (default rtol 1e-3, atol 1e-6)", wall, final, f"{nfev} f evals"))
    wall, final, nfev = run_scipy(n, "RK45", 1e-9, 1e-9)
    rows.append(("scipy solve_ivp RK45 (rtol = atol = 1e-9)", wall, final, f"{nfev} f evals"))
    # Around the tolerance at which RK45's error comes down to flexarm's (RK4 at 1 ms): the
    # summary below picks the loosest one that is at least as accurate as flexarm.
    for tol in (1e-10, 1e-11):
        wall, final, nfev = run_scipy(n, "RK45", tol, tol)
        rows.append((f"scipy solve_ivp RK45 (rtol = atol = {tol:.0e})", wall, final, f"{nfev} f evals"))
    # scipy's eighth-order pair reaches flexarm's accuracy with fewer evaluations than RK45: the
    # equal-accuracy comparison has to include it, or it flatters flexarm.
    for tol in (1e-8, 1e-9, 1e-10):
        wall, final, nfev = run_scipy(n, "DOP853", tol, tol)
        rows.append((f"scipy solve_ivp DOP853 (rtol = atol = {tol:.0e})", wall, final, f"{nfev} f evals"))
    rows.append(("reference: solve_ivp DOP853 (rtol = atol = 1e-12)", ref_wall, ref, f"{ref_nfev} f evals"))

    fx_time = rows[0][1] / SECONDS
    fx_dev = float(np.max(np.abs(rows[0][2] - ref)))
    results = []
    print(f"machine: {machine()}; python {platform.python_version()}, numpy {np.__version__}")
    print(f"plant: seed 004 eq. 60, Table 1 nominal, u = 0, q(0) = {Q0} rad, q'(0) = 0, {SECONDS} s")
    print(f"reference error (DOP853 1e-12 vs 1e-13): {np.max(np.abs(ref - ref_check)):.1e}")
    hdr = f"{'simulator':55} {'time/sim s':>12} {'x flexarm':>10} {'max |dev|':>10} {'x flexarm':>10}  work"
    print(hdr)
    for name, wall, final, work in rows:
        per_s = wall / SECONDS
        dev = float(np.max(np.abs(final - ref)))
        is_ref = name.startswith("reference")
        results.append(
            dict(
                simulator=name,
                time_per_simulated_s=per_s,
                time_ratio_to_flexarm=per_s / fx_time,
                max_abs_final_deviation=None if is_ref else dev,
                deviation_ratio_to_flexarm=None if is_ref else dev / fx_dev,
                work=work,
                final_state=list(map(float, final)),
            )
        )
        dev_s = "—" if is_ref else f"{dev:.2e}"
        dev_r = "—" if is_ref else f"{dev / fx_dev:.3g}"
        print(f"{name:55} {per_s * 1e6:9.1f} µs {per_s / fx_time:10.1f} {dev_s:>10} {dev_r:>10}  {work}")
    # Equal accuracy: the cheapest scipy run whose final deviation is no larger than flexarm's.
    matched = [r for r in results if r["simulator"].startswith("scipy")
               and r["max_abs_final_deviation"] <= fx_dev]
    matched = min(matched, key=lambda r: r["time_per_simulated_s"]) if matched else None
    if matched:
        print(f"scipy at flexarm's accuracy or better: {matched['simulator']}, "
              f"{matched['time_ratio_to_flexarm']:.0f}x flexarm's time")
    if args.json:
        args.json.write_text(
            json.dumps(
                dict(
                    machine=machine(),
                    initial_q_rad=Q0,
                    seconds=SECONDS,
                    reference_self_error=float(np.max(np.abs(ref - ref_check))),
                    scipy_at_flexarm_accuracy=matched,
                    results=results,
                ),
                indent=2,
            )
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
