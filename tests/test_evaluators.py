"""Evaluators: serial, process pool, and a real dask cluster (scheduler + 2 workers on loopback)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from stsbio.optimize import (DaskEvaluator, Evaluator, ProcessPoolEvaluator, SerialEvaluator, make_evaluator,
                             optimize)
from stsbio.optimize.benchmarks import Faulty, Sleepy, rosenbrock, sphere, sphere_with_measures

REPO_ROOT = Path(__file__).resolve().parents[1]
XS = [np.linspace(1, -1, 10) * k for k in range(7)]  # XS[6][0] = 6 > 5: Faulty raises


def test_serial_and_process_pool_agree_in_order():
    objective = Faulty(sphere_with_measures, raise_above=5.0)
    serial = SerialEvaluator().evaluate(objective, XS)
    with ProcessPoolEvaluator(max_workers=2) as ev:
        assert ev.workers == 2
        pooled = ev.evaluate(objective, XS)
        again = ev.evaluate(rosenbrock, XS)  # a different objective: the pool is rebuilt
    assert [r.fitness for r in pooled[:6]] == [r.fitness for r in serial[:6]]
    assert [r.measures for r in pooled] == [r.measures for r in serial]
    assert pooled[6].error == serial[6].error and pooled[6].error.startswith("RuntimeError")
    assert [r.fitness for r in again] == [rosenbrock(x) for x in XS]


def test_optimize_over_process_pool_equals_serial():
    kw = dict(max_generations=15, progress=False, seed=4)
    a = optimize(sphere, np.ones(10), 0.5, evaluator=SerialEvaluator(), **kw)
    with ProcessPoolEvaluator(max_workers=2) as ev:
        b = optimize(sphere, np.ones(10), 0.5, evaluator=ev, **kw)
    np.testing.assert_array_equal(a.mean, b.mean)


def test_unpicklable_objective_is_refused_clearly():
    with ProcessPoolEvaluator(max_workers=1) as ev:
        with pytest.raises(TypeError, match="must be picklable"):
            ev.evaluate(lambda x: 0.0, XS[:1])


def test_make_evaluator():
    assert isinstance(make_evaluator("serial"), SerialEvaluator)
    pool = make_evaluator(None)
    assert isinstance(pool, ProcessPoolEvaluator) and pool.max_workers == os.cpu_count()
    ev = SerialEvaluator()
    assert make_evaluator(ev) is ev and isinstance(ev, Evaluator)
    with pytest.raises(ValueError, match="unknown evaluator"):
        make_evaluator("gpu")


# --- dask: a real scheduler and two workers, as subprocesses on 127.0.0.1 ------------------------

distributed = pytest.importorskip("distributed")


def _dask_cli(*args, log: Path, env: dict) -> subprocess.Popen:
    # cwd: a folder without a stsbio/ in it, so the workers import the installed stsbio
    # (the one with the compiled shim), not the checkout's sources
    with open(log, "wb") as f:
        return subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_" + args[0], *args[1:]],
                                stdout=f, stderr=subprocess.STDOUT, env=env, cwd=log.parent)


@pytest.fixture(scope="module")
def dask_cluster(tmp_path_factory):
    """(scheduler address, {worker name: Popen}); the workers run without nanny, so
    killing one of them really loses it."""
    tmp = tmp_path_factory.mktemp("dask")
    env = dict(os.environ, DASK_DISTRIBUTED__WORKER__DAEMON="False")
    sched_file = tmp / "scheduler.json"
    procs = {"scheduler": _dask_cli("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                                    "--scheduler-file", str(sched_file), log=tmp / "scheduler.log", env=env)}
    try:
        deadline = time.monotonic() + 40
        while not sched_file.exists():
            assert procs["scheduler"].poll() is None, (tmp / "scheduler.log").read_text()
            assert time.monotonic() < deadline, "dask scheduler did not start"
            time.sleep(0.05)
        for name in ("w1", "w2"):
            procs[name] = _dask_cli("worker", "--scheduler-file", str(sched_file), "--host", "127.0.0.1",
                                    "--nthreads", "1", "--no-nanny", "--no-dashboard", "--name", name,
                                    log=tmp / f"{name}.log", env=env)
        with distributed.Client(scheduler_file=str(sched_file), timeout=30) as client:
            client.wait_for_workers(2, timeout=40)
            address = client.scheduler.address
        yield address, procs
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.terminate()
        deadline = time.monotonic() + 2  # then force: nothing of value lives in these processes
        for p in procs.values():
            try:
                p.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def test_dask_evaluator_matches_serial(dask_cluster):
    address, _ = dask_cluster
    objective = Faulty(sphere_with_measures, raise_above=5.0)
    with DaskEvaluator(address) as ev:
        assert ev.workers == 2
        results = ev.evaluate(objective, XS)
        res = optimize(sphere, np.ones(6), 0.5, evaluator=ev, max_generations=5, progress=False, seed=2)
    serial = SerialEvaluator().evaluate(objective, XS)
    assert [(r.fitness, r.measures, r.error) for r in results][:6] == [(r.fitness, r.measures, r.error)
                                                                      for r in serial][:6]
    assert results[6].error.startswith("RuntimeError: simulation diverged")
    ref = optimize(sphere, np.ones(6), 0.5, evaluator=SerialEvaluator(), max_generations=5, progress=False, seed=2)
    np.testing.assert_array_equal(res.mean, ref.mean)


def test_dask_workers_score_scenario_candidates_as_the_local_pool(dask_cluster, tmp_path):
    """Two dask workers on loopback give the same fitness and measures as the local process
    pool for the same sit-to-stand candidates (a short planar scenario)."""
    from stsbio.scenario import SimulationObjective, load_scenario
    from scenario_cases import write_short_scenario
    p = write_short_scenario(tmp_path, duration=0.1)
    objective = SimulationObjective(load_scenario(p))
    t = objective.template
    rng = np.random.default_rng(5)
    xs = [t.mean[t.free] + t.std[t.free] * rng.standard_normal(t.n_free) for _ in range(4)]
    address, _ = dask_cluster
    with DaskEvaluator(address) as ev:
        remote = ev.evaluate(objective, xs)
    with ProcessPoolEvaluator(max_workers=2) as ev:
        local = ev.evaluate(objective, xs)
    assert all(r.ok for r in remote + local)
    assert [r.fitness for r in remote] == [r.fitness for r in local]
    assert [r.measures for r in remote] == [r.measures for r in local]
    assert len({r.fitness for r in local}) == 4


def test_dask_worker_killed_mid_generation_is_retried(dask_cluster):
    """Runs last in this module: it kills worker w1 while it evaluates a candidate."""
    address, procs = dask_cluster
    victim, survivor = procs["w1"], procs["w2"]
    objective = Sleepy(sphere, seconds=0.4, measures=True)
    xs = [np.full(3, float(k)) for k in range(6)]
    with DaskEvaluator(address, retries=2) as ev:
        pids = ev.client.run(os.getpid)
        assert set(pids.values()) == {victim.pid, survivor.pid}
        killer = threading.Timer(0.6, os.kill, (victim.pid, signal.SIGKILL))
        killer.start()
        t0 = time.monotonic()
        results = ev.evaluate(objective, xs)
        elapsed = time.monotonic() - t0
        killer.join()
        assert victim.wait(10) == -signal.SIGKILL
        assert len(ev.client.scheduler_info()["workers"]) == 1
    assert [r.error for r in results] == [None] * 6
    assert [r.fitness for r in results] == [3.0 * k * k for k in range(6)]
    by = [int(r.measures["pid"]) for r in results]
    assert set(by) <= {victim.pid, survivor.pid}
    assert by.count(survivor.pid) >= 4, by  # the survivor took over the victim's tasks
    assert elapsed > 0.6
