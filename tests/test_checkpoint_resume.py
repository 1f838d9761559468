"""Checkpoints and exact resume: in-process, after ``kill -9`` of a real process, for batches."""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from stsbio.optimize import SerialEvaluator, load_checkpoint, optimize, run_batch
from stsbio.optimize.benchmarks import rosenbrock, sphere_with_measures

REPO_ROOT = Path(__file__).resolve().parents[1]
SERIAL = SerialEvaluator()
N = 12
X0 = np.linspace(-1.0, 1.0, N)
COMMON = dict(evaluator=SERIAL, progress=False, durable=False, seed=5, lower=np.full(N, -1.5),
              upper=np.full(N, 2.0))



def _read_csv(path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))

def _rows(path: Path, drop=("wall_time",)) -> list[dict]:
    return [{k: v for k, v in r.items() if k not in drop} for r in _read_csv(path)]


def _assert_same_run(a: Path, b: Path, res_a, res_b) -> None:
    assert _rows(a / "history.csv") == _rows(b / "history.csv")
    assert _rows(a / "evaluations.csv") == _rows(b / "evaluations.csv")
    assert sorted(p.name for p in a.glob("*.par")) == sorted(p.name for p in b.glob("*.par"))
    for p in a.glob("*.par"):
        assert p.read_text() == (b / p.name).read_text()
    np.testing.assert_array_equal(res_a.mean, res_b.mean)
    np.testing.assert_array_equal(res_a.best_x, res_b.best_x)
    assert res_a.best_fitness == res_b.best_fitness and res_a.sigma == res_b.sigma
    assert res_a.evaluations == res_b.evaluations


def test_resume_in_process_is_exact(tmp_path):
    full = optimize(sphere_with_measures, X0, 0.4, out_dir=tmp_path / "full", max_generations=40, **COMMON)
    optimize(sphere_with_measures, X0, 0.4, out_dir=tmp_path / "part", max_generations=17, **COMMON)
    assert load_checkpoint(tmp_path / "part")["history"][-1]["generation"] == 16
    # what a process killed during generation 17, after appending its rows, leaves behind:
    with open(tmp_path / "part" / "history.csv", "a") as f:
        f.write("17,180,0.5,0.5,0.6,0.7,0.3,,0,1.0,0.2,0.3\n")
    with open(tmp_path / "part" / "evaluations.csv", "a") as f:
        f.write("17,0,0.5,0.2,0.3,\n17,1,0.6,0.3,0.3,\n")
    resumed = optimize(sphere_with_measures, X0, 0.4, out_dir=tmp_path / "part", max_generations=40,
                       resume=True, **COMMON)
    _assert_same_run(tmp_path / "full", tmp_path / "part", full, resumed)
    status = json.loads((tmp_path / "part" / "status.json").read_text())
    assert status["state"] == "finished" and status["generation"] == 40


def test_resume_without_checkpoint_starts_fresh(tmp_path):
    a = optimize(sphere_with_measures, X0, 0.4, out_dir=tmp_path / "a", max_generations=5, resume=True, **COMMON)
    b = optimize(sphere_with_measures, X0, 0.4, max_generations=5, **COMMON)
    np.testing.assert_array_equal(a.mean, b.mean)


def test_unreadable_checkpoint_falls_back_to_previous(tmp_path):
    optimize(sphere_with_measures, X0, 0.4, out_dir=tmp_path, max_generations=6, **COMMON)
    (tmp_path / "checkpoint.pkl").write_bytes(b"garbage")
    ck = load_checkpoint(tmp_path)
    assert ck["history"][-1]["generation"] == 4  # the generation before the last


_CHILD = textwrap.dedent("""
    import sys
    import numpy as np
    from stsbio.optimize import SerialEvaluator, optimize
    from stsbio.optimize.benchmarks import Sleepy, sphere_with_measures
    N = 12
    optimize(Sleepy(sphere_with_measures, seconds=0.003), np.linspace(-1.0, 1.0, N), 0.4,
             evaluator=SerialEvaluator(), out_dir=sys.argv[1], max_generations=40, progress=False,
             durable=False, seed=5, lower=np.full(N, -1.5), upper=np.full(N, 2.0), resume=True)
""")


def _generation(folder: Path) -> int:
    try:
        return json.loads((folder / "status.json").read_text())["generation"]
    except (FileNotFoundError, json.JSONDecodeError, KeyError):
        return -1


def test_resume_after_kill_minus_9_is_exact(tmp_path):
    script = tmp_path / "child.py"
    script.write_text(_CHILD)
    out = tmp_path / "killed"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPO_ROOT), os.environ.get("PYTHONPATH", "")]))
    stderr = tmp_path / "child.stderr"
    with open(stderr, "wb") as err:
        proc = subprocess.Popen([sys.executable, str(script), str(out)], env=env, stderr=err)
    try:
        deadline = time.monotonic() + 30
        while _generation(out) < 9:
            assert proc.poll() is None, stderr.read_text()
            assert time.monotonic() < deadline, "child made no progress"
            time.sleep(0.005)
        os.kill(proc.pid, signal.SIGKILL)  # mid-generation: its evaluations sleep
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == -signal.SIGKILL
    killed_at = load_checkpoint(out)["history"][-1]["generation"] + 1
    assert 9 <= killed_at < 40
    resumed = optimize(sphere_with_measures, X0, 0.4, out_dir=out, max_generations=40, resume=True, **COMMON)
    full = optimize(sphere_with_measures, X0, 0.4, out_dir=tmp_path / "full", max_generations=40, **COMMON)
    _assert_same_run(tmp_path / "full", out, full, resumed)


