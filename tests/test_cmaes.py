"""CMA-ES driver: convergence, reproducibility, bounds, stds, stop criteria, results folder, batch."""
from __future__ import annotations

import csv
import io
import json

import numpy as np
import pytest

from stsbio.optimize import (CMAES, CMAESSettings, ProgressReporter, Run, SerialEvaluator, format_par,
                             optimize, par_name, reflect, relative_progress, run_batch)
from stsbio.optimize.benchmarks import Plateau, ShiftedSphere, rosenbrock, sphere, sphere_with_measures
from stsbio.optimize.cmaes import theil_sen

SERIAL = SerialEvaluator()



def _read_csv(path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))

def test_sphere_converges():
    res = optimize(sphere, np.full(10, 2.0), 1.0, evaluator=SERIAL, max_generations=400, progress=False)
    assert res.best_fitness < 1e-8
    assert np.max(np.abs(res.mean)) < 1e-3
    assert res.stop_reason is not None and res.generations <= 400


def test_rosenbrock_10d_converges():
    res = optimize(rosenbrock, np.zeros(10), 0.3, evaluator=SERIAL, max_generations=1500, progress=False,
                   seed=3)
    assert res.best_fitness < 1e-6, res
    np.testing.assert_allclose(res.best_x, 1.0, atol=1e-2)


def test_same_seed_same_run_and_other_seed_differs():
    kw = dict(evaluator=SERIAL, max_generations=30, progress=False)
    a = optimize(sphere, np.ones(12), 0.5, seed=7, **kw)
    b = optimize(sphere, np.ones(12), 0.5, seed=7, **kw)
    c = optimize(sphere, np.ones(12), 0.5, seed=8, **kw)
    assert np.array_equal(a.mean, b.mean) and a.best_fitness == b.best_fitness
    assert not np.array_equal(a.mean, c.mean)


def test_caller_numpy_rng_untouched():
    np.random.seed(123)
    expected = np.random.rand()
    np.random.seed(123)
    optimize(sphere, np.ones(5), 0.5, evaluator=SERIAL, max_generations=5, progress=False)
    assert np.random.rand() == expected


def test_per_parameter_std_scales_samples():
    std = np.array([1e-3, 1.0, 100.0])
    opt = CMAES(np.zeros(3), std, settings=CMAESSettings(popsize=400, sigma=0.5))
    xs = np.array(opt.ask())
    np.testing.assert_allclose(xs.std(axis=0) / (0.5 * std), 1.0, rtol=0.15)
    np.testing.assert_allclose(opt.stds, 0.5 * std, rtol=1e-3)


def test_reflect():
    lo, hi = np.array([0.0, 0.0, -np.inf, 0.0]), np.array([1.0, np.inf, 2.0, 0.0])
    x = reflect(np.array([1.25, -3.0, 5.0, 7.0]), lo, hi)
    np.testing.assert_allclose(x, [0.75, 3.0, -1.0, 0.0])
    np.testing.assert_allclose(reflect(np.array([3.5, 0, 0, 0]), lo, hi)[0], 0.5)  # two reflections
    np.testing.assert_allclose(reflect(np.array([-1.25, 0, 0, 0]), lo, hi)[0], 0.75)


@pytest.mark.parametrize("handling", ["reflect", "transform"])
def test_bounds_are_respected_and_optimum_on_bound(handling):
    n = 6
    lower, upper = np.full(n, 1.0), np.full(n, 3.0)  # sphere optimum (0) lies outside: best is x = 1
    seen = []

    def record(x, f, m, g, folder):
        seen.append(x)

    run = Run(ShiftedSphere(np.zeros(n)), np.full(n, 2.0), 1.0, lower=lower, upper=upper, progress=False,
              settings=CMAESSettings(max_generations=150, bounds_handling=handling), on_new_best=record)
    for _ in range(150):
        if run.done:
            break
        xs = run.ask()
        assert all(np.all((x >= lower) & (x <= upper)) for x in xs)
        run.tell(SERIAL.evaluate(run.objective, xs))
    res = run.result()
    np.testing.assert_allclose(res.best_x, 1.0, atol=1e-2)
    assert np.all(res.mean >= lower) and np.all(res.mean <= upper)


