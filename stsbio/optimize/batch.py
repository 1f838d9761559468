"""Several seeds of one optimization as a batch (SCONE: "several runs from one init").

:func:`run_batch` runs the same objective from the same ``x0``/``std`` once per seed,
each in its own results subfolder ``<out_dir>/seed_<seed>/`` (a complete results
folder, see :mod:`stsbio.optimize.results`), and keeps ``<out_dir>/runs.json``
(atomically rewritten after every generation) with each run's folder, state,
generation, best fitness and stop reason.

``concurrent=True`` (default): the runs advance in lockstep, one generation of every
unfinished run per round, and all their candidates (``len(seeds) * popsize``) go to
the evaluator in a single call, so a pool or dask cluster with more workers than one
population keeps busy.  Each run's randomness is its own (see
:mod:`stsbio.optimize.cmaes`), so a run's results are identical to running that seed
alone.  A run that stops drops out; the rest continue.
``concurrent=False``: the seeds run one after another over the same evaluator.

``resume=True`` resumes every run from its own checkpoint (runs without one start).
"""
from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

from ..atomic import atomic_write_text
from .cmaes import CMAESSettings
from .evaluators import Evaluator, make_evaluator
from .run import NewBestCallback, OptimizationResult, Run

__all__ = ["run_batch", "BatchResult"]


@dataclass
class BatchResult:
    runs: list[OptimizationResult]
    folder: Path | None

    @property
    def best(self) -> OptimizationResult:
        """The run with the lowest best fitness."""
        return min(self.runs, key=lambda r: r.best_fitness)


def _summary(runs: Sequence[Run], root: Path | None) -> list[dict]:
    out = []
    for r in runs:
        b = r.best
        out.append({"seed": r.settings.seed,
                    "folder": str(r.folder.path.relative_to(root)) if (r.folder and root) else None,
                    "state": "finished" if r.done else "running", "stop_reason": r.stop_reason,
                    "generation": r.generation, "evaluations": r.cma.evaluations, "errors": r.errors,
                    "best": b["fitness"] if b["x"] is not None else None, "best_generation": b["generation"],
                    "best_par": b.get("par")})
    return out


def _write_runs(runs: Sequence[Run], root: Path | None, durable: bool) -> None:
    if root is not None:
        atomic_write_text(root / "runs.json", json.dumps({"runs": _summary(runs, root)}, indent=2) + "\n", durable)


def run_batch(objective: Callable, x0, std=None, seeds: Sequence[int] = (1, 2, 3, 4), *,
              lower=None, upper=None, names=None, settings: CMAESSettings | None = None,
              evaluator: Evaluator | str | None = None, out_dir=None, scenario_file=None,
              resume: bool = False, overwrite: bool = False, concurrent: bool = True,
              on_new_best: NewBestCallback | None = None, progress: bool = True, durable: bool = True,
              on_generation=None, **setting_overrides) -> BatchResult:
    """Optimize ``objective`` once per seed; see the module docstring.

    Arguments as for :func:`stsbio.optimize.run.optimize`; ``settings.seed`` is replaced
    by each seed.  Returns a :class:`BatchResult` (results in the order of ``seeds``).
    """
    if len(set(seeds)) != len(seeds):
        raise ValueError(f"seeds must be distinct, got {list(seeds)}")
    base = dataclasses.replace(settings or CMAESSettings(), **setting_overrides)
    root = Path(out_dir) if out_dir is not None else None
    if root is not None:
        root.mkdir(parents=True, exist_ok=True)
    own = not isinstance(evaluator, Evaluator)
    ev = make_evaluator(evaluator)

    def make(i: int, seed: int) -> Run:
        return Run(objective, x0, std, lower=lower, upper=upper, names=names,
                   settings=dataclasses.replace(base, seed=seed),
                   out_dir=root / f"seed_{seed}" if root is not None else None, scenario_file=scenario_file,
                   resume=resume, overwrite=overwrite, on_new_best=on_new_best, progress=progress,
                   label=f"seed {seed}", progress_position=i if concurrent else None, durable=durable,
                   on_generation=on_generation)

    try:
        if concurrent:
            runs = [make(i, s) for i, s in enumerate(seeds)]
            _write_runs(runs, root, durable)
            while True:
                active = [r for r in runs if not r.done]
                if not active:
                    break
                batches = [r.ask() for r in active]
                results = ev.evaluate(objective, [x for b in batches for x in b])
                k = 0
                for r, b in zip(active, batches):
                    r.tell(results[k:k + len(b)])
                    k += len(b)
                _write_runs(runs, root, durable)
        else:
            runs = []
            for i, s in enumerate(seeds):
                run = make(i, s)
                runs.append(run)
                _write_runs(runs, root, durable)
                while not run.done:
                    run.step(ev)
                    _write_runs(runs, root, durable)
        return BatchResult([r.result() for r in runs], root)
    finally:
        if own:
            ev.close()
