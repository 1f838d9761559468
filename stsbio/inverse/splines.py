"""Coordinate smoothing and differentiation as OpenSim's InverseDynamicsTool does it.

``InverseDynamicsTool.run``: when ``lowpass_cutoff_frequency_for_coordinates >= 0`` the
coordinate table is padded by half its length on each side (``Storage::pad``: the
signal reflected about its end points *and negated*, so value and slope are kept) and
low-pass filtered (``Storage::lowpassIIR``: a 3rd-order Butterworth run forward and
backward, whose first three outputs are copies of the inputs), then fit with quintic
splines (``GCVSplineSet(5, ...)`` with error variance 0: interpolating) whose first and
second derivatives give q̇ and q̈.  Here the splines are scipy's interpolating quintic
B-splines over the padded data; the evaluation times lie inside, away from the ends
where the two kinds of spline differ.
"""
from __future__ import annotations

import numpy as np
from scipy.interpolate import make_interp_spline
from scipy.signal import lfilter, lfiltic

__all__ = ["pad_reflect", "lowpass_iir", "CoordinateSplines"]


def pad_reflect(x: np.ndarray, n_pad: int) -> np.ndarray:
    """OpenSim's ``Signal::Pad``: prepend/append ``n_pad`` samples reflected about the
    first/last sample and negated (``2 x[0] - x[k]``).  Works along axis 0."""
    x = np.asarray(x, dtype=float)
    n = x.shape[0]
    if n_pad == 0:
        return x.copy()
    if n_pad < 0 or n_pad > n - 1:
        raise ValueError(f"pad of {n_pad} samples needs at least {n_pad + 1} samples, "
                         f"got {n}")
    head = 2.0 * x[0] - x[n_pad:0:-1]
    tail = 2.0 * x[-1] - x[-2:-2 - n_pad:-1]
    return np.concatenate([head, x, tail], axis=0)


def _butter3(dt: float, cutoff: float) -> tuple[np.ndarray, np.ndarray]:
    fs = 1.0 / dt
    if cutoff >= 0.5 * fs:
        cutoff = 0.49 * fs
    wa = np.tan(2.0 * np.pi * cutoff * dt / 2.0)
    wa2, wa3 = wa * wa, wa ** 3
    den = (wa + 1.0) * (wa2 + wa + 1.0)
    num = np.array([wa3, 3 * wa3, 3 * wa3, wa3]) / den
    a = np.array([1.0, (3 * wa3 + 2 * wa2 - 2 * wa - 3) / den,
                  (3 * wa3 - 2 * wa2 - 2 * wa + 3) / den, (wa - 1) * (wa2 - wa + 1) / den])
    return num, a


def _one_pass(num, a, x: np.ndarray) -> np.ndarray:
    # outputs 0..2 copy the inputs; from sample 3 on the recurrence runs (as OpenSim)
    y = np.empty_like(x)
    y[:3] = x[:3]
    zi = lfiltic(num, a, y=y[2::-1], x=x[2::-1])
    y[3:], _ = lfilter(num, a, x[3:], zi=zi)
    return y


def lowpass_iir(x: np.ndarray, dt: float, cutoff: float) -> np.ndarray:
    """OpenSim's ``Signal::LowpassIIR``: zero-lag 3rd-order Butterworth at ``cutoff`` Hz
    (forward then backward pass) of each column of ``x`` (axis 0 is time)."""
    x = np.asarray(x, dtype=float)
    if x.shape[0] < 4:
        raise ValueError("lowpass_iir needs at least 4 samples")
    num, a = _butter3(dt, cutoff)
    cols = x.reshape(x.shape[0], -1)
    out = np.empty_like(cols)
    for j in range(cols.shape[1]):
        fwd = _one_pass(num, a, cols[:, j])
        out[:, j] = _one_pass(num, a, fwd[::-1])[::-1]
    return out.reshape(x.shape)


class CoordinateSplines:
    """Quintic splines of coordinate columns (values ``(n, k)`` at ``time`` (n,)),
    optionally padded and low-pass filtered first (``cutoff`` Hz; None or < 0: off)."""

    def __init__(self, time: np.ndarray, values: np.ndarray, cutoff: float | None = None):
        t = np.asarray(time, dtype=float)
        v = np.asarray(values, dtype=float).reshape(len(t), -1)
        if len(t) < 6:
            raise ValueError(f"quintic splines need at least 6 samples, got {len(t)}")
        self.filtered = cutoff is not None and cutoff >= 0
        if self.filtered:
            dt = np.diff(t)
            dtmin = float(dt.min())
            if (t[-1] - t[0]) / (len(t) - 1) - dtmin > 1e-12:
                # OpenSim resamples a non-uniform table at its smallest step first
                grid = np.arange(t[0], t[-1] + 0.5 * dtmin, dtmin)
                v = make_interp_spline(t, v, k=5)(grid)
                t = grid
            n_pad = len(t) // 2
            t = pad_reflect(t, n_pad)
            v = lowpass_iir(pad_reflect(v, n_pad), dtmin, float(cutoff))
        self._spline = make_interp_spline(t, v, k=5)
        self.time_span = (float(t[0]), float(t[-1]))

    def __call__(self, t, derivative: int = 0) -> np.ndarray:
        return self._spline(np.asarray(t, dtype=float), nu=derivative)
