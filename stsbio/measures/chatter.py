"""ActivationChatter: how much the muscles' activations ring above the motion's own pace.

A reflex loop with a neural delay rings when its gain is high (TA's 35 ms pathways near 13
Hz, the hamstrings' and rectus femoris's 15-20 ms ones near 25 Hz).  A time-averaged cubed
activation barely sees it, so CMA-ES keeps such controllers, and the ringing muscles
co-contract and spend energy through the whole rise.  This shaping term charges it: the
activation's *fast part*, the activation minus its zero-lag low-pass at ``cutoff_hz``
(:func:`fast_part`; 3 Hz is slower than any reflex loop and faster than the rise's phases),
squared, averaged over the named muscles (all when none are named) and over the window.
The report's chatter table (:mod:`stsbio.study.chatter`) uses the same fast part.

>>> import numpy as np
>>> t = np.arange(0, 2, 0.001)
>>> ringing = 0.3 + 0.2 * np.sin(2 * np.pi * 12 * t)      # its 12 Hz part: RMS 0.141
>>> round(float(np.sqrt(np.mean(fast_part(t, ringing)[200:-200] ** 2))), 2)
0.14
>>> float(np.abs(fast_part(t, 0.3 + 0.1 * t)[200:-200]).max()) < 1e-3   # a slow ramp: none
True
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Measure, time_average

__all__ = ["ActivationChatter", "fast_part", "CUTOFF_HZ"]

#: below this an activation's motion is the rise's own; above it, chatter
CUTOFF_HZ = 3.0


def fast_part(t, x, cutoff_hz: float = CUTOFF_HZ) -> np.ndarray:
    """``x`` (samples x ...) minus its 2nd-order Butterworth zero-lag low-pass at
    ``cutoff_hz``; ``t`` in s, uniformly sampled."""
    from scipy import signal
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    fs = 1.0 / float(np.median(np.diff(t)))
    if not 0 < cutoff_hz < fs / 2:
        raise ValueError(f"chatter cutoff {cutoff_hz} Hz must lie within 0-{fs / 2:g} Hz "
                         f"(half the {fs:g} Hz sampling)")
    b, a = signal.butter(2, cutoff_hz / (fs / 2))
    return x - signal.filtfilt(b, a, x, axis=0, padlen=min(3 * len(a), x.shape[0] - 1))


@dataclass
class ActivationChatter(Measure):
    muscles: tuple = ()
    cutoff_hz: float = CUTOFF_HZ

    kind = "ActivationChatter"

    def __post_init__(self):
        self.muscles = tuple(self.muscles)
        if not self.name:
            self.name = "chatter" if not self.muscles else "+".join(self.muscles) + "_chatter"
        super().__post_init__()
        if not self.cutoff_hz > 0:
            raise ValueError(f"ActivationChatter {self.name!r}: cutoff_hz must be positive, "
                             f"not {self.cutoff_hz}")

    def value(self, rec) -> float:
        cols = self._muscle_columns(rec, self.muscles)
        if rec.t.size < 8 or rec.activation.shape[1] == 0:
            return 0.0
        x = rec.activation[:, cols] if cols else rec.activation      # none named: every one
        fast = fast_part(rec.t, x, self.cutoff_hz)
        w = self._window(rec)
        return time_average(rec.t[w], (fast[w] ** 2).mean(axis=1))
