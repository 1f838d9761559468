"""Reflex chatter: how much a solution's muscle activations oscillate during the rise.

A reflex loop with a neural delay oscillates when its gain is high: the period is about
twice the loop's delay plus the activation's lag, so TA's 35 ms pathways ring near 13 Hz
and the hamstrings' and rectus femoris's 15-20 ms ones near 25 Hz (thesis Table 1).
CMA-ES keeps such a controller when the chatter costs the objective little (a cubed
activation averaged over time barely sees it); it still shows in the GRF and knee load
(ripple) and in the activations against EMG.  :func:`activation_chatter` measures it per
muscle: the activation minus its zero-lag low-pass (``cutoff_hz``, 3 Hz: slower than any
reflex loop, faster than the rise's own phases), its RMS over the rise and the frequency
where its power peaks.

>>> import numpy as np
>>> t = np.arange(0, 2, 0.001)
>>> a = np.column_stack([0.3 + 0.1 * t, 0.3 + 0.2 * np.sin(2 * np.pi * 12 * t)])
>>> [f"{c.muscle} {c.rms:.2f} {c.frequency_hz:.0f}" for c in activation_chatter(
...     t, a, ["VAS_r", "TA_r"], 0.5, 1.5)]
['TA_r 0.14 12', 'VAS_r 0.00 0']
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..measures.chatter import CUTOFF_HZ, fast_part

__all__ = ["Chatter", "activation_chatter", "solution_chatter", "CUTOFF_HZ"]


@dataclass(frozen=True)
class Chatter:
    muscle: str
    rms: float            # RMS of the activation above cutoff_hz over the rise (0-1 scale)
    frequency_hz: float   # where that part's power peaks (0: none)
    mean: float           # the mean activation over the rise

    def describe(self) -> str:
        return f"{self.muscle} {self.rms:.2f} at {self.frequency_hz:.0f} Hz (mean {self.mean:.2f})"


def activation_chatter(t, activation, names, start: float, end: float,
                       cutoff_hz: float = CUTOFF_HZ) -> list:
    """Each muscle's :class:`Chatter` over ``start..end``, most chatter first.  ``t``
    uniformly sampled (s), ``activation`` samples x muscles."""
    from scipy import signal
    t = np.asarray(t, dtype=float)
    x = np.asarray(activation, dtype=float)
    fs = 1.0 / float(np.median(np.diff(t)))
    fast = fast_part(t, x, cutoff_hz)
    w = (t >= start) & (t <= end)
    if w.sum() < 8:
        raise ValueError(f"chatter: {w.sum()} samples in {start:.3f}-{end:.3f} s; need 8")
    out = []
    for j, name in enumerate(names):
        r = fast[w, j]
        rms = float(np.sqrt(np.mean(r * r)))
        f, p = signal.periodogram(r, fs)
        peak = float(f[int(np.argmax(p))]) if p.max() > 1e-12 else 0.0
        out.append(Chatter(str(name), rms, peak, float(x[w, j].mean())))
    return sorted(out, key=lambda c: -c.rms)


def solution_chatter(analysis) -> list:
    """:func:`activation_chatter` of an analyzed solution over its rise."""
    rec = analysis.replay.evaluation.record
    return activation_chatter(rec.t, rec.activation, analysis.replay.model.muscle_names,
                              analysis.events.start, analysis.events.end)
