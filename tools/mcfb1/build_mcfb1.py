"""Build osim_models/MCFB1.osim (the thesis's 3-D 26-dof, 52-muscle model) from the tables
in mcfb1_tables.py and mcfb1_muscles.py.  Deterministic: run it, diff the output.

    python tools/mcfb1/build_mcfb1.py [--out osim_models/MCFB1.osim]

The header comment of the written file lists the source of every figure.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import mcfb1_muscles as M  # noqa: E402
import mcfb1_tables as T  # noqa: E402
from mcfb1_header import HEADER  # noqa: E402

from stsbio.atomic import atomic_write_text  # noqa: E402
from stsbio.chair import FOOT_MATERIAL, TRANSITION_VELOCITY  # noqa: E402
from stsbio.osim import write_osim_string  # noqa: E402
from stsbio.spec import (GROUND, BodySpec, Constant, ContactCapsuleSpec,  # noqa: E402
                         ContactForceSpec, ContactHalfSpaceSpec, ContactSphereSpec,
                         CoordinateActuatorSpec, CoordinateLimitForceSpec, CoordinateSpec,
                         GeometryPathSpec, JointSpec, LinearFunction, MarkerSpec, ModelSpec,
                         MuscleSpec, Offset, PathPointSpec, TransformAxisSpec)

SIDES = ("r", "l")
S = T.ARM_LENGTH_SCALE


def mirror(p, side):
    return (p[0], p[1], p[2] if side == "r" else -p[2])


def _parallel(m, d):
    """Inertia of a point mass m at offset d (3x3)."""
    d = np.asarray(d, float)
    return m * (d @ d * np.eye(3) - np.outer(d, d))


# ----------------------------------------------------------------- mass properties
def forearm_properties():
    """Ulna + radius + hand (Rajagopal2016, 1.70 m) as one body in the forearm frame (origin
    at the elbow, y along the forearm), lengths scaled; the hand at 90 deg pronation (its
    x and z inertias swapped).  Returns (mass, com, inertia 3x3 about the com), unscaled mass."""
    R = T.RAJAGOPAL_ARM
    parts = [(R["ulna"][0], (0.0, R["ulna"][1] * S, 0.0), R["ulna"][2]),
             (R["radius"][0], (0.0, (T.RADIUS_OFFSET_Y + R["radius"][1]) * S, 0.0),
              R["radius"][2]),
             (R["hand"][0], (0.0, (T.WRIST_Y + R["hand"][1]) * S, 0.0),
              (R["hand"][2][2], R["hand"][2][1], R["hand"][2][0]))]
    m = sum(p[0] for p in parts)
    com = sum(p[0] * np.array(p[1]) for p in parts) / m
    inertia = sum(np.diag(p[2]) * S ** 2 + _parallel(p[0], np.array(p[1]) - com) for p in parts)
    return m, com, inertia


def humerus_properties():
    m, cy, inert = T.RAJAGOPAL_ARM["humerus"]
    return m, np.array([0.0, cy * S, 0.0]), np.diag(inert) * S ** 2


def thorax_properties():
    """H1120's thorax mass includes both arms (H1120 has no arm bodies), but its mass centre
    (0.262 m above the thorax joint) and inertia are those of an armless thorax: with
    H1120's lumbar they give Rajagopal2016's armless torso (26.83 kg, COM 0.32 m above the
    lumbar joint).  So the arms' mass is removed, the COM kept, and the inertia scaled by
    the mass ratio.  Returns (mass, com, inertia about com)."""
    m_all, c_all, i_all = T.H1120_BODIES["thorax_with_arms"]
    m_arms = 2 * (humerus_properties()[0] + forearm_properties()[0])
    m = m_all - m_arms
    return m, np.array(c_all, float), np.diag(i_all) * (m / m_all)


def raw_bodies():
    """(name, mass, com, inertia 3x3) before the mass scale, in model order."""
    out = []
    H = T.H1120_BODIES
    out.append(("pelvis", H["pelvis"][0], np.array(H["pelvis"][1]), np.diag(H["pelvis"][2])))
    for side in SIDES:
        for seg in ("femur", "tibia", "calcn"):
            m, c, i = H[seg]
            out.append((f"{seg}_{side}", m, np.array(c), np.diag(i)))
    out.append(("lumbar", H["lumbar"][0], np.array(H["lumbar"][1]), np.diag(H["lumbar"][2])))
    out.append(("thorax",) + thorax_properties())
    for side in SIDES:
        out.append((f"humerus_{side}",) + humerus_properties())
        out.append((f"forearm_{side}",) + forearm_properties())
    return out


def mass_scale() -> float:
    return T.MASS / sum(b[1] for b in raw_bodies())


def bodies() -> list[BodySpec]:
    k = mass_scale()
    out = []
    for name, m, c, inertia in raw_bodies():
        side = name[-1] if name[-2:] in ("_r", "_l") else "r"
        c = mirror(tuple(float(x) for x in c), side)
        I = inertia * k
        if side == "l":  # mirror z: products with z change sign
            I = I.copy()
            I[0, 2] = I[2, 0] = -I[0, 2]
            I[1, 2] = I[2, 1] = -I[1, 2]
        vals = (I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2])
        out.append(BodySpec(name, round(float(m * k), 6), tuple(round(x, 6) for x in c),
                            tuple(round(float(v), 7) for v in vals)))
    return out


# -------------------------------------------------------------------------- joints
def _coord(name, key, default=0.0, translational=False, rng=None):
    lo, hi = rng if rng is not None else T.RANGES_DEG[key][0]
    if not translational:
        lo, hi = math.radians(lo), math.radians(hi)
    return CoordinateSpec(name, "translational" if translational else "rotational",
                          default_value=default, range=(round(lo, 10), round(hi, 10)))


def _custom(name, parent, child, p_off, coords, axes):
    """A CustomJoint with three rotations (coords[:3] about axes) and, for the pelvis,
    three translations (coords[3:])."""
    st = []
    for k in range(3):
        st.append(TransformAxisSpec(f"rotation{k + 1}", [coords[k].name], axes[k],
                                    LinearFunction(1.0, 0.0)))
    unit = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    for k in range(3):
        if len(coords) > 3:
            st.append(TransformAxisSpec(f"translation{k + 1}", [coords[3 + k].name], unit[k],
                                        LinearFunction(1.0, 0.0)))
        else:
            st.append(TransformAxisSpec(f"translation{k + 1}", [], unit[k], Constant(0.0)))
    return JointSpec(name, "CustomJoint", parent, child, Offset(p_off), Offset(),
                     coords, st)


def _pin(name, parent, child, p_off, c_off, coord):
    return JointSpec(name, "PinJoint", parent, child, Offset(p_off), Offset(c_off), [coord])


def joints() -> list[JointSpec]:
    out = [_custom("ground_pelvis", GROUND, "pelvis", (0.0, 0.0, 0.0), [
        _coord("pelvis_tilt", None, rng=(-90, 90)), _coord("pelvis_list", None, rng=(-90, 90)),
        _coord("pelvis_rotation", None, rng=(-90, 90)),
        _coord("pelvis_tx", None, translational=True, rng=(-5, 5)),
        _coord("pelvis_ty", None, T.STANDING_PELVIS_TY, True, (-1, 3)),
        _coord("pelvis_tz", None, translational=True, rng=(-5, 5))],
        ((0.0, 0.0, 1.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)))]
    for s in SIDES:
        sign = 1.0 if s == "r" else -1.0  # left: adduction/rotation axes mirrored (OpenSim)
        axes = ((0.0, 0.0, 1.0), (sign, 0.0, 0.0), (0.0, sign, 0.0))
        out.append(_custom(f"hip_{s}", "pelvis", f"femur_{s}", mirror(T.HIP_IN_PELVIS, s),
                           [_coord(f"hip_flexion_{s}", "hip_flexion"),
                            _coord(f"hip_adduction_{s}", "hip_adduction"),
                            _coord(f"hip_rotation_{s}", "hip_rotation")], axes))
        out.append(_pin(f"knee_{s}", f"femur_{s}", f"tibia_{s}", T.KNEE_IN_FEMUR, (0, 0, 0),
                        _coord(f"knee_angle_{s}", "knee_angle")))
        out.append(_pin(f"ankle_{s}", f"tibia_{s}", f"calcn_{s}", T.ANKLE_IN_TIBIA,
                        mirror(T.ANKLE_IN_CALCN, s), _coord(f"ankle_angle_{s}", "ankle_angle")))
    out.append(_pin("lumbar", "pelvis", "lumbar", T.LUMBAR_IN_PELVIS, (0, 0, 0),
                    _coord("lumbar_extension", "lumbar_extension")))
    out.append(_pin("thorax", "lumbar", "thorax", T.THORAX_IN_LUMBAR, (0, 0, 0),
                    _coord("thorax_extension", "thorax_extension")))
    for s in SIDES:
        sign = 1.0 if s == "r" else -1.0
        axes = ((0.0, 0.0, 1.0), (sign, 0.0, 0.0), (0.0, sign, 0.0))
        out.append(_custom(f"shoulder_{s}", "thorax", f"humerus_{s}",
                           tuple(round(x, 6) for x in mirror(T.GH_IN_THORAX, s)),
                           [_coord(f"arm_flex_{s}", "arm_flex"), _coord(f"arm_add_{s}", "arm_add"),
                            _coord(f"arm_rot_{s}", "arm_rot")], axes))
        out.append(_pin(f"elbow_{s}", f"humerus_{s}", f"forearm_{s}",
                        tuple(round(x, 6) for x in mirror(T.ELBOW_IN_HUMERUS, s)), (0, 0, 0),
                        _coord(f"elbow_flex_{s}", "elbow_flex")))
    return out


# ------------------------------------------------------------------------- muscles
def _point(frame, loc, side):
    """(body, location in the body frame) of a table point."""
    gh = np.array(T.GH_IN_THORAX)
    loc = np.array(loc, float)
    if frame == "gh":
        return "thorax", gh + loc
    if frame == "arm26_base":
        return "thorax", gh + (loc - np.array(T.ARM26_SHOULDER_IN_BASE)) * S
    if frame == "humerus_a26":
        return "humerus", loc * S
    if frame == "forearm_a26":
        return "forearm", loc * S
    if frame == "pelvis_raj":
        return "pelvis", loc - np.array(M.HIP_RAJAGOPAL) + np.array(T.HIP_IN_PELVIS)
    return frame, loc


def _body(b, side):
    return b if b in ("pelvis", "lumbar", "thorax") else f"{b}_{side}"


def muscles() -> list[MuscleSpec]:
    out = []
    tables = [(g, M.LEG_PROPERTIES[g], M.LEG_PATHS[g]) for g in M.LEG_ORDER]
    tables += [(g, M.ARM_PROPERTIES[g], M.ARM_PATHS[g]) for g in M.ARM_ORDER]
    for side in SIDES:
        for g, (f, lopt, lts, pen), path in tables:
            name = f"{g}_{side}"
            pts = []
            for k, entry in enumerate(path):
                body, loc = _point(entry[0], entry[1], side)
                loc = mirror(tuple(round(float(x), 6) for x in loc), side)
                pts.append(PathPointSpec(f"{name}-P{k + 1}", _body(body, side), loc))
            out.append(MuscleSpec(
                name, "DeGrooteFregly2016Muscle", GeometryPathSpec(pts), max_isometric_force=f,
                optimal_fiber_length=lopt, tendon_slack_length=lts,
                pennation_angle_at_optimal=pen, max_contraction_velocity=10.0,
                activation_time_constant=0.01, deactivation_time_constant=0.04,
                fiber_damping=0.1, default_activation=0.05, min_control=0.01, max_control=1.0,
                properties={"tendon_strain_at_one_norm_force": "0.049"}))
    return out


# -------------------------------------------------------------- limits and motors
def limits_and_motors():
    k = round(T.LIMIT_STIFFNESS_PER_RAD * math.pi / 180.0, 8)  # N*m/deg
    out = []
    for j in joints():
        if j.parent_body == GROUND:
            continue
        for c in j.coordinates:
            key = c.name[:-2] if c.name[-2:] in ("_r", "_l") else c.name
            lo, hi = T.RANGES_DEG[key][1]
            out.append(CoordinateLimitForceSpec(f"{c.name}_limit", c.name, k, hi, k, lo,
                                                damping=0.001, transition_deg=0.1))
    for c in ("lumbar_extension", "thorax_extension"):
        out.append(CoordinateActuatorSpec(c.split("_")[0] + "_motor", c, 1000.0, -1.0, 1.0))
    return out


# ---------------------------------------------------------------- contact geometry
def contact_geometry():
    out = []
    for side in SIDES:
        for name, (body, loc, r) in T.SPHERES.items():
            if name == "butt":
                continue
            out.append(ContactSphereSpec(name.replace("_s", f"_{side}"), _body(body, side), r,
                                         mirror(tuple(round(x, 6) for x in loc), side)))
        for name, (body, loc, r, hl) in T.CAPSULES.items():
            out.append(ContactCapsuleSpec(name.replace("_s", f"_{side}"), _body(body, side),
                                          r, hl, mirror(loc, side)))
    body, loc, r = T.SPHERES["butt"]
    out.insert(0, ContactSphereSpec("butt", body, r, loc))
    b, loc, r, hl = T.TORSO_CAPSULE
    out.append(ContactCapsuleSpec("torso", b, r, hl, loc))
    out.append(ContactHalfSpaceSpec("floor", GROUND, orientation=(0.0, 0.0, -math.pi / 2)))
    return out


def contact_forces():
    m = FOOT_MATERIAL

    def pair(name, a, b):
        return ContactForceSpec(name, a, b, m.stiffness, m.dissipation, m.static_friction,
                                m.dynamic_friction, 0.0, TRANSITION_VELOCITY)

    out = [pair(f"ground_{s}", [f"heel_{s}", f"toe_medial_{s}", f"toe_lateral_{s}"], ["floor"])
           for s in SIDES]
    # the arms against the trunk and the legs (hands on the thighs in TP, arms resting)
    for s in SIDES:
        out.append(pair(f"arm_body_{s}", [f"wrist_{s}", f"forearm_{s}", f"upper_arm_{s}"],
                        ["torso", "thigh_r", "thigh_l", "shank_r", "shank_l"]))
    return out


def build() -> ModelSpec:
    forces = muscles() + limits_and_motors() + contact_forces()
    return ModelSpec(name="MCFB1", bodies=bodies(), joints=joints(),
                     markers=[MarkerSpec("head_top", "thorax", T.HEAD_TOP_IN_THORAX)],
                     contact_geometry=contact_geometry(), forces=forces)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(HERE.parents[1] / "osim_models" / "MCFB1.osim"))
    args = ap.parse_args(argv)
    text = write_osim_string(build())
    decl_end = text.index("?>") + 2 if text.startswith("<?xml") else 0
    text = text[:decl_end] + ("\n" if decl_end else "") + HEADER + "\n" + text[decl_end:].lstrip()
    atomic_write_text(args.out, text)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
