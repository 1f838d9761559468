"""Effort measures: cubed muscle activation and torso motor torque (thesis 3.4)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Measure, time_average

__all__ = ["CubedMuscleActivation", "MotorTorque"]


@dataclass
class CubedMuscleActivation(Measure):
    """Time-average over the window of the mean over muscles of activation³."""

    kind = "CubedMuscleActivation"
    effort = True

    def value(self, rec) -> float:
        w = self._window(rec)
        if rec.activation.shape[1] == 0:
            return 0.0
        return time_average(rec.t[w], (np.clip(rec.activation[w], 0, None) ** 3).mean(axis=1))


@dataclass
class MotorTorque(Measure):
    """Time-average of Σ |τ|^order over the model's torque motors (N·m)."""

    order: float = 2.0

    kind = "MotorTorque"
    effort = True

    def value(self, rec) -> float:
        w = self._window(rec)
        if rec.motor_torque.shape[1] == 0:
            return 0.0
        return time_average(rec.t[w], (np.abs(rec.motor_torque[w]) ** self.order).sum(axis=1))
