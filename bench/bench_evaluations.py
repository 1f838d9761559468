"""Candidate evaluations per second, serial and on a process pool, with a per-step split.

    python bench/bench_evaluations.py [--duration 3] [--pop 10] [--workers 2] [--repeats 1]

For the planar scenario (studies/planar/H1120_normal.toml) and the 3-D one
(studies/sts3d/AC_normal.toml), in one run:

* a fixed-cost setting: the scenario with the fall termination off (``fall_after`` past the
  end; the scenario's own ``dt``) and a "constant excitation" parameter set: every reflex and motor gain 0, every C0
  0.05 (the controller still runs its full tick: sensors, delay buffer, mat-vec), so each
  candidate simulates the whole ``--duration``; the population is ``--pop`` candidates
  drawn around it (C0 + 1e-4 N(0,1));
* **serial**: ``SimulationObjective(scenario)(x)`` one after the other in this process;
* **pool**: the same population through ``stsbio.optimize.ProcessPoolEvaluator(--workers)``
  (after one warm-up population that starts the workers and builds their models);
* evaluations/s, mean simulated time per evaluation, and the parallel efficiency
  (pool rate / serial rate; ideal = workers);
* where one step's time goes (one instrumented evaluation, µs per step): shim step
  (``Integrator.step``), muscle kernel, controller (``ReflexControls``: sensors + tick),
  terminate callback, the rest of the Python loop (recording, bookkeeping), and the time
  spent outside the step loop (setup, measures) per evaluation.

Timings on a machine shared with other jobs are noisy: compare numbers of one run.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = {"planar H1120": ROOT / "studies/planar/H1120_normal.toml",
             "3-D MCFB1": ROOT / "studies/sts3d/AC_normal.toml"}
GAINS = ("KL", "KF", "KV", "KP")


def fixed_cost(path: Path, duration: float, pop: int, seed: int = 1):
    from stsbio.scenario import SimulationObjective, load_scenario
    sc = load_scenario(path).with_changes(simulation={"fall_after": 1e6,
                                                       "duration": duration})
    obj = SimulationObjective(sc)
    names = obj.free_names()
    x = obj.full_values(None)[obj.template.free].copy()
    c0 = np.array([n.endswith(".C0") for n in names])
    for i, n in enumerate(names):
        if n.rsplit(".", 1)[-1] in GAINS:
            x[i] = 0.0
    x[c0] = 0.05
    rng = np.random.default_rng(seed)
    xs = [x + np.where(c0, 1e-4 * rng.standard_normal(x.size), 0.0) for _ in range(pop)]
    return obj, xs


class StepSplit:
    """Wraps the loop's pieces with timers (adds ~0.3 µs per wrapped call)."""

    def __init__(self):
        self.acc = dict.fromkeys(("shim", "muscle", "controller", "terminate"), 0.0)

    def run(self, obj, x):
        from stsbio import integrator as I
        from stsbio import simulation as S
        from stsbio.control import closed_loop as CL
        from stsbio.simulation import kernels
        pc, acc = time.perf_counter, self.acc
        saved = (I.Integrator.step, kernels.muscle_step, CL.ReflexControls.__call__,
                 S.simulate)
        step0, kern0, ctl0, sim0 = saved
        result = {}

        def step(self_):
            t = pc(); r = step0(self_); acc["shim"] += pc() - t; return r

        def kern(*a):
            t = pc(); r = kern0(*a); acc["muscle"] += pc() - t; return r

        def ctl(self_, t_, v):
            t = pc(); r = ctl0(self_, t_, v); acc["controller"] += pc() - t; return r

        def sim(*a, **k):
            term = k.get("terminate")
            if term is not None:
                def timed(t_, v):
                    t = pc(); r = term(t_, v); acc["terminate"] += pc() - t; return r
                k["terminate"] = timed
            r = sim0(*a, **k)
            result["r"] = r
            return r

        I.Integrator.step, kernels.muscle_step, CL.ReflexControls.__call__, S.simulate = \
            step, kern, ctl, sim
        try:
            t0 = pc()
            obj(x)
            wall = pc() - t0
        finally:
            I.Integrator.step, kernels.muscle_step, CL.ReflexControls.__call__, S.simulate = \
                saved
        r = result["r"]
        n = max(r.steps, 1)
        out = {k: v / n * 1e6 for k, v in acc.items()}
        out["python rest"] = (r.loop_time - sum(acc.values())) / n * 1e6
        out["total"] = r.loop_time / n * 1e6
        out["outside loop ms"] = (wall - r.loop_time) * 1e3
        return out


def serial(obj, xs):
    obj(xs[0])                                      # build + JIT outside the timing
    t0 = time.perf_counter()
    ends = [obj(x)[1]["end_time"] for x in xs]
    return len(xs) / (time.perf_counter() - t0), float(np.mean(ends))


def pooled(obj, xs, workers: int):
    from stsbio.optimize import ProcessPoolEvaluator
    ev = ProcessPoolEvaluator(max_workers=workers)
    try:
        ev.evaluate(obj, xs[:workers])              # start workers, build their models
        t0 = time.perf_counter()
        res = ev.evaluate(obj, xs)
        rate = len(xs) / (time.perf_counter() - t0)
    finally:
        ev.close()
    ends = np.array([r.measures.get("end_time", np.nan) for r in res], dtype=float)
    return rate, float(np.nanmean(ends)) if np.isfinite(ends).any() else float("nan")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=3.0, help="simulated s per candidate")
    ap.add_argument("--pop", type=int, default=10)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=1, help="serial/pool rounds (best kept)")
    a = ap.parse_args(argv)
    rows, splits = [], {}
    for label, path in SCENARIOS.items():
        obj, xs = fixed_cost(path, a.duration, a.pop)
        best_s, best_p, end_s, end_p = 0.0, 0.0, 0.0, 0.0
        for _ in range(a.repeats):
            rs, end_s = serial(obj, xs)
            rp, end_p = pooled(obj, xs, a.workers)
            best_s, best_p = max(best_s, rs), max(best_p, rp)
        rows.append((label, best_s, best_p, end_s, end_p, obj.scenario["simulation"]["dt"]))
        splits[label] = StepSplit().run(obj, xs[0])
    print(f"fixed-cost candidates: {a.pop} per population, {a.duration:g} s simulated, "
          f"{a.workers} workers")
    print(f"{'scenario':<14} {'dt ms':>6} {'serial eval/s':>13} {'pool eval/s':>12} "
          f"{'efficiency':>10} {'sim s/eval':>10} {'wall s/eval':>11}")
    for label, rs, rp, es, ep, dt in rows:
        print(f"{label:<14} {dt * 1e3:6.2f} {rs:13.2f} {rp:12.2f} {rp / rs:10.2f} {es:10.3f} "
              f"{1 / rs:11.3f}"
              + ("" if not np.isfinite(ep) or abs(ep - es) < 1e-9
                 else f"   (pool sim s/eval {ep:.3f})"))
    print(f"efficiency goal >= {0.9 * a.workers:.1f} (= {a.workers} x 0.9); it needs "
          f"{a.workers} idle cores")
    print("\nper step, µs (one instrumented evaluation):")
    keys = ("shim", "muscle", "controller", "terminate", "python rest", "total")
    print(f"{'scenario':<14}" + "".join(f"{k:>12}" for k in keys) + f"{'outside ms':>12}")
    for label, sp in splits.items():
        print(f"{label:<14}" + "".join(f"{sp[k]:12.1f}" for k in keys)
              + f"{sp['outside loop ms']:12.1f}")


if __name__ == "__main__":
    main()
