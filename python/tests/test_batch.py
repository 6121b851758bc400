"""simulate_many: 2 threads equal a serial loop; Dask LocalCluster executors (in-process and
two worker processes) run a sweep;
the GIL is really released (threads overlap)."""

from __future__ import annotations

import concurrent.futures as cf
import copy
import os
import threading
import time
from typing import Any, Dict, List

import numpy as np
import pytest

import flexarm


def sweep(base: Dict[str, Any], n: int = 6) -> List[Dict[str, Any]]:
    """``n`` variants of ``base`` that differ in their duration (so results differ)."""
    out = []
    for i in range(n):
        s = copy.deepcopy(base)
        s["duration_s"] = round(base["duration_s"] * (1 + 0.25 * i), 6)
        out.append(s)
    return out


def same(a: flexarm.Result, b: flexarm.Result) -> bool:
    return all(
        np.array_equal(getattr(a, k), getattr(b, k))
        for k in ("t", "q", "qd", "u", "tip", "reference", "error", "energy")
    ) and a.metrics == b.metrics


def test_two_workers_equal_a_serial_loop(base_scenario: Dict[str, Any]) -> None:
    scenarios = sweep(base_scenario)
    serial = [flexarm.simulate(s) for s in scenarios]
    parallel = flexarm.simulate_many(scenarios, workers=2, progress=False)
    assert len(parallel) == len(serial)
    assert all(same(a, b) for a, b in zip(serial, parallel))
    assert [len(r.t) for r in parallel] == sorted(len(r.t) for r in parallel)


def test_any_executor_and_progress_bar(base_scenario: Dict[str, Any]) -> None:
    scenarios = sweep(base_scenario, 3)
    with cf.ThreadPoolExecutor(max_workers=2) as pool:
        results = flexarm.simulate_many(scenarios, executor=pool, progress=True)
    assert all(same(a, flexarm.simulate(s)) for a, s in zip(results, scenarios))


def test_first_error_is_raised_after_the_batch(base_scenario: Dict[str, Any]) -> None:
    bad = copy.deepcopy(base_scenario)
    bad["duration_s"] = -1.0
    with pytest.raises(flexarm.ScenarioError) as e:
        flexarm.simulate_many([base_scenario, bad], workers=2, progress=False)
    assert "duration_s" in str(e.value)


def test_gil_is_released_during_a_run(base_scenario: Dict[str, Any]) -> None:
    """A Python thread keeps counting while Rust simulates: with the GIL held it could not."""
    long = copy.deepcopy(base_scenario)
    long["duration_s"] = 3.0
    ticks = 0
    stop = threading.Event()

    def count() -> None:
        nonlocal ticks
        while not stop.is_set():
            ticks += 1
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    try:
        t0 = time.perf_counter()
        before = ticks
        flexarm.simulate(long)
        elapsed = time.perf_counter() - t0
        during = ticks - before
    finally:
        stop.set()
        counter.join()
    if elapsed > 0.05:
        assert during >= 5, f"only {during} ticks in {elapsed:.3f} s: GIL held?"


@pytest.mark.parametrize(
    "processes, n_workers, threads_per_worker",
    [
        # In-process transport: no sockets, bounded to this test.
        (False, 1, 2),
        # Two worker processes on loopback: scenarios and results cross process boundaries
        # (pickled), as on a real cluster.
        (True, 2, 1),
    ],
    ids=["in_process", "two_processes"],
)
def test_dask_local_cluster_executor(
    base_scenario: Dict[str, Any], processes: bool, n_workers: int, threads_per_worker: int
) -> None:
    distributed = pytest.importorskip("distributed")
    scenarios = sweep(base_scenario, 4)
    with distributed.LocalCluster(
        n_workers=n_workers,
        threads_per_worker=threads_per_worker,
        processes=processes,
        dashboard_address=None,
    ) as cluster, distributed.Client(cluster) as client:
        worker_pids = set(client.run(os.getpid).values())
        results = flexarm.simulate_many(scenarios, executor=client.get_executor(),
                                        progress=False)
    if processes:
        assert len(worker_pids) == n_workers and os.getpid() not in worker_pids
    serial = [flexarm.simulate(s) for s in scenarios]
    assert all(same(a, b) for a, b in zip(results, serial))
