"""Test helpers: distances between MCFB1's contact spheres and capsules (as segments)."""
from __future__ import annotations

import numpy as np

from stsbio.kinematics import station_positions
from stsbio.poses import capsule_axis
from stsbio.spec import ContactCapsuleSpec, ContactSphereSpec


def segment(model, state, g):
    """(a, b, radius): a sphere is a zero-length segment."""
    if isinstance(g, ContactSphereSpec):
        c = station_positions(model, state, g.body, g.location)[0]
        return c, c, g.radius
    assert isinstance(g, ContactCapsuleSpec), g
    a, b = capsule_axis(model, state, g)
    return a, b, g.radius


def segment_distance(p1, q1, p2, q2) -> float:
    """Closest distance between segments p1q1 and p2q2 (Ericson, Real-Time Collision
    Detection, 5.1.9)."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a, e, f = d1 @ d1, d2 @ d2, d2 @ r
    if a < 1e-15 and e < 1e-15:
        return float(np.linalg.norm(r))
    if a < 1e-15:
        s, t = 0.0, np.clip(f / e, 0, 1)
    else:
        c = d1 @ r
        if e < 1e-15:
            s, t = np.clip(-c / a, 0, 1), 0.0
        else:
            b = d1 @ d2
            den = a * e - b * b
            s = np.clip((b * f - c * e) / den, 0, 1) if den > 1e-15 else 0.0
            t = (b * s + f) / e
            if t < 0:
                s, t = np.clip(-c / a, 0, 1), 0.0
            elif t > 1:
                s, t = np.clip((b - c) / a, 0, 1), 1.0
    return float(np.linalg.norm(p1 + d1 * s - (p2 + d2 * t)))


def gap(model, state, ga, gb) -> float:
    """Surface distance (negative: penetration) between two spheres/capsules."""
    a1, b1, r1 = segment(model, state, ga)
    a2, b2, r2 = segment(model, state, gb)
    return segment_distance(a1, b1, a2, b2) - r1 - r2


def body_pair_gaps(spec, model, state, pairs=None) -> dict:
    """Gaps of every body-body pair of the model's arm_body contact forces, plus the two
    forearms against each other (no force between them: they must not cross)."""
    geo = {g.name: g for g in spec.contact_geometry}
    out = {}
    for f in spec.forces:
        if getattr(f, "geometry_a", None) and f.name.startswith("arm_body"):
            for a in f.geometry_a:
                for b in f.geometry_b:
                    if geo[a].body != geo[b].body:
                        out[(a, b)] = gap(model, state, geo[a], geo[b])
    out[("forearm_r", "forearm_l")] = gap(model, state, geo["forearm_r"], geo["forearm_l"])
    return out
