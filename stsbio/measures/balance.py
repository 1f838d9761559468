"""Balance measures: the mass centre over the feet once the seat is left; leave it in time.

A rise only ends standing when the mass centre is over the base of support by seat-off:
the planar and first 3-D optimizations found rises that leave the seat with the mass centre
10 cm behind the heels and then fall backwards.  The thesis lists no such term; it is a
shaping term for the optimizer (like SCONE's balance measures), documented in the scenarios
that use it.

Value: the time-average, from seat-off (or ``start_time``, whichever is later) to
``stop_time``, of how far (m) the mass centre's ground projection lies outside the
axis-aligned box spanned by the centres of the foot contact spheres (those of the contact
forces whose name starts with ``ground``), shrunk by ``margin`` (m) on every side.
Seat-off (:func:`seat_off_time`): the first time the ``seat`` contact force stays below
``seat_off_bw`` body weights for 50 ms; a model without a seat contact starts at
``start_time``.  A
model still seated at ``latest_seat_off`` (s) counts from then, so staying seated with the
mass centre behind the feet is not free; with the default (inf) a run that never leaves the
seat scores 0 here (the height measure scores it).

``extrapolated = true`` measures Hof's extrapolated mass centre instead (Hof, Gazendam &
Sinke 2005, J Biomech 38:1-8): x + v / omega0, omega0 = sqrt(g / l), with l the mass
centre's height above the foot spheres' mean height.  A body over its feet but moving
off them at the window's end (a fall in progress, which no check within the window sees)
scores there already: TP_low_r4140's restand best had its mass centre inside the foot box
until 2.5 s and fell backwards at 3.19 s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..simulation.trajectory import sample_rows
from .base import Measure, time_average
from .record import GRAVITY, KINEMATICS_INTERVAL

__all__ = ["BalanceOverFeet", "SeatOffTime", "seat_off_time", "foot_spheres", "contact_spheres"]


def seat_off_time(rec, threshold_bw: float = 0.01, hold: float = 0.05) -> float:
    """Seat-off: the start of the first stretch of at least ``hold`` s (or to the end of the
    run) with the seat force below ``threshold_bw``, after the seat was loaded.  ``nan``
    when the run never leaves the seat; ``t[0]`` when there is no seat contact or it is
    never loaded.  Later landings on the seat do not move it."""
    if rec.t.size == 0:
        return 0.0
    f = rec.contact.get("seat")
    if f is None:
        return float(rec.t[0])
    loaded = np.linalg.norm(f, axis=1) >= threshold_bw * rec.body_weight
    if not loaded.any():
        return float(rec.t[0])
    t = rec.t
    i = int(np.flatnonzero(loaded)[0])
    while i < t.size:
        free = np.flatnonzero(~loaded[i:])
        if free.size == 0:
            return float("nan")
        j = i + int(free[0])                      # first unloaded sample
        back = np.flatnonzero(loaded[j:])
        k = j + int(back[0]) if back.size else t.size
        if k == t.size or t[k] - t[j] >= hold:
            return float(t[j])
        i = k
    return float("nan")


def contact_spheres(model, prefix: str = "ground") -> list:
    """The body-fixed spheres (``ContactSphereSpec``, in force order) of the contact forces
    whose names start with ``prefix`` (``ground``: both feet; ``ground_r``: the right)."""
    from ..spec import ContactForceSpec, ContactSphereSpec
    spheres = {g.name: g for g in model.spec.contact_geometry
               if isinstance(g, ContactSphereSpec) and g.body != "ground"}
    return [spheres[g] for f in model.spec.forces
            if isinstance(f, ContactForceSpec) and f.name.startswith(prefix)
            for g in list(f.geometry_a) + list(f.geometry_b) if g in spheres]


def foot_spheres(model) -> tuple[np.ndarray, np.ndarray]:
    """(body indices (n,), locations (n, 3)) of the spheres in the ``ground*`` contacts."""
    found = contact_spheres(model, "ground")
    if not found:
        raise ValueError("BalanceOverFeet: the model has no sphere in a 'ground*' contact")
    idx = np.array([model.body_index(g.body) for g in found], dtype=np.int32)
    loc = np.ascontiguousarray([g.location for g in found], dtype=float)
    return idx, loc


@dataclass
class BalanceOverFeet(Measure):
    margin: float = 0.0
    seat_off_bw: float = 0.01
    latest_seat_off: float = math.inf
    extrapolated: bool = False

    kind = "BalanceOverFeet"

    def outside(self, rec) -> tuple[np.ndarray, np.ndarray]:
        """(times, distance (m) outside the shrunk foot box) from seat-off to stop."""
        off = seat_off_time(rec, self.seat_off_bw)
        if not off <= self.latest_seat_off:           # later, or never (nan)
            off = self.latest_seat_off
        if not np.isfinite(off):
            return np.zeros(0), np.zeros(0)
        start = max(self.start_time, off)
        stop = min(self.stop_time, rec.end_time)
        if stop <= start:
            return np.zeros(0), np.zeros(0)
        m = rec.model
        idx, loc = foot_spheres(m)
        rows = sample_rows(rec.t, KINEMATICS_INTERVAL)
        rows = rows[(rec.t[rows] >= start - 1e-12) & (rec.t[rows] <= stop + 1e-12)]
        p = np.empty_like(loc)
        c, v = np.empty(3), np.empty(3)
        t, d = [], []
        for i in rows:
            q = rec.q[i]
            if not np.isfinite(q).all():
                break
            q = np.ascontiguousarray(q)
            m._sys.station_positions(q, idx, loc, p)
            m._sys.center_of_mass(q, c)
            if self.extrapolated:
                m._sys.center_of_mass_velocity(q, np.ascontiguousarray(rec.u[i]), v)
                length = c[1] - p[:, 1].mean()
                if length > 0:
                    c[[0, 2]] += v[[0, 2]] * math.sqrt(length / GRAVITY)
            lo = p[:, [0, 2]].min(axis=0) + self.margin
            hi = p[:, [0, 2]].max(axis=0) - self.margin
            e = np.maximum(lo - c[[0, 2]], 0.0) + np.maximum(c[[0, 2]] - hi, 0.0)
            t.append(rec.t[i])
            d.append(float(np.hypot(*e)))
        return np.asarray(t), np.asarray(d)

    def value(self, rec) -> float:
        t, d = self.outside(rec)
        return time_average(t, d)


@dataclass
class SeatOffTime(Measure):
    """How late (s) the model leaves the seat after ``latest`` s: ``max(0, seat-off −
    latest)``; a run that never leaves the seat (or ended seated) counts its whole
    remaining time, ``duration − latest``.  A shaping term, not the thesis's: a late
    seat-off leaves too little time to be up by the height measure's 1.5 s except by an
    explosive push (curriculum stages 15–19: seat-off at 1.18 s, 1.8–1.9 BW peaks)."""

    latest: float = 1.0
    seat_off_bw: float = 0.01

    kind = "SeatOffTime"

    def value(self, rec) -> float:
        off = seat_off_time(rec, self.seat_off_bw)
        if not np.isfinite(off):
            off = max(rec.duration, rec.end_time)
        return max(0.0, off - self.latest)
