"""Lower the seat under one running CMA-ES search, a little each time the population stands.

A scenario with ``[seat_lowering] to = H`` is optimized this way (``stsbio optimize``,
``stsbio study --optimize``): each candidate is scored on the current seat only (the
scenario's ``[chair] seat_height`` first); when at least ``quorum`` of a generation stands
(:func:`standing`: no fall, the pelvis at least ``stand_height`` m from 1.5 s, no hop the
study report fails) the seat goes down by ``step``, which then grows by :data:`GROW` (at
most :data:`MAX_STEP`); after ``patience`` generations without, the step is halved (at
least :data:`MIN_STEP`) and the seat goes back to that far below the last seat that stood
(a step of MIN_STEP spent: to that seat itself, where the population stood last; AC on
0.4394 m, 0.125 mm below it, had 2 of 960 candidates standing, the median falling at
2.45 s).
Once a generation stands on ``to``, the search goes on there until one candidate stands
with the pelvis at least ``finish_height`` m (the study's 0.88 m; default: the stand
height).

Why not a ladder of restarts (tools/run_seat_ladder.py, each step scored on two seats):
AC's ladder bests stood on the seats they were scored on and not between (AC_low_r4450's
stands on 0.445 and 0.4525 m, sinks on 0.449-0.451 m and falls on 0.443 m), and moving
its parameters by 1 % of their stds made it fall before 3 s: a step's start says little
about the next seat, and each restart threw away the search distribution it had learnt.

The run folder holds the optimizer's files (a checkpoint every generation: rerunning
resumes), ``seat.json`` (the schedule and, per generation, its seat and how many stood),
``standing/`` (best.par, best.sto, best_measures.json of the lowest seat's best standing
candidate), ``finished/`` (the same, of the candidate that finished on ``to``) and, at the
top, a copy of the newer of the two, which a later stage starts from.
"""
from __future__ import annotations

import json
import math
import shutil
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from ..atomic import atomic_path, atomic_write_text

__all__ = ["SeatObjective", "SeatSchedule", "standing", "lower_seat", "one_seat"]

GROW, MAX_STEP, MIN_STEP = 1.25, 0.002, 0.000125


def one_seat(scenario, h: float):
    """``scenario`` on a single seat of ``h`` m, as a plain scenario (no seat lowering)."""
    return scenario.with_changes(chair={"seat_heights": None, "seat_height": float(h)},
                                 seat_lowering={"to": None})


class SeatObjective:
    """``objective(x + [seat]) -> (fitness, measures)``: the scenario on the seat that ends
    the candidate (``seat`` among the measures).  Picklable; each process keeps the
    objectives of the last two seats it saw."""

    def __init__(self, scenario):
        self.scenario = scenario
        self._cache: dict = {}

    def __getstate__(self):
        return {"scenario": self.scenario}

    def __setstate__(self, state):
        self.__init__(state["scenario"])

    def objective(self, h: float):
        from .objective import SimulationObjective
        key = round(float(h), 7)
        if key not in self._cache:
            while len(self._cache) >= 2:
                self._cache.pop(next(iter(self._cache)))
            self._cache[key] = SimulationObjective(one_seat(self.scenario, key))
        return self._cache[key]

    def __call__(self, x_seat) -> tuple[float, dict]:
        x_seat = np.asarray(x_seat, dtype=float)
        ev = self.objective(x_seat[-1]).evaluate(x_seat[:-1], keep_trajectory=False)
        return ev.fitness, dict(ev.values, end_time=ev.end_time, seat=float(x_seat[-1]))


def stands_floor(scenario) -> float:
    """The ``min_height`` of the scenario's ``stands_through`` measure (PelvisHeight, the
    largest shortfall below it from 1.5 s: what :func:`standing` reads the pelvis from)."""
    for m in scenario.measures:
        if m.get("name") == "stands_through" and m["type"] == "PelvisHeight":
            return float(m["min_height"])
    raise ValueError(f"{scenario.source or scenario.name}: [seat_lowering] needs a "
                     "PelvisHeight measure named stands_through (aggregate = \"max\")")


def standing(measures: dict, height: float, floor: float) -> bool:
    """A candidate's measures say: no fall to the end (Survival 0: the time not reached),
    the pelvis at least ``height`` m from 1.5 s on (stands_through, its largest shortfall
    below ``floor``) and, where the scenario charges a ``flight``, no hop the study's
    report would fail (FLIGHT_MIN s off the ground)."""
    from ..study.acceptance import FLIGHT_MIN
    shortfall = measures.get("stands_through")
    if shortfall is None or "Survival" not in measures:
        raise ValueError("[seat_lowering] needs the Survival and stands_through measures")
    return (measures["Survival"] == 0.0 and shortfall <= floor - height + 1e-12
            and measures.get("flight", 0.0) < FLIGHT_MIN)


