"""The objective of a scenario: parameters -> simulation -> measures -> fitness.

:class:`SimulationObjective` is what CMA-ES evaluates: ``objective(x) -> (fitness,
measures)`` with ``x`` the free parameters (those with std > 0, in template order).  It is
small and picklable (it carries the scenario, not the model); each process builds the model
and controller once, on first use, and reuses them for every candidate.

:meth:`SimulationObjective.evaluate` runs one full parameter set and returns an
:class:`Evaluation` (fitness, each measure's value and contribution, the trajectory,
whether the run stopped early) — what ``stsbio evaluate`` prints and the results folder's
best trajectory comes from.

A scenario with ``[chair] seat_heights`` is scored on each of those seats (the same
parameters, the seat moved): its fitness is their mean, so that a rise optimized there
stands from all of them (a rise tuned to one seat falls from one 7.5 mm lower).  Its
:class:`Evaluation` is the first (nominal) seat's, with the fitness, values and scores of
every seat, keyed ``"<height>:<measure>"``, each score divided by the number of seats
(so that they still sum to the fitness).

A scenario with ``[robust] offsets = { "P1.duration" = [-0.01] }`` is scored, on each
seat, once more for every offset with that parameter shifted by it (a stand that only holds
after a rise timed to within 10 ms is not one CMA-ES can move: AC_low_r4600); those runs
are keyed ``"<height>@<parameter><offset>:<measure>"`` (``"nominal@..."`` without
seats) and count in the mean like the seats.

A scenario with ``[final] hold = true`` is a final run (thesis 3.4,
:mod:`stsbio.scenario.final_run`): its fitness is the effort measures' scores plus each
other measure's excess over its score at the start (and its margin), ``hold_factor``
times; ``scores`` are then those contributions and ``raw_scores`` the measures' own.

Termination (thesis 3.4): the run stops when the mass centre is below
``[simulation] fall_height`` after ``fall_after`` s (checked every 10 ms).  A run that
stops early, falls or fails numerically is still scored: its measures read what was
simulated (the ``Survival`` and ``PelvisHeight`` measures make an early end costly).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Optional, Sequence, Union

import numpy as np

from .spec import Scenario

__all__ = ["SimulationObjective", "Evaluation", "measure_name"]

_CHECK_EVERY = 10  # steps between termination checks


def measure_name(key: str) -> str:
    """The measure an :class:`Evaluation`'s score key names: the key itself, or the part
    after the last ``:`` of a seat's or shifted run's (``"0.414@P1.duration-0.01:GRF_peak"``)."""
    return key.rsplit(":", 1)[-1]


@dataclass
class Evaluation:
    fitness: float
    values: dict            # measure name -> raw value
    scores: dict            # measure name -> weighted contribution
    status: str
    message: str
    end_time: float
    terminated_early: bool
    trajectory: object = field(repr=False, default=None)
    record: object = field(repr=False, default=None)
    wall_time: float = 0.0
    #: a final run's ([final] hold) measures' own scores; ``scores`` are what they count
    raw_scores: Optional[dict] = None

    def to_json(self) -> dict:
        return {"fitness": self.fitness, "status": self.status, "message": self.message,
                "end_time": self.end_time, "terminated_early": self.terminated_early,
                "measures": {k: {"value": self.values[k], "score": self.scores[k],
                                 **({"raw_score": self.raw_scores[k]} if self.raw_scores
                                    else {})}
                             for k in self.values},
                "wall_time": self.wall_time}


class SimulationObjective:
    """``objective(x) -> (fitness, {measure: value})`` for one scenario."""

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        self._setup = None
        self._held = None  # a final run's: (the start's scores, the effort measures), once
        heights = scenario["chair"].get("seat_heights")
        offsets = scenario["robust"]["offsets"]
        #: one objective per seat of ``[chair] seat_heights`` (None: a single seat)
        self.seats = None if not heights else [
            SimulationObjective(scenario.with_changes(
                chair={"seat_heights": None, "seat_height": h}, robust={"offsets": {}}))
            for h in heights]
        #: every run a candidate is scored by, ``(label, objective, (parameter, offset) or
        #: None)``: each seat, then its ``[robust] offsets`` (None: a single run)
        self.variants = None
        if heights or offsets:
            self.variants = []
            for i, o in enumerate(self.seats or [SimulationObjective(
                    scenario.with_changes(robust={"offsets": {}}))]):
                label = f"{heights[i]:g}" if heights else "nominal"
                self.variants.append((label, o, None))
                self.variants += [(f"{label}@{name}{d:+g}", o, (name, d))
                                  for name, ds in offsets.items() for d in ds]

    def __getstate__(self):
        return {"scenario": self.scenario}

    def __setstate__(self, state):
        self.__init__(state["scenario"])

    # ------------------------------------------------------------------ setup
    @property
    def setup(self):
        if self.variants:
            setup = self.variants[0][1].setup
            unknown = [n for n in self.scenario["robust"]["offsets"] if n not in setup.template]
            if unknown:
                raise ValueError(f"{self.scenario.source or '<scenario>'}: [robust] offsets: "
                                 f"no controller parameter {unknown[0]!r}")
            return setup
        if self._setup is None:
            from .setup import build
            self._setup = build(self.scenario)
        return self._setup

    @property
    def template(self):
        return self.setup.template

    def free_names(self) -> list[str]:
        t = self.template
        return [n for n, f in zip(t.names, t.free) if f]

    def full_values(self, x: Union[np.ndarray, Mapping, None]) -> np.ndarray:
        """All parameter values from free ones (``x``), a name->value map, or None (the
        template's values)."""
        t = self.template
        values = t.value.copy()
        if x is None:
            return values
        if isinstance(x, Mapping):
            for k, v in x.items():
                if k in t:
                    values[t.index(k)] = v
            return values
        x = np.asarray(x, dtype=float)
        if x.shape != (t.n_free,):
            raise ValueError(f"expected {t.n_free} free parameters, got shape {x.shape}")
        values[t.free] = x
        return values

    # --------------------------------------------------------------- evaluation
    def __call__(self, x) -> tuple[float, dict]:
        ev = self.evaluate(x, keep_trajectory=False)
        out = dict(ev.values)
        out["end_time"] = ev.end_time
        return ev.fitness, out

    def evaluate(self, x=None, keep_trajectory: bool = True) -> Evaluation:
        """Simulate parameters ``x`` (see :meth:`full_values`) and score them."""
        ev = self._evaluate(x, keep_trajectory)
        final = self.scenario["final"]
        if not final["hold"]:
            return ev
        from .final_run import held_scores
        if self._held is None:
            self._held = (self._evaluate(None, False).scores,
                          {m.name for m in self.setup.measures if m.effort})
        start, effort = self._held
        ev.raw_scores = ev.scores
        ev.scores = held_scores(ev.scores, start, effort, final["hold_factor"],
                                final["hold_margin"], final["hold_tolerance"])
        ev.fitness = float(sum(ev.scores.values()))
        if not math.isfinite(ev.fitness):
            ev.fitness = math.inf
        return ev

    def _evaluate(self, x, keep_trajectory: bool) -> Evaluation:
        if self.variants:
            return self._evaluate_variants(x, keep_trajectory)
        import time
        from ..control import ReflexController
        from ..control.closed_loop import ReflexControls
        from ..measures import MeasureInput
        from ..simulation import simulate
        wall0 = time.perf_counter()
        s = self.setup
        sim = self.scenario["simulation"]
        names = s.template.names
        params = dict(zip(names, self.full_values(x)))
        controls = ReflexControls(s.model, ReflexController(s.layout, params))
        state = s.initial_state()
        sampler = _JointLoads(s.model, sim["joint_load_every"]) \
            if any(m.needs_joint_loads for m in s.measures) else None
        fall_h, fall_t = sim["fall_height"], sim["fall_after"]
        com = np.empty(3)
        counter = [0]

        def terminate(t, view):
            counter[0] += 1
            if sampler is not None:
                sampler(t, view)
            if counter[0] % _CHECK_EVERY or t < fall_t:
                return False
            s.model._sys.center_of_mass(view.q, com)
            if com[1] < fall_h:
                return f"fell: COM {com[1]:.3f} m < {fall_h} m at t={t:.3f} s"
            return False

        res = simulate(s.model, state, sim["duration"], dt=sim["dt"], controls=controls,
                       terminate=terminate, record_every=sim["record_every"])
        rec = MeasureInput.from_result(s.model, res, sim["duration"],
                                       *(sampler.result() if sampler else (None, None)))
        values, scores = {}, {}
        for m in s.measures:
            v = float(m.value(rec))
            values[m.name] = v
            scores[m.name] = m.score(v)
        fitness = float(sum(scores.values()))
        if not math.isfinite(fitness):
            fitness = math.inf
        status = str(res.status)
        return Evaluation(fitness, values, scores, status, res.message, rec.end_time,
                          rec.end_time < sim["duration"] - 0.5 * sim["dt"],
                          res.trajectory if keep_trajectory else None,
                          rec if keep_trajectory else None, time.perf_counter() - wall0)

    def _shifted(self, x, shift):
        """``x`` as a name -> value map with ``shift`` = (parameter, offset) added."""
        names = self.template.names
        values = dict(zip(names, self.full_values(x)))
        values[shift[0]] += shift[1]
        return values

    def _evaluate_variants(self, x, keep_trajectory: bool) -> Evaluation:
        self.setup  # noqa: B018  (checks the offsets' parameters)
        evs = [o._evaluate(x if shift is None else self._shifted(x, shift),
                          keep_trajectory=keep_trajectory and i == 0)
               for i, (_, o, shift) in enumerate(self.variants)]
        n = len(evs)
        values, scores = {}, {}
        for (label, _, _), ev in zip(self.variants, evs):
            values.update({f"{label}:{k}": v for k, v in ev.values.items()})
            scores.update({f"{label}:{k}": v / n for k, v in ev.scores.items()})
        fitness = float(sum(ev.fitness for ev in evs) / n)
        first = evs[0]
        return Evaluation(fitness, values, scores, first.status, first.message,
                          first.end_time, first.terminated_early, first.trajectory,
                          first.record, sum(ev.wall_time for ev in evs))


class _JointLoads:
    """Samples the integrator's joint reaction loads every ``every`` steps."""

    def __init__(self, model, every: int):
        self.every = max(1, int(every))
        self.t: list[float] = []
        self.rows: list[np.ndarray] = []
        self.k = 0
        self.names: Optional[Sequence[str]] = None

    def __call__(self, t, view):
        self.k += 1
        if self.k % self.every:
            return
        integ = view.integrator
        self.names = integ.joint_names
        self.t.append(t)
        self.rows.append(np.array(integ.joint_reactions(), copy=True))

    def result(self):
        if not self.rows:
            return {}, np.zeros(0)
        arr = np.stack(self.rows)
        return ({n: arr[:, i, :] for i, n in enumerate(self.names)}, np.array(self.t))
