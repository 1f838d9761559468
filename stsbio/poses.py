"""Seated initial poses for sit-to-stand simulations.

``seated_pose(model, strategy, seat)`` returns coordinate values (rad, m) of a model sitting
on a :class:`~stsbio.chair.Chair`: the source's seated joint angles, then two small
root-finds so that the seat sphere just rests on the seat and the feet just rest on the
floor (zero penetration; a simulation settles into its static load from there).

1. ``pelvis_ty`` so that the lowest point of the seat geometry (the ``butt`` sphere) is at
   the seat top;
2. per leg, the hip flexion changes by d and the knee angle by -d (the shank and the foot
   keep their orientation, so a flat foot stays flat) so that the lowest foot sphere is at
   the floor.  This moves the knee only a few degrees.

The recipes are table-driven (:data:`RECIPES`, by model name, in
:mod:`stsbio.pose_recipes`, which also lists their sources): a model gets its source angles
per seat and per arm strategy (AC arms crossed, AS arm swing, AP armrest push-off, TP thigh
push-off; thesis section 3.3).  The planar H1120 has no arms, so its four strategies are
the same pose.  A model with arms (MCFB1) has a third step:

3. per hand of an AP or TP pose, two shoulder angles are solved so that the wrist sphere
   rests on the armrest top (AP) or on top of the thigh capsule (TP).

Seat geometry may be spheres or capsules (MCFB1's thighs); the lowest of their points over
the seat box touches the seat top.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Optional, Union

import numpy as np
from scipy.optimize import brentq, least_squares

from .chair import Chair
from .pose_recipes import RECIPES, STRATEGIES, HandTarget, SeatedPoseRecipe
from .spec import ContactCapsuleSpec, ContactSphereSpec, ModelSpec

__all__ = ["SeatedPoseRecipe", "HandTarget", "RECIPES", "STRATEGIES", "seated_pose",
           "standing_pose", "default_chair", "capsule_axis", "contact_segment", "contact_gap"]


def _spec_of(model: Union[str, Path, ModelSpec]) -> ModelSpec:
    if isinstance(model, ModelSpec):
        return model
    from .models import resolve_model_path
    from .osim import read_osim
    return read_osim(str(resolve_model_path(str(model))))


def _recipe_for(spec: ModelSpec, model) -> SeatedPoseRecipe:
    keys = [spec.name]
    if not isinstance(model, ModelSpec):
        keys.append(Path(str(model)).stem)
    keys.append(Path(spec.source_file).stem)
    for k in keys:
        if k in RECIPES:
            return RECIPES[k]
    raise KeyError(f"no seated-pose recipe for model '{spec.name}' (known: "
                   f"{', '.join(sorted(RECIPES))}); add one to stsbio.poses.RECIPES")


def _spheres(spec: ModelSpec, names) -> list[ContactSphereSpec]:
    by_name = {g.name: g for g in spec.contact_geometry}
    out = []
    for n in names:
        g = by_name.get(n)
        if not isinstance(g, ContactSphereSpec):
            raise KeyError(f"model '{spec.name}' has no contact sphere '{n}' (needed to seat it)")
        out.append(g)
    return out


def _lowest(model, state, spheres) -> float:
    from .kinematics import station_positions
    p = station_positions(model, state, [s.body for s in spheres],
                          [s.location for s in spheres])
    return float(np.min(p[:, 1] - np.array([s.radius for s in spheres])))


def _bracket_root(f, lo, hi, what: str) -> float:
    flo, fhi = f(lo), f(hi)
    if flo * fhi > 0:
        raise ValueError(f"seated pose: cannot {what} (no sign change on [{lo}, {hi}]: "
                         f"{flo:.4g}, {fhi:.4g}); the source pose does not fit this chair")
    return float(brentq(f, lo, hi, xtol=1e-10))


def _geometry(spec: ModelSpec, names) -> list:
    by_name = {g.name: g for g in spec.contact_geometry}
    out = []
    for n in names:
        g = by_name.get(n)
        if not isinstance(g, (ContactSphereSpec, ContactCapsuleSpec)):
            raise KeyError(f"model '{spec.name}' has no contact sphere or capsule '{n}' "
                           "(needed to seat it)")
        out.append(g)
    return out


def capsule_axis(model, state, g: ContactCapsuleSpec, n: int = 2) -> np.ndarray:
    """(n, 3) ground points along a capsule's axis, end to end."""
    from .kinematics import station_positions
    from .osim.frames import rot
    ax = rot(g.orientation) @ np.array([0.0, g.half_length, 0.0])
    loc = np.asarray(g.location, float)
    pts = [loc + t * ax for t in np.linspace(-1.0, 1.0, n)]
    return station_positions(model, state, [g.body] * n, pts)


