"""Task measures: stand up (pelvis height), do not fall (survival), stay in range (DOFs)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..simulation.loop import ENDED_ON_PURPOSE
from .base import Measure, RangePenalty, aggregate, check_aggregate, time_average

__all__ = ["PelvisHeight", "Survival", "DofRange"]


@dataclass
class PelvisHeight(Measure):
    """Thesis 3.4's height measure: the pelvis at least ``min_height`` (m) from
    ``start_time`` on.  Value: the time-average, over [start_time, stop_time], of the
    shortfall ``max(0, min_height − pelvis height)`` (m); 0 when it stands.  Time the
    simulation did not reach counts with the last height reached when it fell (the
    termination rule stopped it), so falling early costs as much as staying down; after a
    numerical failure (NaN, blow-up) it counts as the whole ``min_height``, since the last
    heights of a run-away state mean nothing (a blow-up that threw the pelvis up would
    otherwise cost nothing).  With ``aggregate = "max"`` the value is the largest shortfall
    instead: a brief dip below the height, which a time-average hides, then costs as much
    as a long one (the report's "stands" judges the lowest height), and a run that ended
    before ``stop_time`` (a fall, even a forward one with the pelvis still high) costs the
    whole ``min_height`` (CMA-ES ranks, so the other measures still order the falls)."""

    min_height: float = 0.88
    start_time: float = 1.5
    aggregate: str = "mean"

    kind = "PelvisHeight"

    def __post_init__(self):
        super().__post_init__()
        if self.aggregate not in ("mean", "max"):
            raise ValueError(f"measure {self.name!r}: aggregate {self.aggregate!r}: "
                             "expected 'mean' or 'max'")

    def value(self, rec) -> float:
        stop = min(self.stop_time, rec.duration)
        if stop <= self.start_time:
            return 0.0
        h = rec.pelvis_height
        ok = np.isfinite(h)
        if not ok.any():
            return self.min_height
        t, h = rec.t[ok], h[ok]
        short = np.maximum(self.min_height - h, 0.0)
        w = (t >= self.start_time) & (t <= stop)
        reached = rec.end_time
        failed = str(rec.status) not in ENDED_ON_PURPOSE
        last = self.min_height if failed else float(short[-1])
        if self.aggregate == "max":
            if reached < stop - 1e-9:   # it fell (or failed): down, whatever its last height
                return self.min_height
            return float(short[w].max()) if w.any() else last
        if reached < self.start_time:  # never got there: the last shortfall holds
            return last
        inside = time_average(t[w], short[w]) if w.sum() > 1 else last
        covered = min(reached, stop) - self.start_time
        missing = stop - min(reached, stop)
        return (inside * covered + last * missing) / (stop - self.start_time)


@dataclass
class Survival(Measure):
    """Fraction (0..1) of the planned simulation time not reached: the run fell (the
    termination rule stopped it) or failed numerically.  0 for a full run."""

    kind = "Survival"

    def value(self, rec) -> float:
        if rec.duration <= 0:
            return 0.0
        if rec.status == "completed":
            return 0.0
        return max(0.0, rec.duration - rec.end_time) / rec.duration


@dataclass
class DofRange(Measure):
    """A coordinate kept within [min_deg, max_deg] (degrees; translations in m): the
    time-average of SCONE's range penalty on E in degrees.  With ``dofs`` instead of
    ``dof``, the range holds for the sum of those rotational coordinates: a body's global
    sagittal orientation, e.g. the trunk's ``["pelvis_tilt", "lumbar_extension"]``.  With
    ``aggregate = "max"`` the value is the largest penalty instead: a brief excursion, which
    a time-average hides, costs as much as a long one (the report's "keeps the arms crossed"
    judges the largest change)."""

    dof: str = ""
    dofs: tuple = ()
    min_deg: float = -math.inf
    max_deg: float = math.inf
    abs_penalty: float = 0.0
    squared_penalty: float = 1.0
    aggregate: str = "mean"

    kind = "DofRange"

    def __post_init__(self):
        self.dofs = tuple(self.dofs)
        if not self.name:
            self.name = f"{self.dof or '+'.join(self.dofs)}_range"
        super().__post_init__()
        if bool(self.dof) == bool(self.dofs):
            raise ValueError(f"DofRange {self.name!r} needs a dof or a list of dofs (not both)")
        check_aggregate(self)

    def value(self, rec) -> float:
        names = list(rec.model.coordinate_names)
        for d in self.dofs or (self.dof,):
            if d not in names:
                raise ValueError(f"measure {self.name!r}: model has no coordinate {d!r}")
        if self.dofs:
            moving = [d for d in self.dofs if rec.model.motion_types[names.index(d)]
                      == "translational"]
            if moving:
                raise ValueError(f"measure {self.name!r}: {moving} are translations; a "
                                 "sum of dofs must be rotational")
            x = np.degrees(sum(rec.coordinate(d) for d in self.dofs))
        else:
            x = rec.coordinate(self.dof)
            if rec.model.motion_types[names.index(self.dof)] != "translational":
                x = np.degrees(x)
        w = self._window(rec)
        pen = RangePenalty(self.min_deg, self.max_deg, self.abs_penalty, self.squared_penalty)
        return aggregate(rec.t[w], pen(x[w]), self.aggregate)
