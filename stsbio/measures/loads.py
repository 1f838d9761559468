"""Load measures: knee joint load (thesis 3.6), ground reaction and contact force limits.

Both are in body weights.  :class:`JointLoad` reads the reaction loads the simulation
sampled (:attr:`MeasureInput.joint_load`: the load of all applied forces, muscles included,
that the parent applies to the child, OpenSim's ``calcReactionOnChild``); its value is the
time-average (``aggregate = "max"``: the largest) of SCONE's range penalty on |F| / BW above
``max_bw``.  ``peak`` gives the largest |F| / BW, which the study reports.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .base import Measure, RangePenalty, aggregate, check_aggregate
from .record import contact_selected

__all__ = ["JointLoad", "GroundReactionForce", "FlightTime", "ContactForce", "longest_below",
           "force_filter", "FORCE_CUTOFF_HZ"]


#: contact forces are low-pass filtered before their peaks and curves are taken (Hz), as
#: force-plate and armrest recordings are: the simulated contacts chatter at 100-400 Hz
#: (an AP hand meeting its armrest spiked 1.85 BW for a few ms, a 0.3 BW push filtered)
FORCE_CUTOFF_HZ = 20.0


def force_filter(t: np.ndarray, y: np.ndarray, cutoff: float = FORCE_CUTOFF_HZ) -> np.ndarray:
    """Zero-lag 2nd-order Butterworth low-pass (applied forwards and backwards) of a force
    magnitude sampled on the uniform grid ``t``, kept >= 0 (the filter rings slightly below
    zero where a contact lets go); returned unchanged when too short to filter."""
    from scipy.signal import butter, filtfilt
    y = np.nan_to_num(np.asarray(y, dtype=float))
    if t.size < 16:
        return y
    fs = 1.0 / float(np.median(np.diff(t)))
    if cutoff >= fs / 2:
        return y
    b, a = butter(2, cutoff / (fs / 2))
    return np.maximum(filtfilt(b, a, y, padlen=min(3 * max(len(a), len(b)), t.size - 1)), 0.0)


@dataclass
class JointLoad(Measure):
    joints: tuple = ("knee_r", "knee_l")
    max_bw: float = math.inf
    abs_penalty: float = 0.0
    squared_penalty: float = 1.0
    aggregate: str = "mean"

    kind = "JointLoad"
    needs_joint_loads = True

    def __post_init__(self):
        self.joints = tuple(self.joints)
        super().__post_init__()
        check_aggregate(self)

    def load_bw(self, rec) -> tuple[np.ndarray, np.ndarray]:
        """(times (j,), |F| / BW (j, n_joints)) of the sampled loads in the window."""
        missing = [j for j in self.joints if j not in rec.joint_load]
        if missing:
            raise ValueError(f"measure {self.name!r}: no reaction loads sampled for joints "
                             f"{missing} (known: {sorted(rec.joint_load)})")
        t = rec.joint_load_t
        w = (t >= self.start_time) & (t <= min(self.stop_time, rec.duration))
        f = np.stack([np.linalg.norm(rec.joint_load[j][w, 3:6], axis=1)
                      for j in self.joints], axis=1)
        return t[w], f / rec.body_weight

    def peak(self, rec) -> float:
        _, f = self.load_bw(rec)
        return float(f.max()) if f.size else 0.0

    def value(self, rec) -> float:
        t, f = self.load_bw(rec)
        pen = RangePenalty(max=self.max_bw, abs_penalty=self.abs_penalty,
                           squared_penalty=self.squared_penalty)
        return aggregate(t, pen(f).sum(axis=1), self.aggregate) if t.size else 0.0


@dataclass
class GroundReactionForce(Measure):
    """Vertical ground reaction force (both feet) / BW kept below ``max_bw`` (and above
    ``min_bw``: a standing model that hops or lifts its feet drops below it): the
    time-average (or with ``aggregate = "max"`` the largest) range penalty."""

    max_bw: float = 1.4
    min_bw: float = -math.inf
    abs_penalty: float = 1.0
    squared_penalty: float = 0.0
    aggregate: str = "mean"

    kind = "GroundReactionForce"

    def __post_init__(self):
        super().__post_init__()
        check_aggregate(self)

    def grf_bw(self, rec) -> np.ndarray:
        return rec.grf[:, 1] / rec.body_weight

    def peak(self, rec) -> float:
        w = self._window(rec)
        g = self.grf_bw(rec)[w]
        return float(g.max()) if g.size else 0.0

    def value(self, rec) -> float:
        w = self._window(rec)
        pen = RangePenalty(min=self.min_bw, max=self.max_bw, abs_penalty=self.abs_penalty,
                           squared_penalty=self.squared_penalty)
        return aggregate(rec.t[w], pen(self.grf_bw(rec)[w]), self.aggregate)


def longest_below(t: np.ndarray, y: np.ndarray, level: float) -> float:
    """The longest time (s) ``y`` stays below ``level`` (a stretch that runs to the end
    counts one sample interval past the last sample)."""
    low = np.asarray(y) < level
    if not low.any():
        return 0.0
    edges = np.flatnonzero(np.diff(np.concatenate(([0], low.view(np.int8), [0]))))
    starts, stops = edges[::2], edges[1::2]
    t = np.append(t, t[-1] + (t[-1] - t[-2] if t.size > 1 else 0.0))
    return float(np.max(t[stops] - t[starts]))


@dataclass
class FlightTime(Measure):
    """The longest time (s) the vertical ground reaction force stays below ``below_bw``:
    a hop (TP_low's xCoM stage left the ground for 43 ms at the end of its rise).  Unlike a
    GRF floor, it shortens a flight smoothly: every ms off the ground counts."""

    below_bw: float = 0.01

    kind = "FlightTime"

    def value(self, rec) -> float:
        w = self._window(rec)
        return longest_below(rec.t[w], rec.grf[w, 1] / rec.body_weight, self.below_bw)


@dataclass
class ContactForce(Measure):
    """The magnitude (BW) of the summed force of some contact pairs kept below ``max_bw``
    (and, with ``min_bw``, above it): the time-average (or ``aggregate = "max"``, the
    largest) range penalty.  ``pairs``: the contact forces' names (``arm_body_r``);
    ``exclude``: environment geometries whose contacts do not count (``torso``: crossed arms
    resting on the chest).  ``max_bw`` for AC and AS, whose forearms must not lean on the
    thighs; ``min_bw`` for AP, whose hands must stay on the armrests (with ``max_bw = inf``,
    the force is unbounded above).  ``peak = true``: the range penalty of the window's
    largest force, low-pass filtered first (:func:`force_filter`, as the study report takes
    its peaks): a push-off that must reach ``min_bw`` once, where the time-average asks for
    it throughout (AP_low_from_TP_run5 leaned 0.03-0.04 BW on the armrests all the seated
    while, and its filtered peak stayed 0.041 BW)."""

    pairs: tuple = ()
    exclude: tuple = ()
    max_bw: float = 0.0
    min_bw: float = -math.inf
    abs_penalty: float = 1.0
    squared_penalty: float = 0.0
    aggregate: str = "mean"
    peak: bool = False

    kind = "ContactForce"

    def __post_init__(self):
        self.pairs, self.exclude = tuple(self.pairs), tuple(self.exclude)
        super().__post_init__()
        check_aggregate(self)
        if not self.pairs:
            raise ValueError(f"measure {self.name!r}: ContactForce needs pairs")

    def force_bw(self, rec) -> np.ndarray:
        known = {n.split(".", 1)[0] for n in rec.contact_detail}
        missing = [p for p in self.pairs if p not in known]
        if missing:
            raise ValueError(f"measure {self.name!r}: the model has no contact {missing}")
        f = np.zeros((rec.t.size, 3))
        for name, v in rec.contact_detail.items():
            if contact_selected(name, self.pairs, self.exclude):
                f += v
        return np.linalg.norm(f, axis=1) / rec.body_weight

    def value(self, rec) -> float:
        w = self._window(rec)
        pen = RangePenalty(min=self.min_bw, max=self.max_bw, abs_penalty=self.abs_penalty,
                           squared_penalty=self.squared_penalty)
        if self.peak:
            f = force_filter(rec.t, self.force_bw(rec))[w]
            return float(pen(np.array([f.max()]))[0]) if f.size else 0.0
        return aggregate(rec.t[w], pen(self.force_bw(rec)[w]), self.aggregate)