def test_theil_sen_is_robust():
    y = 10.0 - 0.5 * np.arange(50)
    y[[3, 17, 30]] = 1e6  # penalized generations
    slope, intercept = theil_sen(y)
    assert slope == pytest.approx(-0.5) and intercept == pytest.approx(10.0)
    assert relative_progress(list(y), 10) == pytest.approx(0.5 * 9 / abs(10 - 0.5 * 40))
    assert relative_progress([1.0, 2.0], 10) == np.inf


def test_min_progress_stops_a_stalled_run():
    res = optimize(Plateau(1e-6), np.ones(8), 0.5, evaluator=SERIAL, progress=False, max_generations=500,
                   min_progress=1e-4, min_progress_window=25, cma_stops=False)
    assert res.stop_reason == "min_progress" and res.generations == 25


def test_min_progress_does_not_stop_an_improving_run():
    res = optimize(sphere, np.full(10, 3.0), 0.5, evaluator=SERIAL, progress=False, max_generations=60,
                   min_progress=1e-4, min_progress_window=25, cma_stops=False)
    assert res.stop_reason == "max_generations"
    assert all(h["progress"] > 1e-4 for h in res.history[24:])


def test_results_folder(tmp_path):
    scenario = tmp_path / "sts.toml"
    scenario.write_text("[optimizer]\npopsize = 10\n")
    best_calls = []

    def on_new_best(x, fitness, measures, generation, folder):
        best_calls.append((generation, fitness))
        (folder / "best_output.txt").write_text(f"{generation} {fitness!r}\n")

    out = tmp_path / "run"
    names = [f"P1.M{i}.KL" for i in range(6)]
    res = optimize(sphere_with_measures, np.ones(6), 0.5, names=names, evaluator=SERIAL, out_dir=out,
                   scenario_file=scenario, max_generations=12, progress=False, durable=False,
                   on_new_best=on_new_best)
    assert (out / "sts.toml").read_text() == scenario.read_text()
    hist = _read_csv(out / "history.csv")
    assert len(hist) == 12
    assert list(hist[0])[:10] == ["generation", "evaluations", "best", "best_so_far", "median", "mean",
                                  "sigma", "progress", "errors", "wall_time"]
    assert {"m.first_half", "m.second_half"} <= set(hist[0])
    for h in hist:
        assert float(h["m.first_half"]) + float(h["m.second_half"]) == pytest.approx(float(h["best"]))
    assert [int(h["evaluations"]) for h in hist] == [10 * (g + 1) for g in range(12)]
    evals = _read_csv(out / "evaluations.csv")
    assert len(evals) == 120 and list(evals[0]) == ["generation", "index", "fitness", "first_half",
                                                    "second_half", "error"]
    assert min(float(e["fitness"]) for e in evals) == res.best_fitness
    # a .par at each new best, named generation_fitness, the last one is the best
    pars = sorted(out.glob("*.par"))
    assert [p.name for p in pars] == [par_name(g, f) for g, f in best_calls]
    rows = [line.split("\t") for line in pars[-1].read_text().splitlines()]
    assert [r[0] for r in rows] == names
    np.testing.assert_array_equal([float(r[1]) for r in rows], res.best_x)
    assert all(float(r[3]) > 0 for r in rows)
    assert (out / "best_output.txt").read_text().split()[0] == str(res.best_generation)
    status = json.loads((out / "status.json").read_text())
    assert status["state"] == "finished" and status["stop_reason"] == "max_generations"
    assert status["best"] == res.best_fitness and status["best_par"] == pars[-1].name
    with pytest.raises(FileExistsError):
        optimize(sphere, np.ones(6), 0.5, evaluator=SERIAL, out_dir=out, max_generations=2, progress=False)


def test_par_format_and_name():
    assert par_name(42, 12.3456) == "0042_12.346.par"
    assert format_par(["a.KL"], [1.5], [0.25], [0.1]) == "a.KL\t1.5\t0.25\t0.1\n"


def test_progress_line():
    buf = io.StringIO()
    p = ProgressReporter(100, label="seed 1", use_tqdm=False, stream=buf)
    p.start(0, 0)
    p.update(1, 10, 12.345, 15.0, 0.8)
    line = buf.getvalue()
    assert line.startswith("seed 1  gen   1/100  best 12.345  median 15  sigma 0.8  evals/s ")
    assert "ETA " in line


