"""MuscleActivationRange: named muscles' activations kept within a range over a window.

A shaping term, not an effort measure: it asks a search to leave one muscle group quiet
(or active) when the objective's own terms give CMA-ES no gradient towards it, e.g. the
hamstrings, whose pull at seat-off adds to the knee's load twice (their own force and the
vasti's against them), while the gluteus maximus can extend the hip without loading the
knee.  Each sample costs SCONE's range penalty (:class:`~stsbio.measures.RangePenalty`) on
each named muscle's activation, summed over the muscles; the window's samples are
time-averaged (``aggregate = "mean"``) or the largest taken (``"max"``).

>>> from stsbio.measures import make_measure
>>> m = make_measure({"type": "MuscleActivationRange", "muscles": ["HAM_r", "HAM_l"],
...                   "max": 0.2, "start_time": 0.9, "stop_time": 1.4, "weight": 100})
>>> m.name
'HAM_r+HAM_l_activation'
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .base import Measure, RangePenalty, aggregate, check_aggregate

__all__ = ["MuscleActivationRange"]


@dataclass
class MuscleActivationRange(Measure):
    muscles: tuple = ()
    min: float = -math.inf
    max: float = math.inf
    abs_penalty: float = 0.0
    squared_penalty: float = 1.0
    aggregate: str = "mean"

    kind = "MuscleActivationRange"

    def __post_init__(self):
        self.muscles = tuple(self.muscles)
        if not self.name:
            self.name = "+".join(self.muscles) + "_activation"
        super().__post_init__()
        if not self.muscles:
            raise ValueError(f"MuscleActivationRange {self.name!r} needs a list of muscles")
        if not self.min <= self.max:
            raise ValueError(f"MuscleActivationRange {self.name!r}: min {self.min} is above "
                             f"max {self.max}")
        check_aggregate(self)

    def value(self, rec) -> float:
        cols = self._muscle_columns(rec, self.muscles)
        w = self._window(rec)
        pen = RangePenalty(self.min, self.max, self.abs_penalty, self.squared_penalty)
        return aggregate(rec.t[w], pen(rec.activation[w][:, cols]).sum(axis=1), self.aggregate)
