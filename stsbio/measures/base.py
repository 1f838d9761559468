"""Measure: one term of the objective, SCONE style (weight, threshold, time window).

A measure computes a raw ``value`` from a :class:`~stsbio.measures.record.MeasureInput`;
its contribution to the fitness is ``weight · value``, or 0 where ``value`` is at or below
``threshold`` (SCONE's threshold: small residuals count as met).  ``start_time`` and
``stop_time`` bound the samples it reads.  Subclasses set ``kind`` (the name scenario files
use) and implement :meth:`value`.

:class:`RangePenalty` is SCONE's per-sample range penalty
``abs_penalty·E + squared_penalty·E²`` (E = how far a sample is outside [min, max]).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import ClassVar

import numpy as np

_trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy 2 renamed it

__all__ = ["Measure", "RangePenalty", "time_average", "aggregate", "check_aggregate",
           "AGGREGATES"]


@dataclass
class RangePenalty:
    min: float = -math.inf
    max: float = math.inf
    abs_penalty: float = 0.0
    squared_penalty: float = 1.0

    def __call__(self, x: np.ndarray) -> np.ndarray:
        e = np.maximum(x - self.max, 0.0) + np.maximum(self.min - x, 0.0)
        return self.abs_penalty * e + self.squared_penalty * e * e


AGGREGATES = ("mean", "max", "sum")


def aggregate(t: np.ndarray, y: np.ndarray, how: str = "mean") -> float:
    """Samples combined as SCONE's measures do: the time-average ("mean"), the largest
    ("max") or the time integral ("sum")."""
    if how == "mean":
        return time_average(t, y)
    if y.size == 0:
        return 0.0
    if how == "max":
        return float(np.max(y))
    if how == "sum":
        return float(_trapezoid(y, t)) if y.size > 1 else 0.0
    raise ValueError(f"aggregate {how!r}: expected one of {AGGREGATES}")


def check_aggregate(m: "Measure") -> None:
    """A measure's ``aggregate`` must be one of AGGREGATES (its name is in the error)."""
    if m.aggregate not in AGGREGATES:
        raise ValueError(f"measure {m.name!r}: aggregate {m.aggregate!r}: expected one of "
                         f"{AGGREGATES}")


def time_average(t: np.ndarray, y: np.ndarray) -> float:
    """Mean of y over the time its samples span (trapezoid rule); a lone sample is itself."""
    if y.size == 0:
        return 0.0
    if y.size == 1 or t[-1] <= t[0]:
        return float(y.mean())
    return float(_trapezoid(y, t) / (t[-1] - t[0]))


@dataclass
class Measure:
    name: str = ""
    weight: float = 1.0
    threshold: float = 0.0
    start_time: float = 0.0
    stop_time: float = math.inf

    kind: ClassVar[str] = "Measure"
    #: True when the measure needs joint reaction loads sampled during the simulation
    needs_joint_loads: ClassVar[bool] = False
    #: True for the effort measures (thesis 3.4: cubed activation, motor torque, metabolic
    #: energy), the only terms left in a final run ([final] hold, stsbio.scenario.final_run)
    effort: ClassVar[bool] = False

    def __post_init__(self):
        if not self.name:
            self.name = self.kind
        for f in ("weight", "threshold", "start_time", "stop_time"):
            v = getattr(self, f)
            if not isinstance(v, (int, float)) or math.isnan(v):
                raise ValueError(f"measure {self.name!r}: {f} must be a number, got {v!r}")
        if self.stop_time < self.start_time:
            raise ValueError(f"measure {self.name!r}: stop_time {self.stop_time} < "
                             f"start_time {self.start_time}")

    def value(self, rec) -> float:  # pragma: no cover - abstract
        raise NotImplementedError

    def score(self, value: float) -> float:
        """The fitness contribution of a raw value."""
        if not math.isfinite(value):
            return math.inf
        return 0.0 if value <= self.threshold else self.weight * value

    def settings(self) -> dict:
        """The measure's settings (what a scenario file holds), ``type`` first."""
        out = {"type": self.kind}
        out.update({f.name: getattr(self, f.name) for f in fields(self)})
        return out

    # helpers for subclasses
    def _window(self, rec):
        return rec.window(self.start_time, min(self.stop_time, rec.duration))

    def _muscle_columns(self, rec, muscles) -> list:
        """The record's activation columns of the named muscles (an error naming the
        measure and the muscles the model lacks)."""
        names = list(rec.model.muscle_names)
        missing = [m for m in muscles if m not in names]
        if missing:
            raise ValueError(f"measure {self.name!r}: model has no muscle(s) {missing}")
        return [names.index(m) for m in muscles]