def contact_segment(model, state, g) -> tuple[np.ndarray, np.ndarray, float]:
    """(a, b, radius): a contact capsule's axis end points in ground, or a sphere's centre
    twice (a segment of zero length)."""
    if isinstance(g, ContactSphereSpec):
        from .kinematics import station_positions
        c = station_positions(model, state, g.body, g.location)[0]
        return c, c, g.radius
    if not isinstance(g, ContactCapsuleSpec):
        raise TypeError(f"contact geometry {g.name!r}: a sphere or capsule, not "
                        f"{type(g).__name__}")
    a, b = capsule_axis(model, state, g)
    return a, b, g.radius


def contact_gap(model, state, ga, gb) -> float:
    """Surface distance (m; negative: penetration) between two contact spheres/capsules."""
    from .geometry import segment_distance
    a0, a1, ra = contact_segment(model, state, ga)
    b0, b1, rb = contact_segment(model, state, gb)
    return segment_distance(a0, a1, b0, b1) - ra - rb


def _lowest_over(model, state, geo, x_range) -> tuple[float, float]:
    """(lowest surface point y, its x) of spheres and capsules, capsules only where their
    axis is over ``x_range``."""
    from .kinematics import station_positions
    best = (math.inf, math.nan)
    for g in geo:
        if isinstance(g, ContactSphereSpec):
            c = station_positions(model, state, g.body, g.location)[0]
            cand = [(c[1] - g.radius, c[0])]
        else:
            p = capsule_axis(model, state, g, 81)
            inside = (p[:, 0] >= x_range[0]) & (p[:, 0] <= x_range[1])
            cand = [(y - g.radius, x) for x, y in p[inside, :2]]
        best = min([best] + cand)
    return best


