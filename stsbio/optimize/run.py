"""One optimization run: CMA-ES + evaluator + results folder + checkpoints + progress.

:class:`Run` exposes the loop one generation at a time (``ask()`` then
``tell(results)``) so that :func:`stsbio.optimize.batch.run_batch` can interleave
several runs; :meth:`Run.run` and :func:`optimize` run it to the end.

Order of work after each generation (what makes ``resume=True`` exact after
``kill -9`` at any instant): tell cma; append the generation's rows to the CSV files
and write a .par on a new best (and call ``on_new_best``); write the checkpoint
atomically; then ``status.json``.  A generation whose checkpoint was not written is
redone on resume, and the rows it had appended are cut off.

With ``CMAESSettings.score_start`` the first generation of a fresh run also evaluates
the start point (one extra candidate handed out by ``ask()``, not told to CMA-ES): it is
the best, generation -1 (``start_<fitness>.par``), until a candidate beats it.

On resume, settings that shape the search (popsize, sigma, seed, bounds handling)
come from the checkpoint; stop settings (max_generations, min_progress, window,
max_errors, cma_stops) are taken from the call, so a finished run can be continued
with a larger ``max_generations``.
"""
from __future__ import annotations

import dataclasses
import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from .checkpoint import load_checkpoint, save_checkpoint
from .cmaes import CMAES, CMAESSettings, relative_progress
from .evaluators import Evaluator, make_evaluator
from .faults import EvalResult, penalize
from .progress import ProgressReporter
from .results import ResultsFolder

__all__ = ["Run", "OptimizationResult", "optimize", "NewBestCallback"]

log = logging.getLogger("stsbio.optimize")

#: Settings that shape the search: on resume they come from the checkpoint.
_SEARCH_SETTINGS = ("popsize", "sigma", "seed", "bounds_handling", "penalty")

#: ``on_new_best(x, fitness, measures, generation, folder)``; folder is None without out_dir.
NewBestCallback = Callable[[np.ndarray, float, dict, int, "Path | None"], None]


@dataclass
class OptimizationResult:
    """What a finished (or stopped) run returns."""

    best_x: np.ndarray | None
    best_fitness: float
    best_generation: int
    best_measures: dict[str, float]
    mean: np.ndarray
    std: np.ndarray
    sigma: float
    generations: int
    evaluations: int
    errors: int
    stop_reason: str | None
    seed: int
    folder: Path | None = None
    history: list[dict] = field(default_factory=list, repr=False)


