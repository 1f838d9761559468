"""``stsbio optimize SCENARIO [--runs N] [--out DIR] [--resume]``: CMA-ES on a scenario.

One run per seed (``--runs 4`` = seeds 1..4, or ``--seeds 3 7``), evaluated in a process
pool (``--workers``), or on a dask.distributed scheduler (``--scheduler tcp://host:8786``).
Progress (generation, best, median, ETA) goes to stderr; every generation is checkpointed,
so ``--resume`` continues a run that was interrupted, even by kill -9.
"""
from __future__ import annotations

import signal
import sys
import time
from pathlib import Path


def add_parser(sub) -> None:
    p = sub.add_parser("optimize", help="optimize a scenario's controller with CMA-ES")
    p.add_argument("scenario", help="scenario .toml file")
    p.add_argument("--out", help="results folder (default: results/<scenario name>)")
    p.add_argument("--runs", type=int, default=1, help="number of seeds (1..N)")
    p.add_argument("--seeds", type=int, nargs="+", help="explicit seeds (overrides --runs)")
    p.add_argument("--workers", type=int, help="processes evaluating candidates")
    p.add_argument("--scheduler", help="dask.distributed scheduler address (tcp://...)")
    p.add_argument("--serial", action="store_true", help="evaluate in this process")
    p.add_argument("--max-generations", type=int, help="override [optimizer] max_generations")
    p.add_argument("--init", help="start from this .par (its 'best' values become the mean; "
                   "overrides [controller] init): warm-start from an earlier result")
    p.add_argument("--sigma", type=float, help="override [optimizer] sigma")
    p.add_argument("--popsize", type=int, help="override [optimizer] popsize")
    p.add_argument("--score-start", action="store_true",
                   help="also evaluate the start point: the run's best until a candidate "
                   "beats it ([optimizer] score_start)")
    p.add_argument("--resume", action="store_true", help="continue from the checkpoints")
    p.add_argument("--overwrite", action="store_true", help="replace an existing results folder")
    p.add_argument("--quiet", action="store_true", help="no progress lines")


def _terminate(signum, frame):
    from ..optimize.stop import request_stop
    request_stop(128 + signum)   # should this exit be lost, the next generation stops
    raise SystemExit(128 + signum)


def _interrupt(signum, frame):
    from ..optimize.stop import request_stop
    request_stop(128 + signum, interrupt=True)   # the same, for Ctrl-C
    raise KeyboardInterrupt


def run(args) -> int:
    from ..scenario import load_scenario, optimize_scenario
    sc = load_scenario(args.scenario)
    if args.init:
        sc = sc.with_changes(controller={"init": str(Path(args.init).resolve())})
    if args.sigma:
        sc = sc.with_changes(optimizer={"sigma": args.sigma})
    if args.popsize:
        sc = sc.with_changes(optimizer={"popsize": args.popsize})
    if args.score_start:
        sc = sc.with_changes(optimizer={"score_start": True})
    seeds = args.seeds or list(range(1, max(1, args.runs) + 1))
    out = Path(args.out) if args.out else Path("results") / sc.name
    evaluator = args.scheduler or ("serial" if args.serial else None)
    t0 = time.time()
    # SIGTERM (kill, pkill, a cluster's time limit) ends the run like Ctrl-C: the cleanup
    # writes the newest best before the process goes (kill -9 still leaves the checkpoint);
    # both handlers also ask for a stop, in case their exception is lost (optimize.stop)
    previous = signal.signal(signal.SIGTERM, _terminate)
    previous_int = signal.signal(signal.SIGINT, _interrupt)
    try:
        res = optimize_scenario(sc, out, seeds, evaluator=evaluator, workers=args.workers,
                                resume=args.resume, overwrite=args.overwrite,
                                max_generations=args.max_generations, progress=not args.quiet)
    except KeyboardInterrupt:
        # Ctrl-C: the run's status.json says "interrupted" and its checkpoint stands
        print(f"\ninterrupted; the checkpoints in {out} stand: rerun the same command with "
              "--resume to continue", file=sys.stderr)
        return 128 + signal.SIGINT
    finally:
        signal.signal(signal.SIGTERM, previous)
        signal.signal(signal.SIGINT, previous_int)
        from ..optimize.stop import clear_stop
        clear_stop()
    results = res.runs if hasattr(res, "runs") else [res]
    for s, r in zip(seeds, results):
        print(f"seed {s}: best {r.best_fitness:.6g} at generation {r.best_generation} "
              f"({r.generations} generations, {r.evaluations} evaluations)")
    print(f"results in {out}  ({time.time() - t0:.0f} s)", file=sys.stderr)
    return 0
