"""Test helpers: gaps between MCFB1's contact spheres and capsules (stsbio.poses.contact_gap)."""
from __future__ import annotations

from stsbio.poses import contact_gap as gap
from stsbio.poses import contact_segment as segment

__all__ = ["segment", "gap", "body_pair_gaps"]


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
