"""Time normalization of sit-to-stand rises (thesis section 3.5, Figures 3-5).

Events of one rise, detected from the pelvis height (``pelvis_ty`` or a
pelvis-marker height; any unit) and, when available, a lean angle and the seat
force:

``start``
    Onset of the movement: going back in time from the peak forward-lean
    velocity (``lean_angle``, one that increases as the trunk leans forward,
    e.g. ``hip_flexion_r``, or minus ``pelvis_tilt``), the last sample where
    that velocity was below ``onset_fraction`` of its peak.  The search runs
    from the most upright lean after the pelvis is back near the seat up to the
    greatest lean, so the flexion of a preceding sit-down is not mistaken for
    a lean.  Without a lean angle the same rule is applied to the pelvis's
    upward velocity (a later start: the lean phase is missed).
``seat_off``
    First time after ``start`` that the seat's vertical force falls below
    ``seat_force_threshold`` (N).  Without a seat force (or if it never drops
    below the threshold): pelvis lift, the first time the pelvis rises
    ``lift_fraction`` of the sit-to-stand height above its lowest point
    between ``start`` and the peak upward velocity.
``end``
    End of the rise: the first time after the peak upward pelvis velocity that
    the velocity is back below ``onset_fraction`` of its peak with the pelvis
    standing: within ``1 - stand_fraction`` of the rise's height of its highest
    point before it sits back down.  A stop on the way up is not the end
    (TP_low's thigh push-off stops at 83 % of its height, then rises on to
    standing); ``stand_fraction`` 0 leaves the velocity's rule alone.

Rises are found as upward crossings of the pelvis height through the middle of
its range (1st-99th percentile), with hysteresis (it must fall below a quarter
of the range before another rise counts), so repeated sit-stand-sit cycles in
one trial segment on their own.  Event times are interpolated between samples.

:func:`time_normalize` then resamples ``start..end`` onto 0-100 % (101 points)
and :func:`summarize` gives the mean, min and max (and SD) across trials.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import pandas as pd
from scipy import signal

from .io.storage import find_column

N_POINTS = 101
#: detect_rises' default thresholds: the onset and the end at this fraction of the peak
#: velocity, the end with the pelvis this fraction of the way up to standing
ONSET_FRACTION = 0.05
STAND_FRACTION = 0.9


@dataclass(frozen=True)
class RiseEvents:
    """Times (s) of one rise; ``seat_off_source`` is ``"seat_force"`` or
    ``"pelvis_lift"``."""

    start: float
    seat_off: float
    end: float
    seat_off_source: str

    @property
    def duration(self) -> float:
        return self.end - self.start

    @property
    def seat_off_percent(self) -> float:
        """Seat-off as a percentage of the rise."""
        return 100.0 * (self.seat_off - self.start) / self.duration


# ----------------------------------------------------------------- detection
def _smooth(t: np.ndarray, x: np.ndarray, cutoff_hz: float | None) -> np.ndarray:
    if cutoff_hz is None or len(t) < 16:
        return x
    fs = (len(t) - 1) / (t[-1] - t[0])
    if cutoff_hz >= 0.5 * fs:
        return x
    sos = signal.butter(2, cutoff_hz, fs=fs, output="sos")
    return signal.sosfiltfilt(sos, x, padlen=min(len(x) - 1, 15))


def _crossing_time(t: np.ndarray, x: np.ndarray, i: int, level: float) -> float:
    """Time at which ``x`` reaches ``level`` between samples ``i-1`` and ``i``."""
    if i <= 0 or x[i] == x[i - 1]:
        return float(t[max(i, 0)])
    a = (level - x[i - 1]) / (x[i] - x[i - 1])
    return float(t[i - 1] + np.clip(a, 0.0, 1.0) * (t[i] - t[i - 1]))


def _onset_back(t, rate, peak: int, lo: int, fraction: float) -> float:
    """Last time before ``peak`` (not before index ``lo``) with ``rate`` below
    ``fraction`` of ``rate[peak]``."""
    level = fraction * rate[peak]
    below = np.flatnonzero(rate[lo:peak + 1] <= level)
    if below.size == 0:
        return float(t[lo])
    i = lo + int(below[-1])
    if i >= peak:
        return float(t[i])
    a = (level - rate[i]) / (rate[i + 1] - rate[i]) if rate[i + 1] != rate[i] else 0.0
    return float(t[i] + np.clip(a, 0.0, 1.0) * (t[i + 1] - t[i]))


def _rise_crossings(h: np.ndarray, up: float, reset: float) -> list[int]:
    crossings, armed = [], h[0] < up
    for i, value in enumerate(h):
        if armed and value >= up:
            crossings.append(i)
            armed = False
        elif not armed and value <= reset:
            armed = True
    return crossings


def _rise_end(t, h, v, since: int, peak: int, c: int, reset: float, onset_fraction: float,
              stand_fraction: float) -> tuple[int, float]:
    """(index, time) of a rise's end: after ``peak``, the velocity below ``onset_fraction``
    of its peak with the pelvis above ``stand_fraction`` of the way from its seated height
    (its lowest since ``since``, the previous rise's end) to its highest before sitting back
    down (below ``reset``)."""
    down = np.flatnonzero(h[c:] <= reset)
    stop = c + int(down[0]) if down.size else t.size
    seated = float(np.min(h[since:peak + 1]))
    level = seated + stand_fraction * (float(np.max(h[c:stop])) - seated)
    slow = onset_fraction * v[peak]
    done = np.flatnonzero((v[peak:] <= slow) & (h[peak:] >= level))
    if not done.size:
        return t.size - 1, float(t[-1])
    i = peak + int(done[0])
    if i > 0 and v[i - 1] > slow:
        return i, _crossing_time(t, -v, i, -slow)
    return i, _crossing_time(t, h, i, level)


def _as_array(name: str, x, n: int | None = None) -> np.ndarray:
    a = np.asarray(x, dtype=float).ravel()
    if n is not None and a.shape != (n,):
        raise ValueError(f"{name} has {a.size} samples, expected {n} (one per time)")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} has NaN or infinite samples; fill gaps first")
    return a


def detect_rises(time, pelvis_height, *, lean_angle=None, seat_force=None,
                 seat_force_threshold: float = 10.0, onset_fraction: float = ONSET_FRACTION,
                 lift_fraction: float = 0.03, stand_fraction: float = STAND_FRACTION,
                 min_rise: float | None = None,
                 smooth_hz: float | None = 6.0) -> list[RiseEvents]:
    """Find every rise in a trial; see the module docstring for the events.

    ``time`` must increase strictly and be (near) uniformly sampled for the
    smoothing (``smooth_hz``: 2nd-order zero-lag low-pass of height and lean
    before differentiating; None to skip).  ``min_rise`` is the least
    seated-to-standing height change that counts as a rise, in the height's
    unit (default: 5 % of the larger of the |lowest| and |highest| heights).
    Returns the rises in time order, empty when the pelvis never rises.
    """
    if not 0.0 <= stand_fraction <= 1.0:
        raise ValueError(f"stand_fraction {stand_fraction!r}: expected 0-1 ({STAND_FRACTION}:"
                         f" within {1 - STAND_FRACTION:.0%} of the rise's height of standing)")
    t = _as_array("time", time)
    if t.size < 3 or not np.all(np.diff(t) > 0):
        raise ValueError("time needs at least 3 strictly increasing samples")
    h = _smooth(t, _as_array("pelvis_height", pelvis_height, t.size), smooth_hz)
    v = np.gradient(h, t)
    lean = lean_rate = None
    if lean_angle is not None:
        lean = _smooth(t, _as_array("lean_angle", lean_angle, t.size), smooth_hz)
        lean_rate = np.gradient(lean, t)
    force = None if seat_force is None else _as_array("seat_force", seat_force, t.size)

    lo, hi = np.percentile(h, [1, 99])
    amplitude = hi - lo
    if min_rise is None:
        min_rise = 0.05 * max(abs(lo), abs(hi))
    if not amplitude > max(min_rise, 0.0) or amplitude == 0:
        return []
    up, reset = lo + 0.5 * amplitude, lo + 0.25 * amplitude
    crossings = _rise_crossings(h, up, reset)
    rises: list[RiseEvents] = []
    prev_end = 0
    for c in crossings:
        # the low before this rise and the top after it bound the search
        lows = np.flatnonzero(h[prev_end:c] <= reset)
        low = prev_end + int(lows[-1]) if lows.size else prev_end
        falling = np.flatnonzero(v[c:] <= 0)
        top = c + int(falling[0]) if falling.size else t.size - 1
        peak = low + int(np.argmax(v[low:top + 1]))
        end_i, end = _rise_end(t, h, v, prev_end, peak, c, reset, onset_fraction,
                               stand_fraction)

        start = _onset_back(t, v, peak, prev_end, onset_fraction)
        if lean is not None:
            # after sitting down (pelvis back near the seat), the lean starts
            # from its most upright posture
            seated = np.flatnonzero(h[prev_end:peak + 1] <= lo + 0.1 * amplitude)
            landing = prev_end + int(seated[0]) if seated.size else \
                prev_end + int(np.argmin(h[prev_end:peak + 1]))
            most = landing + int(np.argmax(lean[landing:peak + 1]))
            upright = landing + int(np.argmin(lean[landing:most + 1]))
            q = upright + int(np.argmax(lean_rate[upright:most + 1]))
            if lean_rate[q] > 0:
                start = min(start, _onset_back(t, lean_rate, q, upright, onset_fraction))
        start_i = int(np.searchsorted(t, start))

        seat_off, source = None, "pelvis_lift"
        if force is not None:
            below = np.flatnonzero(force[start_i:end_i + 1] < seat_force_threshold)
            if below.size:
                i = start_i + int(below[0])
                seat_off = _crossing_time(t, -force, i, -seat_force_threshold)
                source = "seat_force"
        if seat_off is None:
            base_i = start_i + int(np.argmin(h[start_i:peak + 1]))
            level = h[base_i] + lift_fraction * amplitude
            lifted = np.flatnonzero(h[base_i:peak + 1] > level)
            i = base_i + int(lifted[0]) if lifted.size else peak
            seat_off = _crossing_time(t, h, i, level)
        rises.append(RiseEvents(start=start, seat_off=max(seat_off, start),
                                end=end, seat_off_source=source))
        prev_end = min(end_i, t.size - 1)
    return rises


def detect_rises_in_table(table: pd.DataFrame, *, pelvis_height: str = "pelvis_ty",
                          lean_angle: str | None = "hip_flexion_r",
                          seat_force: str | np.ndarray | None = None,
                          **options) -> list[RiseEvents]:
    """:func:`detect_rises` on a time-indexed table (e.g. from
    :func:`~stsbio.io.storage.read_storage`); columns are found by
    :func:`~stsbio.io.storage.find_column`, so ``pelvis_ty`` matches
    ``/jointset/ground_pelvis/pelvis_ty/value``.  ``lean_angle=None`` uses the
    pelvis alone; ``seat_force`` is a column name or an array."""
    time = table.index.to_numpy(dtype=float)
    height = table[find_column(table, pelvis_height)].to_numpy()
    lean = table[find_column(table, lean_angle)].to_numpy() if lean_angle else None
    if isinstance(seat_force, str):
        seat_force = table[find_column(table, seat_force)].to_numpy()
    return detect_rises(time, height, lean_angle=lean, seat_force=seat_force, **options)


# ------------------------------------------------------------- normalization
def percent_grid(n_points: int = N_POINTS) -> np.ndarray:
    """0..100 % in ``n_points`` steps."""
    return np.linspace(0.0, 100.0, n_points)


def time_normalize(time, values, start: float, end: float,
                   n_points: int = N_POINTS) -> np.ndarray:
    """Resample ``values`` (``(n,)`` or ``(n, m)``, axis 0 along ``time``)
    between ``start`` and ``end`` onto ``n_points`` equally spaced instants
    (0-100 %), by linear interpolation."""
    t = np.asarray(time, dtype=float)
    y = np.asarray(values, dtype=float)
    if y.shape[0] != t.size:
        raise ValueError(f"values have {y.shape[0]} samples, time has {t.size}")
    if not end > start:
        raise ValueError(f"end {end} must come after start {start}")
    eps = 1e-9 * max(1.0, abs(t[-1]))
    if start < t[0] - eps or end > t[-1] + eps:
        raise ValueError(f"[{start}, {end}] s lies outside the data [{t[0]}, {t[-1]}] s")
    grid = np.linspace(start, end, n_points)
    if y.ndim == 1:
        return np.interp(grid, t, y)
    flat = y.reshape(t.size, -1)
    out = np.column_stack([np.interp(grid, t, flat[:, j]) for j in range(flat.shape[1])])
    return out.reshape((n_points,) + y.shape[1:])


def normalize_rises(table: pd.DataFrame, rises: Sequence[RiseEvents],
                    columns: Sequence[str] | None = None,
                    n_points: int = N_POINTS) -> list[pd.DataFrame]:
    """One table per rise, indexed by ``percent`` (0-100), of the chosen
    columns (default all) of a time-indexed table."""
    columns = list(table.columns) if columns is None else [find_column(table, c) for c in columns]
    time = table.index.to_numpy(dtype=float)
    values = table[columns].to_numpy(dtype=float)
    index = pd.Index(percent_grid(n_points), name="percent")
    out = []
    for r in rises:
        frame = pd.DataFrame(time_normalize(time, values, r.start, r.end, n_points),
                             index=index, columns=columns)
        frame.attrs.update(start=r.start, seat_off=r.seat_off, end=r.end,
                           seat_off_percent=r.seat_off_percent)
        out.append(frame)
    return out


@dataclass(frozen=True)
class TrialSummary:
    """Across-trial statistics of time-normalized tables (index ``percent``)."""

    mean: pd.DataFrame
    minimum: pd.DataFrame
    maximum: pd.DataFrame
    std: pd.DataFrame
    n_trials: int


def summarize(trials: Sequence[pd.DataFrame]) -> TrialSummary:
    """Mean, min, max and SD (ddof=1; 0 for one trial) across trials that share
    the same percent index and columns."""
    if not trials:
        raise ValueError("no trials to summarize")
    first = trials[0]
    for k, tr in enumerate(trials[1:], start=1):
        if not tr.index.equals(first.index) or list(tr.columns) != list(first.columns):
            raise ValueError(f"trial {k} has a different percent grid or columns than "
                             f"trial 0; normalize all trials the same way")
    stack = np.stack([tr.to_numpy(dtype=float) for tr in trials])
    std = stack.std(axis=0, ddof=1) if len(trials) > 1 else np.zeros(stack.shape[1:])

    def frame(a):
        return pd.DataFrame(a, index=first.index.copy(), columns=first.columns.copy())

    return TrialSummary(mean=frame(stack.mean(axis=0)), minimum=frame(stack.min(axis=0)),
                        maximum=frame(stack.max(axis=0)), std=frame(std),
                        n_trials=len(trials))
