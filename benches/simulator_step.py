"""Per-call overhead of ``flexarm.Simulator.step()`` from Python.

Times ``step()`` called once per period against ``step(n)`` (one call, the GIL released, the
same periods in Rust), and ``step(u=...)`` with a Python PD+ computing the torque, on the
shipped De Luca–Siciliano eq. 8 scenario. Medians of repeated runs; timing only here, never in
tests. ``python benches/simulator_step.py [periods] [repeats]``.
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np

from flexarm import Simulator


def per_period(fn, periods: int, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(periods)
        times.append((time.perf_counter() - t0) / periods)
    return statistics.median(times)


def main() -> None:
    periods = int(sys.argv[1]) if len(sys.argv) > 1 else 6000
    repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 9
    sim = Simulator("deluca_siciliano_eq8")
    kp, kd = np.array([18.0, 18.0]), np.array([10.0, 2.0])
    theta_des = np.array([-np.pi / 4, 0.0])
    gravity = np.zeros(2)

    def one_call(n: int) -> None:
        sim.reset()
        sim.step(n)

    def per_call(n: int) -> None:
        sim.reset()
        for _ in range(n):
            sim.step()

    def python_law(n: int) -> None:
        sim.reset()
        for _ in range(n):
            q, qd = sim.q, sim.qd
            sim.step(u=kp * (theta_des - q[:2]) - kd * qd[:2] + gravity)

    a = per_period(one_call, periods, repeats)
    b = per_period(per_call, periods, repeats)
    c = per_period(python_law, periods, repeats)
    print(f"step(n), one call:           {a * 1e6:7.2f} µs per period")
    print(f"step() once per period:      {b * 1e6:7.2f} µs per period "
          f"(overhead per call {(b - a) * 1e6:.2f} µs)")
    print(f"Python PD+ via step(u=...):  {c * 1e6:7.2f} µs per period")


if __name__ == "__main__":
    main()
