"""Lower the seat under one running CMA-ES search, a little each time the population stands.

    python tools/lower_seat.py SCENARIO --init PAR [--from 0.445] --to 0.414 --out FOLDER
        [--step 0.0005] [--quorum 0.25] [--patience 6] [--stand-height 0.85]
        [--finish-height 0.88] [--duration 3.25] [--max-generations 400] [--workers 2]

The seat ladder (tools/run_seat_ladder.py) restarts CMA-ES at every step, each scored on two
seats 7.5 mm (3.75 mm) apart.  AC's solutions stood on the seats they were scored on and
not between: AC_low_r4450's best stands on 0.445 and 0.4525 m but sinks to 0.77-0.81 m on
0.449-0.451 m and falls on 0.443 m (session 22), so a step's start says little about the
next seat, and each restart throws away the search distribution the last step had learnt.
Here one search goes on while its seat is lowered (a continuation, as in homotopy
methods): each candidate is scored on the current seat only (``SCENARIO``'s measures, its
``[chair]`` replaced by that one seat); when at least ``--quorum`` of a generation stands
(no fall, the pelvis at least ``--stand-height`` m from 1.5 s: default run_seat_ladder's
STAND_HEIGHT) the seat goes down by the step, which then grows by ``GROW`` (at most
``MAX_STEP``); after ``--patience`` generations without, the step is halved (at least
``MIN_STEP``) and the seat goes back to that far below the last seat that stood.  Once a
generation stands on ``--to``, the search goes on there until one candidate stands with
the pelvis at least ``--finish-height`` m (the study's 0.88 m; default: the stand height).

``--duration`` simulates each candidate longer than the scenario does, so that "stands"
holds with a margin.  AC's solutions stood only just: AC_low_r4450's best falls before
3 s when its parameters move by 1 % of their stds, and each best of this search on 0.438 m
fell 0.04-0.14 s after the 3 s it was scored on, each mm of seat lower bringing the fall
0.15-0.3 s earlier; so a population that stands to 3 s on one seat falls on the next.

``FOLDER`` holds the run (stsbio.optimize's checkpoint every generation: rerunning the same
command resumes), ``seat.json`` (the schedule and, per generation, its seat and how many
stood), ``standing/`` (best.par, best.sto, best_measures.json of the lowest seat's best
standing candidate) and, once it is found, ``finished/`` (the same, of the candidate that
stood on ``--to`` with the finish height).
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from make_sts3d_scenarios import STANDS_THROUGH  # noqa: E402
from run_seat_ladder import STAND_HEIGHT  # noqa: E402

GROW, MAX_STEP, MIN_STEP = 1.25, 0.002, 0.000125


def one_seat(scenario, h: float):
    """``scenario`` on a single seat of ``h`` m."""
    return scenario.with_changes(chair={"seat_heights": None, "seat_height": float(h)})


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
        from stsbio.scenario import SimulationObjective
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


def standing(measures: dict, height: float) -> bool:
    """A candidate's measures say: no fall to the end (Survival 0: the time not reached),
    the pelvis at least ``height`` m from 1.5 s on (stands_through: its largest shortfall
    below STANDS_THROUGH's min_height) and, where the scenario charges a ``flight``, no
    hop the study's report would fail (FLIGHT_MIN s off the ground)."""
    from stsbio.study.acceptance import FLIGHT_MIN
    shortfall = measures.get(STANDS_THROUGH["name"])
    if shortfall is None or "Survival" not in measures:
        raise ValueError("the scenario needs its Survival and stands_through measures")
    return (measures["Survival"] == 0.0
            and shortfall <= STANDS_THROUGH["min_height"] - height + 1e-12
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
        ok = n_standing >= quorum
        if ok:
            self.last_standing, self.fails = self.seat, 0
            self.step = min(self.step * GROW, MAX_STEP)
            self.seat = max(self.target, self.seat - self.step)
        else:
            self.fails += 1
            if self.fails >= patience and self.last_standing is not None:
                self.step = max(self.step / 2, MIN_STEP)
                self.seat = max(self.target, self.last_standing - self.step)
                self.fails = 0
        return ok

    def save(self, path: Path) -> None:
        from stsbio.atomic import atomic_write_text
        atomic_write_text(path, json.dumps(asdict(self), indent=1) + "\n")

    @classmethod
    def load(cls, path: Path) -> "SeatSchedule":
        return cls(**json.loads(path.read_text()))


def lower(scenario, folder: Path, start: float, target: float, step: float, quorum: float,
          patience: int, max_generations: int, workers: int, stand_height: float = STAND_HEIGHT,
          finish_height: float | None = None, log=print) -> SeatSchedule:
    """Run the search in ``folder`` (resuming it) until a candidate stands on ``target``
    with ``finish_height`` (None: ``stand_height``)."""
    from stsbio.optimize import CMAESSettings, Run, make_evaluator
    from stsbio.scenario import SimulationObjective, prepare_folder, write_best
    if not target < start:
        raise SystemExit(f"--to {target} must be below --from {start}")
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "seat.json"
    sched = (SeatSchedule.load(path) if path.is_file() and (folder / "checkpoint.pkl").is_file()
             else SeatSchedule(seat=start, target=target, step=step))
    first = one_seat(scenario, start)
    prepare_folder(first, folder)
    t = SimulationObjective(first).template
    opt = scenario["optimizer"]
    settings = CMAESSettings(popsize=opt["popsize"], sigma=opt["sigma"], seed=opt["seed"],
                             max_generations=max_generations, min_progress=0.0,
                             min_progress_window=opt["min_progress_window"])
    names = [n for n, f in zip(t.names, t.free) if f]
    run = Run(SeatObjective(scenario), t.mean[t.free], t.std[t.free], lower=t.min[t.free],
              upper=t.max[t.free], names=names, settings=settings, out_dir=folder,
              resume=True, progress=False)
    need = max(1, math.ceil(quorum * settings.popsize))
    finish = stand_height if finish_height is None else finish_height
    ev = make_evaluator("process", max_workers=workers)
    try:
        while not (sched.finished or run.done):
            h, g, last = sched.seat, run.generation, sched.at_target
            xs = run.ask()
            results = ev.evaluate(run.objective, [np.append(x, h) for x in xs])
            run.tell(results)
            up = [i for i, r in enumerate(results)
                  if r.ok and standing(r.measures, stand_height)]
            high = [i for i in up if standing(results[i].measures, finish)]
            if sched.after(g, len(up), need, patience, len(high)):
                best = min(high if last else up, key=lambda i: results[i].fitness)
                out = folder / ("finished" if last else "standing")
                out.mkdir(exist_ok=True)
                write_best(SimulationObjective(one_seat(scenario, h)), xs[best], out, g)
            sched.save(path)
            log(f"{time.strftime('%H:%M:%S')} gen {g}: seat {h:.5f} m, {len(up)}/{len(xs)} "
                f"stand ({len(high)} finish), best {min(r.fitness for r in results):.1f}; "
                f"next {sched.seat:.5f} m "
                f"(lowest standing {_m(sched.last_standing)})")
    finally:
        ev.close()
    if not sched.finished:
        log(f"stopped at generation {run.generation}: lowest seat stood "
            f"{_m(sched.last_standing)}, target {target} m")
    return sched


def _m(h) -> str:
    return "none" if h is None else f"{h:.5f} m"


def main(argv=None) -> None:
    from stsbio.scenario import load_scenario
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("scenario", help="a stage scenario (its measures, search and optimizer)")
    p.add_argument("--init", type=Path, required=True, help="the start .par (stands on --from)")
    p.add_argument("--from", dest="start", type=float,
                   help="first seat (m; default: the scenario's [chair] seat_height)")
    p.add_argument("--to", dest="target", type=float, required=True, help="last seat (m)")
    p.add_argument("--out", type=Path, required=True, help="results folder (resumed)")
    p.add_argument("--step", type=float, default=0.0005, help="first step down (m)")
    p.add_argument("--quorum", type=float, default=0.25,
                   help="fraction of a generation that must stand to go down")
    p.add_argument("--patience", type=int, default=6,
                   help="generations without the quorum before the step is halved")
    p.add_argument("--stand-height", type=float, default=STAND_HEIGHT,
                   help="the lowest pelvis from 1.5 s a standing candidate has while lowering")
    p.add_argument("--finish-height", type=float,
                   help="... and on the target, to finish (default: --stand-height)")
    p.add_argument("--duration", type=float,
                   help="simulated time (s) instead of the scenario's: stand with a margin")
    p.add_argument("--max-generations", type=int, default=400)
    p.add_argument("--workers", type=int, default=2)
    a = p.parse_args(argv)
    sc = load_scenario(a.scenario).with_changes(controller={"init": str(a.init.resolve())})
    start = a.start if a.start is not None else sc["chair"].get("seat_height")
    if start is None:
        raise SystemExit(f"{a.scenario}: no [chair] seat_height: give --from")
    if a.duration is not None:
        sc = sc.with_changes(simulation={"duration": a.duration})
    sched = lower(sc, a.out, start, a.target, a.step, a.quorum, a.patience,
                  a.max_generations, a.workers, a.stand_height, a.finish_height,
                  log=lambda s: print(s, flush=True))
    raise SystemExit(0 if sched.finished else 1)


if __name__ == "__main__":
    main()
