"""Optimize a scenario's controller with CMA-ES: one run or several seeds as a batch.

``optimize_scenario(scenario, out_dir, seeds=(1,), ...)`` wires a
:class:`~stsbio.scenario.SimulationObjective` to :mod:`stsbio.optimize` (checkpoints every
generation, ``resume`` after an interruption, a .par at each new best).  Each run's folder
also gets:

* ``scenario.toml`` — the scenario as run (its ``init`` .par copied beside it as
  ``init.par``, a ``[search] arms_from`` one as ``arms_from.par``), so
  ``stsbio evaluate <folder>/scenario.toml --par <best>.par`` replays it;
* ``best.par`` — every controller parameter (the free ones at the best candidate; the
  scenario's later runs can start from it, as the thesis warm-started its conditions);
* ``best.sto`` — the best candidate's trajectory at 100 Hz (coordinates in degrees, as
  OpenSim writes motions), and ``best_measures.json`` — its measure breakdown.

The best trajectory is re-simulated in the main process when a new best appears (at most
once every ``best_every`` seconds) and once more at the end (also when the run is
interrupted), so it always matches the last ``.par``.
"""
from __future__ import annotations

import json
import logging
import shutil
import sys
import time
from pathlib import Path
from typing import Optional, Sequence, Union

import numpy as np

from ..atomic import atomic_path, atomic_write_text
from .objective import SimulationObjective
from .spec import Scenario

log = logging.getLogger(__name__)

__all__ = ["optimize_scenario", "write_best", "prepare_folder", "compact"]

#: rows per second of the trajectories a results folder keeps (SCONE writes 100 Hz)
COMPACT_RATE = 100.0


def compact(trajectory, rate: float = COMPACT_RATE):
    """A copy of ``trajectory`` at about ``rate`` rows per second (last row kept)."""
    from ..simulation.trajectory import Trajectory, sample_rows
    rows = sample_rows(trajectory.time, 1.0 / rate)
    data = trajectory.to_numpy()[rows]
    return Trajectory(trajectory.channels, data, rotational=trajectory.rotational,
                      name=trajectory.name, groups=trajectory.groups)


def prepare_folder(scenario: Scenario, folder: Path) -> None:
    """Write ``scenario.toml`` (and ``init.par``, and ``arms_from.par`` where ``[search]``
    names one) into a run folder, so that it replays from the folder alone."""
    folder.mkdir(parents=True, exist_ok=True)
    sc = scenario
    # the start files travel with the run: (section, key, the copy's name)
    for section, key, name in (("controller", "init", "init.par"),
                               ("search", "arms_from", "arms_from.par")):
        src = scenario.path(scenario[section][key])
        if src is not None:
            with atomic_path(folder / name) as tmp:
                shutil.copyfile(src, tmp)
            sc = sc.with_changes(**{section: {key: name}})
    model = scenario["model"]["file"]
    local = scenario.path(model)
    if local is not None and local.exists():
        sc = sc.with_changes(model={"file": str(local.resolve())})
    atomic_write_text(folder / "scenario.toml", sc.to_toml())


def write_best(objective: SimulationObjective, x, folder: Path, generation: int) -> dict:
    """Re-simulate ``x`` and write ``best.sto`` and ``best_measures.json`` into ``folder``."""
    ev = objective.evaluate(x)
    compact(ev.trajectory).write_sto(folder / "best.sto", in_degrees=True)
    best = objective.template.copy()
    best.value[:] = objective.full_values(x)
    best.write_par(folder / "best.par")
    info = dict(ev.to_json(), generation=generation)
    atomic_write_text(folder / "best_measures.json", json.dumps(info, indent=2) + "\n")
    return info


def cmaes_settings(opt: dict, seed, max_generations=None, **changes):
    """The CMA-ES settings of a scenario's ``[optimizer]`` (``max_generations``: None keeps
    the scenario's; ``changes`` replace fields)."""
    from ..optimize import CMAESSettings
    return CMAESSettings(**dict(
        dict(popsize=opt["popsize"], sigma=opt["sigma"], seed=int(seed),
             max_generations=max_generations or opt["max_generations"],
             min_progress=opt["min_progress"], min_progress_window=opt["min_progress_window"],
             max_errors=opt["max_errors"], score_start=opt["score_start"]), **changes))