def test_batch_concurrent_equals_single_runs(tmp_path):
    kw = dict(evaluator=SERIAL, max_generations=15, progress=False, durable=False)
    batch = run_batch(sphere, np.ones(8), 0.5, seeds=[1, 2, 3], out_dir=tmp_path / "b", **kw)
    seq = run_batch(sphere, np.ones(8), 0.5, seeds=[1, 2, 3], concurrent=False, **kw)
    single = optimize(sphere, np.ones(8), 0.5, seed=2, **kw)
    assert [r.seed for r in batch.runs] == [1, 2, 3]
    np.testing.assert_array_equal(batch.runs[1].mean, single.mean)
    for a, b in zip(batch.runs, seq.runs):
        np.testing.assert_array_equal(a.mean, b.mean)
    assert len({r.best_fitness for r in batch.runs}) == 3
    assert batch.best.best_fitness == min(r.best_fitness for r in batch.runs)
    runs = json.loads((tmp_path / "b" / "runs.json").read_text())["runs"]
    assert [r["folder"] for r in runs] == ["seed_1", "seed_2", "seed_3"]
    assert all(r["state"] == "finished" and r["generation"] == 15 for r in runs)
    assert all((tmp_path / "b" / r["folder"] / "history.csv").exists() for r in runs)


def test_progress_bar_with_tqdm():
    pytest.importorskip("tqdm")
    buf = io.StringIO()
    p = ProgressReporter(50, label="seed 2", use_tqdm=True, stream=buf)
    p.start(10, 100)  # resumed at generation 10
    p.update(11, 110, 1.5, 2.0, 0.3)
    p.message("hello")
    p.close()
    text = buf.getvalue()
    assert "seed 2" in text and "11/50" in text and "best=1.5" in text and "hello" in text


def test_score_start_keeps_a_start_no_candidate_beats(tmp_path):
    # the start is the sphere's optimum: without score_start the run's best is a sample,
    # worse than its start; with it the start is the best, generation -1, with its .par
    kw = dict(evaluator=SERIAL, max_generations=3, progress=False, durable=False,
              cma_stops=False)
    plain = optimize(sphere, np.zeros(4), 0.5, **kw)
    assert plain.best_fitness > 0 and plain.best_generation >= 0
    calls = []
    out = tmp_path / "run"
    res = optimize(sphere, np.zeros(4), 0.5, score_start=True, out_dir=out,
                   on_new_best=lambda x, f, m, g, folder: calls.append((g, f)), **kw)
    assert res.best_fitness == 0.0 and res.best_generation == -1
    np.testing.assert_array_equal(res.best_x, np.zeros(4))
    assert calls == [(-1, 0.0)]
    assert [p.name for p in out.glob("*.par")] == [par_name(-1, 0.0)] == ["start_0.par"]
    # CMA-ES saw only its own samples: the same search as without the start
    np.testing.assert_array_equal(res.mean, plain.mean)
    assert res.evaluations == plain.evaluations
    status = json.loads((out / "status.json").read_text())
    assert status["best_generation"] == -1 and status["best_par"] == "start_0.par"
    hist = _read_csv(out / "history.csv")
    assert all(float(h["best_so_far"]) == 0.0 for h in hist)


def test_score_start_is_beaten_by_a_better_candidate_and_not_rescored_on_resume(tmp_path):
    out = tmp_path / "run"
    kw = dict(evaluator=SERIAL, progress=False, durable=False, cma_stops=False,
              score_start=True, out_dir=out)
    first = optimize(sphere, np.full(4, 3.0), 1.0, max_generations=2, **kw)
    assert first.best_fitness < sphere(np.full(4, 3.0)) and first.best_generation >= 0
    assert (out / par_name(-1, sphere(np.full(4, 3.0)))).exists()
    seen = []
    res = optimize(lambda x: seen.append(1) or sphere(x), np.full(4, 3.0), 1.0,
                   max_generations=4, resume=True, **kw)
    assert len(seen) == first.evaluations  # two more generations, the start not again
    assert res.best_fitness <= first.best_fitness


def test_score_start_in_a_batch(tmp_path):
    kw = dict(evaluator=SERIAL, max_generations=2, progress=False, durable=False,
              cma_stops=False, score_start=True)
    batch = run_batch(sphere, np.zeros(3), 0.5, seeds=[1, 2], out_dir=tmp_path / "b", **kw)
    assert [r.best_generation for r in batch.runs] == [-1, -1]
    assert all(r.best_fitness == 0.0 for r in batch.runs)