@dataclass
class SeatSchedule:
    """Where the seat is, how far it goes down next, and what each generation saw."""

    seat: float
    target: float
    step: float
    last_standing: float | None = None  # the lowest seat a generation stood on
    fails: int = 0
    finished: bool = False  # a candidate stood on the target with the finish height
    history: list = field(default_factory=list)

    @property
    def at_target(self) -> bool:
        """A generation has stood on the target: the search only finishes there now."""
        return self.last_standing is not None and self.last_standing <= self.target + 1e-9

    def after(self, generation: int, n_standing: int, quorum: int, patience: int,
              n_finished: int = 0) -> bool:
        """Update after a generation with ``n_standing`` candidates standing on ``seat``
        (``n_finished`` of them with the finish height); True if it met the quorum (the
        seat then goes down) or, at the target, if one finished."""
        self.history.append({"generation": generation, "seat": self.seat,
                             "standing": n_standing, "finished": n_finished,
                             "step": self.step})
        if self.at_target:
            self.finished = self.finished or n_finished > 0
            return n_finished > 0
        if n_standing >= quorum:
            self.last_standing, self.fails = self.seat, 0
            self.step = min(self.step * GROW, MAX_STEP)
            self.seat = max(self.target, self.seat - self.step)
            return True
        self.fails += 1
        if self.fails >= patience and self.last_standing is not None:
            if self.step > MIN_STEP:
                self.step = max(self.step / 2, MIN_STEP)
                self.seat = max(self.target, self.last_standing - self.step)
            else:       # stuck a step below: stand on the last seat that stood again first
                self.seat = self.last_standing
            self.fails = 0
        return False

    def save(self, path: Path) -> None:
        atomic_write_text(path, json.dumps(asdict(self), indent=1) + "\n")

    @classmethod
    def load(cls, path: Path) -> "SeatSchedule":
        return cls(**json.loads(path.read_text()))


def _m(h) -> str:
    return "none" if h is None else f"{h:.5f} m"


def lower_seat(scenario, folder: Path, *, seed=None, workers=None, max_generations=None,
               evaluator=None, log=print):
    """Optimize ``scenario`` (with ``[seat_lowering] to``) into ``folder``, resuming it,
    until a candidate finishes on the target; returns the run's
    :class:`~stsbio.optimize.OptimizationResult` (its best is the lowest fitness on any
    seat: read ``standing/`` and ``finished/``) and the :class:`SeatSchedule`."""
    from ..optimize import Run
    from .optimization import (announce_search, cmaes_settings, prepare_folder,
                               scenario_evaluator, write_best)
    cfg = scenario["seat_lowering"]
    start, target = scenario["chair"]["seat_height"], cfg["to"]
    floor = stands_floor(scenario)
    finish = cfg["finish_height"] if cfg["finish_height"] is not None else cfg["stand_height"]
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "seat.json"
    sched = (SeatSchedule.load(path) if path.is_file() and (folder / "checkpoint.pkl").is_file()
             else SeatSchedule(seat=start, target=target, step=cfg["step"]))
    prepare_folder(scenario, folder)
    here = SeatObjective(scenario)     # this process's: the template and each best's replay
    first = here.objective(start)
    announce_search(first, scenario.name, log)
    t = first.template
    opt = scenario["optimizer"]
    # the fitness rises as the seat goes down: no stop for lack of progress
    settings = cmaes_settings(opt, opt["seed"] if seed is None else seed, max_generations,
                              min_progress=0.0)
    run = Run(SeatObjective(scenario), t.mean[t.free], t.std[t.free], lower=t.min[t.free],
              upper=t.max[t.free], names=first.free_names(), settings=settings,
              out_dir=folder, resume=True, progress=False)
    need = max(1, math.ceil(cfg["quorum"] * settings.popsize))
    ev = scenario_evaluator(opt, evaluator, workers)
    try:
        while not (sched.finished or run.done):
            h, g, last = sched.seat, run.generation, sched.at_target
            xs = run.ask()
            results = ev.evaluate(run.objective, [np.append(x, h) for x in xs])
            run.tell(results)
            up = [i for i, r in enumerate(results)
                  if r.ok and standing(r.measures, cfg["stand_height"], floor)]
            high = [i for i in up if standing(results[i].measures, finish, floor)]
            if sched.after(g, len(up), need, cfg["patience"], len(high)):
                best = min(high if last else up, key=lambda i: results[i].fitness)
                out = folder / ("finished" if last else "standing")
                out.mkdir(exist_ok=True)
                write_best(here.objective(h), xs[best], out, g)
                for name in ("best.par", "best.sto", "best_measures.json"):
                    with atomic_path(folder / name) as tmp:
                        shutil.copyfile(out / name, tmp)
            sched.save(path)
            log(f"{time.strftime('%H:%M:%S')} gen {g}: seat {h:.5f} m, {len(up)}/{len(xs)} "
                f"stand ({len(high)} finish), best {min(r.fitness for r in results):.1f}; "
                f"next {sched.seat:.5f} m (lowest standing {_m(sched.last_standing)})")
        if sched.finished:
            run.finish(f"stood on the {target} m seat with the pelvis at least {finish} m")
        else:
            log(f"stopped at generation {run.generation}: lowest seat stood "
                f"{_m(sched.last_standing)}, target {target} m")
    finally:
        ev.close()
    return run.result(), sched