def scenario_evaluator(opt: dict, evaluator=None, workers=None):
    """The evaluator a run uses: ``evaluator`` or ``[optimizer] evaluator``, with
    ``workers`` (or ``[optimizer] workers``) processes where it is a process pool."""
    from ..optimize import make_evaluator
    kind = evaluator or opt["evaluator"]
    n = workers or opt["workers"]
    return make_evaluator(kind, **({"max_workers": n} if kind in (None, "process") and n
                                   else {}))


class _BestWriter:
    def __init__(self, objective: SimulationObjective, every: float):
        self.objective, self.every = objective, every
        self.last: dict = {}
        self.pending: dict = {}

    def __call__(self, x, fitness, measures, generation, folder):
        if folder is None:
            return
        key = str(folder)
        self.pending[key] = (np.array(x), generation, Path(folder))
        if self._due(key):
            self.flush(key)

    def _due(self, key) -> bool:
        return time.monotonic() - self.last.get(key, -1e9) >= self.every

    def tick(self, generation=None):
        """After each generation: write a best that has waited ``every`` s (a run whose last
        new best came within ``every`` s of the one before must not keep best.par stale
        until it ends)."""
        for k in [k for k in self.pending if self._due(k)]:
            self.flush(k)

    def flush(self, key=None):
        for k in ([key] if key else list(self.pending)):
            if k in self.pending:
                x, g, folder = self.pending.pop(k)
                write_best(self.objective, x, folder, g)
                self.last[k] = time.monotonic()


def announce_search(objective: SimulationObjective, name: str, say=None) -> None:
    """Before the first generation: warn of what the init's std column holds
    (``Setup.notes``) and ``say`` (a print-like callable, or None) how many parameters are
    searched."""
    t = objective.template
    for note in objective.setup.notes:
        log.warning("%s", note)
    if say is not None:
        say(f"{name}: searching {int(t.free.sum())} of {len(t.names)} parameters")


def optimize_scenario(scenario: Scenario, out_dir: Union[str, Path, None],
                      seeds: Sequence[int] = (1,), *, evaluator=None, workers=None,
                      resume: bool = False, overwrite: bool = False,
                      max_generations: Optional[int] = None, progress: bool = True,
                      best_every: float = 60.0):
    """Optimize; returns an :class:`~stsbio.optimize.OptimizationResult` (one seed) or a
    :class:`~stsbio.optimize.BatchResult` (several)."""
    from ..optimize import optimize, run_batch
    if scenario["seat_lowering"]["to"] is not None:
        return _lower_seat(scenario, out_dir, seeds, evaluator, workers, max_generations,
                           progress)
    opt = scenario["optimizer"]
    objective = SimulationObjective(scenario)
    t = objective.template
    free = t.free
    announce_search(objective, scenario.name,
                    (lambda m: print(m, file=sys.stderr, flush=True)) if progress else None)
    settings = cmaes_settings(opt, seeds[0], max_generations)
    ev = scenario_evaluator(opt, evaluator, workers)
    root = Path(out_dir) if out_dir is not None else None
    writer = _BestWriter(objective, best_every)
    common = dict(lower=t.min[free], upper=t.max[free], names=objective.free_names(),
                  settings=settings, evaluator=ev, resume=resume, overwrite=overwrite,
                  on_new_best=writer, progress=progress, on_generation=writer.tick)
    try:
        if len(seeds) == 1:
            if root is not None:
                prepare_folder(scenario, root)
            result = optimize(objective, t.mean[free], t.std[free], out_dir=root, **common)
        else:
            if root is not None:
                for s in seeds:
                    prepare_folder(scenario, root / f"seed_{s}")
            result = run_batch(objective, t.mean[free], t.std[free], seeds=list(seeds),
                               out_dir=root, **common)
        return result
    finally:
        # also when interrupted (Ctrl-C, or SIGTERM through the command line): the newest
        # best waits for best_every seconds, and best.par must not lag the numbered .par
        try:
            writer.flush()
        finally:
            ev.close()


def _lower_seat(scenario, out_dir, seeds, evaluator, workers, max_generations, progress):
    """``[seat_lowering]``: one search whose seat goes down as it stands."""
    from .seat_lowering import lower_seat
    if out_dir is None or len(seeds) != 1:
        raise ValueError(f"{scenario.source or scenario.name}: [seat_lowering] runs one seed "
                         "into a results folder (its schedule lives there)")
    result, _ = lower_seat(scenario, Path(out_dir), seed=seeds[0], workers=workers,
                           evaluator=evaluator, max_generations=max_generations,
                           log=(lambda s: print(s, flush=True)) if progress else (lambda s: None))
    return result