def test_continue_finished_run_with_more_generations(tmp_path):
    kw = dict(evaluator=SERIAL, progress=False, durable=False, seed=2)
    optimize(rosenbrock, np.zeros(10), 0.3, out_dir=tmp_path / "a", max_generations=10, **kw)
    more = optimize(rosenbrock, np.zeros(10), 0.3, out_dir=tmp_path / "a", max_generations=25, resume=True, **kw)
    once = optimize(rosenbrock, np.zeros(10), 0.3, out_dir=tmp_path / "b", max_generations=25, **kw)
    _assert_same_run(tmp_path / "a", tmp_path / "b", more, once)


def test_batch_resume_is_exact(tmp_path):
    kw = dict(evaluator=SERIAL, progress=False, durable=False, seeds=[3, 4])
    run_batch(sphere_with_measures, X0, 0.4, out_dir=tmp_path / "a", max_generations=8, **kw)
    a = run_batch(sphere_with_measures, X0, 0.4, out_dir=tmp_path / "a", max_generations=20, resume=True, **kw)
    b = run_batch(sphere_with_measures, X0, 0.4, out_dir=tmp_path / "b", max_generations=20, **kw)
    for ra, rb in zip(a.runs, b.runs):
        _assert_same_run(ra.folder, rb.folder, ra, rb)
    with pytest.raises(FileExistsError):
        run_batch(sphere_with_measures, X0, 0.4, out_dir=tmp_path / "a", max_generations=20, **kw)


def test_a_waiting_best_is_written_after_a_later_generation(monkeypatch, tmp_path):
    """best.par is re-simulated at most every ``best_every`` s; a new best that came
    sooner waits, and is written at the first generation end after that, not only at a
    later new best or at the run's end."""
    from stsbio.scenario import optimization as opt
    written = []
    monkeypatch.setattr(opt, "write_best", lambda obj, x, folder, g: written.append(g))
    w = opt._BestWriter(objective=None, every=60.0)
    w([0.0], 1.0, {}, 3, tmp_path)                 # first best: written at once
    w([0.0], 0.5, {}, 4, tmp_path)                 # 1 s later: waits
    w.tick(5)
    assert written == [3] and str(tmp_path) in w.pending
    w.last[str(tmp_path)] -= 61.0                  # a minute on
    w.tick(6)
    assert written == [3, 4] and not w.pending
    w.tick(7)
    assert written == [3, 4]                        # nothing new: nothing written


def test_a_stop_asked_for_ends_the_run_at_the_next_generation(tmp_path):
    """stsbio.optimize.stop: a SIGTERM whose SystemExit was lost (raised in a finalizer)
    still stops the run, before the next generation; the checkpoint and status stand, and
    --resume goes on from there."""
    from stsbio.optimize.stop import clear_stop, request_stop

    def stop_at_3(g):
        if g == 3:
            request_stop(143)

    out = tmp_path / "run"
    try:
        with pytest.raises(SystemExit) as err:
            optimize(rosenbrock, x0=np.zeros(4), std=0.5, evaluator=SerialEvaluator(),
                     out_dir=out, max_generations=50, seed=1, popsize=6, progress=False,
                     on_generation=stop_at_3)
    finally:
        clear_stop()
    assert err.value.code == 143
    st = json.loads((out / "status.json").read_text())
    assert st["state"] == "interrupted" and st["generation"] == 4     # 0-3 done, 4 not begun
    res = optimize(rosenbrock, x0=np.zeros(4), std=0.5, evaluator=SerialEvaluator(),
                   out_dir=out, max_generations=6, seed=1, popsize=6, progress=False, resume=True)
    assert res.generations == 6 and len(_read_csv(out / "history.csv")) == 6


def test_a_lost_ctrl_c_still_stops_the_run_as_an_interrupt(tmp_path):
    """The same for SIGINT: a stop asked for as an interrupt ends the run before the next
    generation with KeyboardInterrupt (the command line's "--resume" message), not exit 0."""
    from stsbio.optimize.stop import check_stop, clear_stop, request_stop

    def stop_at_2(g):
        if g == 2:
            request_stop(130, interrupt=True)

    out = tmp_path / "run"
    try:
        with pytest.raises(KeyboardInterrupt):
            optimize(rosenbrock, x0=np.zeros(4), std=0.5, evaluator=SerialEvaluator(),
                     out_dir=out, max_generations=50, seed=1, popsize=6, progress=False,
                     on_generation=stop_at_2)
    finally:
        clear_stop()
    st = json.loads((out / "status.json").read_text())
    assert st["state"] == "interrupted" and st["generation"] == 3     # 0-2 done, 3 not begun
    check_stop()   # cleared: nothing raised