def _solve_hand(spec, model, state, h: HandTarget, chair: Chair) -> None:
    """Set h.coordinates so the wrist sphere rests on its target (see HandTarget)."""
    from .kinematics import station_positions
    (wrist,) = _spheres(spec, [h.wrist])
    ci = [model.coordinate_index[c] for c in h.coordinates]
    q0 = state.q[ci].copy()

    def wrist_at(x):
        state.q[ci] = x
        return station_positions(model, state, wrist.body, wrist.location)[0]

    if h.target == "armrest":
        cx, cy, cz = chair.armrest_center(h.side)
        top = cy + chair.armrest_size[1] / 2

        def res(x):
            w = wrist_at(x)
            return [w[1] - wrist.radius - top, w[2] - cz]
    elif h.target == "thigh":
        (cap,) = _geometry(spec, [h.surface])

        def res(x):
            w = wrist_at(x)
            a, b = capsule_axis(model, state, cap)
            t = np.clip(np.dot(w - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
            c = a + t * (b - a)
            return [np.linalg.norm(w - c) - wrist.radius - cap.radius, w[2] - c[2]]
    else:
        raise ValueError(f"unknown hand target {h.target!r}")
    sol = least_squares(res, q0, bounds=(q0 - 1.0, q0 + 1.0), xtol=1e-12, ftol=1e-12)
    if max(abs(v) for v in res(sol.x)) > 1e-6:
        raise ValueError(f"seated pose: cannot put the {h.wrist} sphere on the {h.target} "
                         f"by moving {', '.join(h.coordinates)} (residual "
                         f"{max(abs(v) for v in res(sol.x)):.3g} m); the armrest or the arm "
                         "pose does not fit this chair")
    wrist_at(sol.x)
    if h.target == "armrest":
        w = wrist_at(sol.x)
        x0 = cx - chair.armrest_size[0] / 2
        if not x0 <= w[0] <= x0 + chair.armrest_size[0]:
            raise ValueError(f"seated pose: the {h.wrist} sphere rests at x = {w[0]:.3f} m, "
                             f"off the armrest (x {x0:.3f}..{x0 + chair.armrest_size[0]:.3f}"
                             " m); move Chair.armrest_x")


def default_chair(model: Union[str, Path, ModelSpec], strategy: str = "AC",
                  seat: str = "normal") -> Chair:
    """The chair :func:`seated_pose` seats ``model`` on for a strategy and seat when no
    chair is given: :meth:`Chair.named` with the recipe's chair keywords (MCFB1's AP:
    armrests where its hands rest)."""
    spec = _spec_of(model)
    return Chair.named(seat, **_recipe_for(spec, model).chair.get(strategy, {}))


def seated_pose(model: Union[str, Path, ModelSpec], strategy: str = "AC",
                seat: str = "normal", chair: Optional[Chair] = None,
                shank_back_deg: float = 0.0) -> dict[str, float]:
    """Seated coordinate values ``{coordinate: value}`` (rad, m), every coordinate.

    ``model``: a shipped model name ("H1120_planar", "MCFB1"), an .osim path, or a
    ModelSpec.  ``seat``: "normal" or "low" picks the source pose and (unless ``chair`` is
    given) the chair height (:meth:`Chair.named`; with armrests for the strategies that
    need them, AP).  ``shank_back_deg``: each shank turned back about the knee by this
    much (the knee flexed and the ankle dorsiflexed by it, so the foot stays flat) before
    the feet are put on the floor: the feet drawn back under the seat, as people draw
    them back to rise from a low chair.  Raises ValueError if the seat geometry does not
    land on the seat box, the feet cannot reach the floor, or a hand cannot reach its
    armrest or thigh.
    """
    from .compile import compile_model
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r}, expected one of {STRATEGIES}")
    spec = _spec_of(model)
    rec = _recipe_for(spec, model)
    if seat not in rec.base:
        raise ValueError(f"unknown seat {seat!r} for '{spec.name}', expected one of "
                         f"{sorted(rec.base)}")
    needs_armrests = bool(rec.chair.get(strategy, {}).get("armrests"))
    if chair is None:
        chair = default_chair(spec, strategy, seat)
    elif needs_armrests and not chair.armrests:
        raise ValueError(f"strategy {strategy} puts the hands on the armrests: give a "
                         "Chair(armrests=True)")
    values = dict(rec.base[seat])
    values.update(rec.strategy.get(strategy, {}))
    if shank_back_deg:
        if len(rec.ankles) != len(rec.legs) or not rec.legs:
            raise ValueError(f"'{spec.name}': its seated-pose recipe names no ankles, so "
                             "its shanks cannot be turned back (shank_back_deg)")
        d = math.radians(shank_back_deg)
        for (_, knee, _), ankle in zip(rec.legs, rec.ankles):
            values[knee] -= d
            values[ankle] += d
    m = compile_model(spec)
    st = m.make_state()
    for k, v in values.items():
        st.set_coordinate(k, v)
    if rec.pelvis_x_is_com:  # source x is the pelvis mass centre; ours is the frame origin
        mc = spec.body(rec.pelvis).mass_center
        a = values.get(rec.pelvis_tilt, 0.0)
        st.set_coordinate(rec.pelvis_x, values[rec.pelvis_x]
                          - (math.cos(a) * mc[0] - math.sin(a) * mc[1]))
    seat_geo = _geometry(spec, rec.seat_geometry)
    top = chair.seat_top
    x0, x1 = chair.seat_x - chair.seat_size[0] / 2, chair.seat_front_x

    def seat_gap(y):
        st.set_coordinate(rec.vertical, y)
        return _lowest_over(m, st, seat_geo, (x0, x1))[0] - top

    y0 = st.get_coordinate(rec.vertical)
    seat_gap(_bracket_root(seat_gap, y0 - 3.0, y0 + 3.0, "rest the seat sphere on the seat"))
    x = _lowest_over(m, st, seat_geo, (x0, x1))[1]  # must be over the seat box
    if not (x0 <= x <= x1):
        raise ValueError(f"seated pose: the seat geometry rests at x = {x:.3f} m, off the seat "
                         f"box (x {x0:.3f}..{x1:.3f} m); move Chair.seat_x")
    for hip, knee, feet in rec.legs:
        geo = _spheres(spec, feet)
        h0, k0 = st.get_coordinate(hip), st.get_coordinate(knee)

        def foot_gap(d):
            st.set_coordinate(hip, h0 + d)
            st.set_coordinate(knee, k0 - d)
            return _lowest(m, st, geo)

        foot_gap(_bracket_root(foot_gap, -0.6, 0.6, f"put the {hip[-1]} foot on the floor"))
    if rec.legs and seat_gap(st.get_coordinate(rec.vertical)) < -1e-9:
        # moving the legs lowered a thigh onto the seat: lift the model back onto it
        seat_gap(_bracket_root(seat_gap, st.get_coordinate(rec.vertical),
                               st.get_coordinate(rec.vertical) + 0.1, "rest on the seat"))
    for h in rec.hands.get(strategy, ()):
        _solve_hand(spec, m, st, h, chair)
    return {n: float(st.q[i]) for i, n in enumerate(m.coordinate_names)}


def standing_pose(model: Union[str, Path, ModelSpec], feet=None,
                  lean_deg: float = 0.0) -> dict[str, float]:
    """Upright standing: every coordinate 0 except the vertical pelvis translation, set so
    the lowest contact sphere on a foot body (or the lowest body origin) touches y = 0.
    ``lean_deg``: the whole body leans forward about the ankles (pelvis_tilt = −lean,
    ankle dorsiflexion = +lean, the OpenSim gait-model signs), feet flat."""
    from .compile import compile_model
    from .kinematics import body_transforms
    spec = _spec_of(model)
    m = compile_model(spec)
    st = m.make_state()
    st.q[:] = 0.0
    if lean_deg:
        lean = math.radians(lean_deg)
        for c, v in (("pelvis_tilt", -lean), ("ankle_angle_r", lean), ("ankle_angle_l", lean)):
            if c not in m.coordinate_index:
                raise ValueError(f"standing_pose(lean_deg={lean_deg}): {spec.source_file} "
                                 f"has no coordinate {c!r}")
            st.set_coordinate(c, v)
    vert = "pelvis_ty" if "pelvis_ty" in m.coordinate_index else None
    if vert is None:
        return {n: float(st.q[i]) for i, n in enumerate(m.coordinate_names)}
    if feet is None:
        feet = [g.name for g in spec.contact_geometry if isinstance(g, ContactSphereSpec)
                and g.body.split("_")[0] in ("calcn", "toes", "talus", "foot")]
    geo = _spheres(spec, feet) if feet else []
    low = _lowest(m, st, geo) if geo else float(np.min(body_transforms(m, st)[:, 1, 3]))
    st.set_coordinate(vert, st.q[m.coordinate_index[vert]] - low)
    return {n: float(st.q[i]) for i, n in enumerate(m.coordinate_names)}
