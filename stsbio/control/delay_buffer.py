"""Vectorized ring buffer of past sensor samples, read at per-channel delays.

The buffer holds the last few samples of a vector of ``n_signals`` raw signals, taken
every ``dt`` seconds (the control step).  It is read through ``n_channels`` *taps*:
channel ``c`` returns signal ``signal_index[c]`` as it was ``delays[c]`` seconds
before the newest sample, linearly interpolated between the two samples around that
time (SCONE's delayed sensors).  A delay that is a multiple of ``dt`` (to 1e-9 of a
step) reads a stored sample exactly, with no interpolation.

Before enough history exists the oldest sample is returned: the first push after
:meth:`DelayBuffer.reset` fills the whole ring with that sample.

Cost: a push is one row copy; a read is one ``np.take`` (two, plus a blend, when some
delay is not a multiple of ``dt``), through flat index tables precomputed for each
possible head position (always in range, so ``mode="clip"`` skips the bounds check).
"""
from __future__ import annotations

from typing import Optional

import numpy as np

_INTEGER_TOL = 1e-9


class DelayBuffer:
    """Ring buffer of ``(n_signals,)`` samples read at ``(n_channels,)`` delays."""

    def __init__(self, n_signals: int, delays, dt: float,
                 signal_index: Optional[np.ndarray] = None):
        delays = np.atleast_1d(np.asarray(delays, dtype=float))
        if signal_index is None:
            if delays.size == 1:
                delays = np.full(n_signals, delays[0])
            signal_index = np.arange(n_signals)
        signal_index = np.asarray(signal_index, dtype=np.intp).reshape(-1)
        if delays.shape != signal_index.shape:
            raise ValueError(f"delays {delays.shape} and signal_index "
                             f"{signal_index.shape} must have one entry per channel")
        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        if np.any(delays < 0) or not np.all(np.isfinite(delays)):
            raise ValueError("delays must be finite and >= 0")
        if signal_index.size and (signal_index.min() < 0 or signal_index.max() >= n_signals):
            raise ValueError(f"signal_index out of range [0, {n_signals})")
        self.n_signals = int(n_signals)
        self.dt = float(dt)
        self.delays = delays.copy()
        self.signal_index = signal_index.copy()

        steps = delays / dt
        nearest = np.rint(steps)
        steps = np.where(np.abs(steps - nearest) < _INTEGER_TOL, nearest, steps)
        k0 = np.floor(steps).astype(np.intp)           # whole steps back
        frac = steps - k0                              # weight of the older sample
        self.capacity = int(k0.max(initial=0)) + 2
        self.exact = bool(np.all(frac == 0))
        self._w_new = 1.0 - frac
        self._w_old = frac

        cap, w = self.capacity, self.n_signals
        heads = np.arange(cap)[:, None]
        self._idx_new = ((heads - k0[None, :]) % cap) * w + signal_index[None, :]
        self._idx_old = ((heads - k0[None, :] - 1) % cap) * w + signal_index[None, :]
        self._buf = np.zeros((cap, w))
        self._flat = self._buf.reshape(-1)
        self.reset()

    @property
    def n_channels(self) -> int:
        return self.signal_index.size

    @property
    def n_samples(self) -> int:
        """Samples pushed since the last reset."""
        return self._count

    def reset(self) -> None:
        self._head = -1
        self._count = 0

    def push(self, *parts: np.ndarray) -> None:
        """Store one sample: a ``(n_signals,)`` array or pieces that concatenate to it."""
        head = (self._head + 1) % self.capacity
        row = self._buf[head]
        if len(parts) == 1:
            row[:] = parts[0]
        else:
            np.concatenate(parts, out=row)
        if self._count == 0:
            self._buf[:] = row                 # history before the first sample = it
        self._head = head
        self._count += 1

    def advance(self) -> tuple[int, bool]:
        """Move the head to the next row and count a sample, leaving the row to the caller
        (the compiled reflex tick writes it): ``(head row, first sample since reset)``.
        On the first sample the caller must fill every row with it (as :meth:`push`)."""
        head = (self._head + 1) % self.capacity
        first = self._count == 0
        self._head = head
        self._count += 1
        return head, first

    def repeat(self, count: int = 1) -> None:
        """Push ``count`` copies of the newest sample (sample-and-hold over missed steps)."""
        if self._count == 0:
            raise RuntimeError("DelayBuffer.repeat() before any push()")
        for _ in range(min(count, self.capacity)):
            head = (self._head + 1) % self.capacity
            self._buf[head] = self._buf[self._head]
            self._head = head
        self._count += count

    def read(self, out: Optional[np.ndarray] = None) -> np.ndarray:
        """Channel values at (time of newest sample − delay): ``(n_channels,)``."""
        if self._count == 0:
            raise RuntimeError("DelayBuffer.read() before any push()")
        if self.exact:
            return self._flat.take(self._idx_new[self._head], out=out, mode="clip")
        new = self._flat.take(self._idx_new[self._head], mode="clip")
        old = self._flat.take(self._idx_old[self._head], mode="clip")
        if out is None:
            out = np.empty(self.n_channels)
        np.multiply(new, self._w_new, out=out)
        out += old * self._w_old
        return out
