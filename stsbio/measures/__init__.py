"""Objective measures (SCONE style): each a small component with weight, threshold and a
time window, evaluated on a whole simulation at once (:class:`MeasureInput`).

>>> from stsbio.measures import make_measure
>>> m = make_measure({"type": "DofRange", "dof": "lumbar_extension",
...                   "min_deg": -50, "max_deg": 30, "weight": 0.1})
"""
from __future__ import annotations

from typing import Mapping

from .balance import BalanceOverFeet, SeatOffTime
from .chatter import ActivationChatter
from .base import Measure, RangePenalty, time_average
from .effort import CubedMuscleActivation, MotorTorque
from .loads import ContactForce, FlightTime, GroundReactionForce, JointLoad
from .muscle import MuscleActivationRange
from .record import GRAVITY, MeasureInput
from .task import DofRange, PelvisHeight, Survival
from .wang2012 import Wang2012, muscle_mass, wang2012_rates

__all__ = ["Measure", "RangePenalty", "MeasureInput", "PelvisHeight", "Survival", "DofRange",
           "CubedMuscleActivation", "MotorTorque", "Wang2012", "JointLoad",
           "GroundReactionForce", "ContactForce", "FlightTime", "BalanceOverFeet", "SeatOffTime",
           "MuscleActivationRange", "ActivationChatter",
           "MEASURE_TYPES", "make_measure", "wang2012_rates", "muscle_mass", "time_average",
           "GRAVITY"]

#: scenario ``type`` -> class
MEASURE_TYPES: Mapping[str, type] = {c.kind: c for c in (
    PelvisHeight, Survival, DofRange, CubedMuscleActivation, MotorTorque, Wang2012,
    JointLoad, GroundReactionForce, ContactForce, FlightTime, BalanceOverFeet, SeatOffTime,
    MuscleActivationRange, ActivationChatter)}


def make_measure(settings: Mapping) -> Measure:
    """A measure from its settings (a scenario file's ``[[measures]]`` table)."""
    import dataclasses
    s = dict(settings)
    kind = s.pop("type", None)
    if kind not in MEASURE_TYPES:
        raise ValueError(f"unknown measure type {kind!r}; known: {sorted(MEASURE_TYPES)}")
    cls = MEASURE_TYPES[kind]
    known = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(s) - known)
    if unknown:
        raise ValueError(f"measure {kind}: unknown setting(s) {unknown}; known: "
                         f"{sorted(known)}")
    return cls(**s)