class Run:
    """One CMA-ES optimization of ``objective`` (see the module docstring).

    ``x0``, ``std``, ``lower``, ``upper``: arrays (or lists) of the parameters' initial
    mean, initial std, and bounds (None: none); ``names``: parameter names for .par
    files (default ``p0, p1, ...``); ``out_dir``: results folder (None: nothing
    written, no checkpoints); ``resume``: continue from ``out_dir``'s checkpoint if it
    has one (else start fresh); without ``resume`` an ``out_dir`` that already holds
    results is an error unless ``overwrite``; ``durable=False`` skips fsync (writes stay
    atomic and survive ``kill -9``, not a power loss).
    """

    def __init__(self, objective: Callable, x0, std=None, *, lower=None, upper=None,
                 names: Sequence[str] | None = None, settings: CMAESSettings | None = None,
                 out_dir=None, scenario_file=None, resume: bool = False, overwrite: bool = False,
                 on_new_best: NewBestCallback | None = None, progress: bool = True,
                 label: str = "", progress_position: int | None = None, use_tqdm: bool | None = None,
                 durable: bool = True, on_generation: Callable[[int], None] | None = None):
        self.objective = objective
        self.settings = settings or CMAESSettings()
        self.cma = CMAES(x0, std, lower, upper, self.settings)
        n = self.cma.n
        self.names = [f"p{i}" for i in range(n)] if names is None else [str(s) for s in names]
        if len(self.names) != n:
            raise ValueError(f"{len(self.names)} names for {n} parameters")
        self.on_new_best = on_new_best
        self.on_generation = on_generation
        self.label = label
        self.history: list[dict] = []
        self.best: dict[str, Any] = {"x": None, "fitness": math.inf, "generation": -1, "measures": {}}
        self.errors = 0
        self.elapsed_before = 0.0
        self.stop_reason: str | None = None
        self.folder = ResultsFolder(out_dir, durable) if out_dir is not None else None
        self.resumed_from: int | None = None
        if self.folder is not None:
            checkpoint = load_checkpoint(self.folder.path) if resume else None
            if checkpoint is not None:
                self._restore(checkpoint)
            elif self.folder.has_results():
                if not (overwrite or resume):
                    raise FileExistsError(f"{self.folder.path} already holds results: pass resume=True to continue "
                                          f"or overwrite=True to start over")
                self.folder.clear()
            self.folder.copy_scenario(scenario_file)
        self._pending: list[np.ndarray] | None = None
        self._start: np.ndarray | None = None
        self._t_start = time.perf_counter()
        self.progress = ProgressReporter(self.settings.max_generations, label, progress, use_tqdm,
                                         position=progress_position)
        self.progress.start(self.cma.generation, self.cma.evaluations)
        if self.resumed_from is not None:
            self.progress.message(f"resumed at generation {self.resumed_from}")
        self.stop_reason = self._stop_reason()
        self._write_status("finished" if self.stop_reason else "running")

    # --- checkpoint ---------------------------------------------------------------------
    def _checkpoint_state(self) -> dict:
        return {"cmaes": self.cma.state(), "history": self.history, "best": self.best, "errors": self.errors,
                "elapsed": self.wall_time, "files": self.folder.files_state() if self.folder else None,
                "meta": {"seed": self.settings.seed, "n": self.cma.n, "names": self.names,
                         "settings": dataclasses.asdict(self.settings)}}

    def _restore(self, ck: dict) -> None:
        if ck["meta"]["n"] != self.cma.n:
            raise ValueError(f"{self.folder.path}: checkpoint has {ck['meta']['n']} parameters, x0 has {self.cma.n}")
        saved = ck["meta"]["settings"]
        self.settings = dataclasses.replace(self.settings, **{k: saved[k] for k in _SEARCH_SETTINGS})
        self.cma.settings = self.settings
        self.cma.restore(ck["cmaes"])
        self.history, self.best, self.errors = ck["history"], ck["best"], ck["errors"]
        self.elapsed_before = ck["elapsed"]
        self.folder.restore_files(ck["files"])
        self.resumed_from = self.cma.generation
        log.info("%s: resumed at generation %d", self.folder.path, self.cma.generation)

    # --- state ----------------------------------------------------------------------------
    @property
    def generation(self) -> int:
        return self.cma.generation

    @property
    def done(self) -> bool:
        return self.stop_reason is not None

    @property
    def wall_time(self) -> float:
        return self.elapsed_before + time.perf_counter() - self._t_start

    def _stop_reason(self) -> str | None:
        if self.settings.max_errors is not None and self.errors > self.settings.max_errors:
            return "max_errors"
        return self.cma.stop_reason([h["best"] for h in self.history])

    def _write_status(self, state: str) -> None:
        if self.folder is None:
            return
        best = self.best
        self.folder.write_status({
            "label": self.label, "state": state, "stop_reason": self.stop_reason, "seed": self.settings.seed,
            "generation": self.generation, "max_generations": self.settings.max_generations,
            "evaluations": self.cma.evaluations, "errors": self.errors,
            "best": best["fitness"] if best["x"] is not None else None, "best_generation": best["generation"],
            "best_par": best.get("par"), "sigma": self.cma.sigma, "wall_time": self.wall_time,
        })

    # --- the loop -------------------------------------------------------------------------
    def ask(self) -> list[np.ndarray]:
        """The candidates of the next generation."""
        if self.done:
            raise RuntimeError(f"run is finished ({self.stop_reason})")
        from .stop import check_stop
        check_stop()
        self._pending = self.cma.ask()
        # the first generation only (a checkpoint, and so a resume, comes after it)
        first = self.settings.score_start and self.generation == 0
        self._start = self.cma.x0.copy() if first else None
        return self._pending if self._start is None else self._pending + [self._start]

    def tell(self, results: Sequence[EvalResult]) -> None:
        """Hand back the evaluated candidates of the last ``ask()`` (same order)."""
        xs, self._pending = self._pending, None
        start, self._start = self._start, None
        if xs is None or len(results) != len(xs) + (start is not None):
            raise RuntimeError("tell() needs one result per candidate of the preceding ask()")
        if start is not None:
            results = list(results)
            self._take_start(start, results.pop())
        g = self.generation
        fitness = penalize(results, self.cma.distances(), self.settings.penalty)
        self.cma.tell(fitness)
        faults = [(i, r.error, r.traceback) for i, r in enumerate(results) if not r.ok]
        self.errors += len(faults)
        who = f"{self.label}: " if self.label else ""
        for i, err, _ in faults:
            log.info("%sgeneration %d candidate %d failed: %s", who, g, i, err)
        if faults:
            log.warning("%sgeneration %d: %d of %d candidates failed (penalized), first: %s", who, g, len(faults),
                        len(results), faults[0][1])
        ok = np.array([r.fitness for r in results if r.ok], dtype=float)
        ib = int(np.argmin(fitness))
        new_best = results[ib].ok and fitness[ib] < self.best["fitness"]
        if new_best:
            self.best = {"x": np.array(xs[ib]), "fitness": float(fitness[ib]), "generation": g,
                         "measures": dict(results[ib].measures)}
        best_list = [h["best"] for h in self.history] + [float(fitness[ib])]
        progress = relative_progress(best_list, self.settings.min_progress_window)
        row = {"generation": g, "evaluations": self.cma.evaluations, "best": float(fitness[ib]),
               "best_so_far": self.best["fitness"] if self.best["x"] is not None else math.nan,
               "median": float(np.median(ok)) if ok.size else math.nan,
               "mean": float(np.mean(ok)) if ok.size else math.nan, "sigma": self.cma.sigma,
               "progress": progress if math.isfinite(progress) else math.nan, "errors": len(faults),
               "wall_time": round(self.wall_time, 3)}
        self.history.append(row)
        if self.folder is not None:
            self._write_files(g, row, results, ib, faults, new_best)
        if new_best:
            self._report_new_best(g)
        if self.on_generation is not None:
            try:
                self.on_generation(g)
            except Exception:  # noqa: BLE001 - an output hook never ends the optimization
                log.exception("on_generation failed at generation %d", g)
        self.stop_reason = self._stop_reason()
        if self.folder is not None:
            save_checkpoint(self.folder.path, self._checkpoint_state(), self.folder.durable)
            self._write_status("finished" if self.done else "running")
        self.progress.update(g + 1, self.cma.evaluations, row["best"], row["median"], row["sigma"])
        if self.done:
            self.progress.message(f"stopped after {self.generation} generations: {self.stop_reason}; "
                                  f"best {self.best['fitness']:.6g} at generation {self.best['generation']}")
            self.progress.close()

    def _take_start(self, x: np.ndarray, result: EvalResult) -> None:
        """The scored start point: the best so far (generation -1), with its .par."""
        if not result.ok:
            log.warning("%sthe start point failed: %s", f"{self.label}: " if self.label else "",
                        result.error)
            return
        self.best = {"x": np.array(x), "fitness": float(result.fitness), "generation": -1,
                     "measures": dict(result.measures)}
        if self.folder is not None:
            path = self.folder.write_par(-1, self.best["fitness"], self.names, x, self.cma.mean,
                                         self.cma.stds)
            self.best["par"] = path.name
        self.progress.message(f"start point: {self.best['fitness']:.6g}")
        self._report_new_best(-1)

    def _report_new_best(self, g: int) -> None:
        if self.on_new_best is None:
            return
        try:
            self.on_new_best(self.best["x"], self.best["fitness"], self.best["measures"], g,
                             self.folder.path if self.folder else None)
        except Exception:  # noqa: BLE001 - an output hook never ends the optimization
            log.exception("on_new_best failed at generation %d", g)

    def _write_files(self, g, row, results, ib, faults, new_best) -> None:
        folder = self.folder
        eval_rows, names = [], {}
        for i, r in enumerate(results):
            eval_rows.append({"generation": g, "index": i, "fitness": r.fitness if r.ok else None,
                              "error": r.error, **r.measures})
            names.update(dict.fromkeys(r.measures))
        folder.write_generation(row, results[ib].measures, eval_rows, names)
        folder.log_errors(g, faults)
        if new_best:
            path = folder.write_par(g, self.best["fitness"], self.names, self.best["x"], self.cma.mean, self.cma.stds)
            self.best["par"] = path.name

    def finish(self, reason: str) -> None:
        """Stop here for a reason of the caller's (a search that drives its own loop with
        ask/tell: stsbio.scenario.seat_lowering), recorded in status.json as finished."""
        self.stop_reason = reason
        self._write_status("finished")
        self.progress.close()

    def step(self, evaluator: Evaluator) -> None:
        """Ask, evaluate with ``evaluator``, tell: one generation."""
        xs = self.ask()
        self.tell(evaluator.evaluate(self.objective, xs))

    def run(self, evaluator: Evaluator) -> OptimizationResult:
        """Run generations until a stop criterion holds."""
        try:
            while not self.done:
                self.step(evaluator)
        except BaseException:
            self._write_status("interrupted")
            self.progress.close()
            raise
        return self.result()

    def result(self) -> OptimizationResult:
        b = self.best
        return OptimizationResult(
            best_x=None if b["x"] is None else np.array(b["x"]), best_fitness=b["fitness"],
            best_generation=b["generation"], best_measures=dict(b["measures"]), mean=self.cma.mean,
            std=self.cma.stds, sigma=self.cma.sigma, generations=self.generation,
            evaluations=self.cma.evaluations, errors=self.errors, stop_reason=self.stop_reason,
            seed=self.settings.seed, folder=self.folder.path if self.folder else None, history=list(self.history))


