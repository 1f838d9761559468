"""Closest distance between two line segments in 3-D: the axes of capsules (a capsule is the
set of points within its radius of its axis segment), so the gap between two capsules, or a
capsule and a sphere (a segment of zero length), is this distance minus both radii.
"""
from __future__ import annotations

import numpy as np

__all__ = ["segment_distance"]


def _clamp01(v: float) -> float:
    return min(1.0, max(0.0, v))


def segment_distance(a0, a1, b0, b1) -> float:
    """The least |p - q| over p on segment a0-a1 and q on segment b0-b1 (either may be a
    point).  Exact: the minimizing parameters are solved, then clamped to the segments
    (Ericson, *Real-Time Collision Detection*, 5.1.9)."""
    a0, a1, b0, b1 = (np.asarray(v, dtype=float) for v in (a0, a1, b0, b1))
    d1, d2, r = a1 - a0, b1 - b0, a0 - b0
    aa, ee, f = d1 @ d1, d2 @ d2, d2 @ r
    eps = 1e-15
    if aa <= eps and ee <= eps:
        return float(np.linalg.norm(r))
    if aa <= eps:
        s, t = 0.0, _clamp01(f / ee)
    else:
        c = d1 @ r
        if ee <= eps:
            s, t = _clamp01(-c / aa), 0.0
        else:
            b = d1 @ d2
            den = aa * ee - b * b
            s = _clamp01((b * f - c * ee) / den) if den > eps else 0.0
            t = (b * s + f) / ee
            if t < 0.0:
                s, t = _clamp01(-c / aa), 0.0
            elif t > 1.0:
                s, t = _clamp01((b - c) / aa), 1.0
    return float(np.linalg.norm((a0 + s * d1) - (b0 + t * d2)))