def optimize(objective: Callable, x0, std=None, *, lower=None, upper=None, names=None,
             settings: CMAESSettings | None = None, evaluator: Evaluator | str | None = None,
             out_dir=None, scenario_file=None, resume: bool = False, overwrite: bool = False,
             on_new_best: NewBestCallback | None = None, progress: bool = True, durable: bool = True,
             on_generation: Callable[[int], None] | None = None,
             **setting_overrides) -> OptimizationResult:
    """Minimize ``objective`` (``x -> float | (float, dict)``) with CMA-ES.

    ``setting_overrides`` replace fields of ``settings`` (e.g. ``popsize=16, seed=3``).
    ``evaluator``: an :class:`~stsbio.optimize.evaluators.Evaluator`, ``"serial"``,
    ``"process"`` or a dask scheduler address; None means a ProcessPoolEvaluator that
    is created and closed here.  See :class:`Run` for the other arguments.
    """
    settings = dataclasses.replace(settings or CMAESSettings(), **setting_overrides)
    run = Run(objective, x0, std, lower=lower, upper=upper, names=names, settings=settings, out_dir=out_dir,
              scenario_file=scenario_file, resume=resume, overwrite=overwrite, on_new_best=on_new_best,
              progress=progress, durable=durable, on_generation=on_generation)
    own = not isinstance(evaluator, Evaluator)
    ev = make_evaluator(evaluator)
    try:
        return run.run(ev)
    finally:
        if own:
            ev.close()
