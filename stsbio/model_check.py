"""Sanity checks of a musculoskeletal model: ``check_model(model) -> CheckReport``.

What is checked (``stsbio model check MODEL`` prints it, exit 1 on anomalies):

* **mass** (sum of body masses) and **standing height**: the model upright (every
  coordinate 0, ``pelvis_ty`` so the lowest foot sphere touches y = 0), height = the highest
  marker whose name says head/top/vertex (``head_top`` in H1120_planar), else the highest
  marker, else the highest body origin or contact-sphere top.  The report names the source.
* **moment arms** (OpenSim's r = -dL/dq) of each muscle about each coordinate it spans
  (the rotational coordinates of the joints between the bodies of its path points), sampled
  over the coordinate's range clipped to its CoordinateLimitForce limits, with the other
  coordinates at the standing pose and at the seated pose (when :mod:`stsbio.poses` knows
  the model).  The sampled range is further clipped to the functional range of motion of a
  sit-to-stand (:data:`FUNCTIONAL_RANGE_DEG`, unless ``full_range=True``): straight-line
  paths without wrapping surfaces (H1120's, and gait10dof18musc's) legitimately flip sign
  near the extremes (ILIAC/PSOAS above about 105 deg hip flexion, GAS/HAM above about
  105 deg knee flexion, PSOAS about the lumbar joint above 45 deg extension).  Anomalies:
  for a coordinate of a muscle's known function (:data:`EXPECTED_SIGN`, in
  :mod:`stsbio.muscle_functions`; OpenSim signs: hip_flexion/adduction + flexion/adduction,
  knee_angle + extension, ankle_angle + dorsiflexion, arm_flex/add + flexion/adduction,
  elbow_flex + flexion) the expected sign holds over less than :data:`MIN_COVERAGE` (90 %)
  of the samples, or |r| stays below 1 mm; for a muscle the table does not know, the sign
  changes over the range (|r| above 1 mm on both sides) or |r| stays below 1 mm.  Secondary
  actions of known muscles (a hip flexor about hip rotation, ...) are reported, not judged:
  straight-line 3-D paths legitimately change their sign there.
* **normalized fiber length** l_M/l_opt, rigid-tendon estimate
  l_M = sqrt((L_MT - l_TS)^2 + (l_opt sin alpha_opt)^2) (constant-thickness pennation),
  standing and seated; anomalies below 0.5 or above 1.5.  A compliant tendon under load
  only shortens the fiber, so this is an upper bound at rest.
* **contacts**: the contact pairs: the model's own contact forces, then the ones
  :func:`stsbio.chair.add_environment` adds for the default chair; body geometry in no pair
  is noted.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Union

import numpy as np

from .spec import (GROUND, ContactForceSpec, ContactSphereSpec, CoordinateLimitForceSpec,
                   HuntCrossleyForceSpec, ModelSpec, SmoothSphereHalfSpaceForceSpec)

__all__ = ["check_model", "CheckReport", "MomentArmRow", "FiberRow", "ContactRow",
           "EXPECTED_SIGN", "FUNCTIONAL_RANGE_DEG", "MIN_COVERAGE", "format_report",
           "MIN_MOMENT_ARM", "FIBER_RANGE"]

MIN_MOMENT_ARM = 1e-3  # m: below this a moment arm counts as zero
FIBER_RANGE = (0.5, 1.5)
N_SAMPLES = 13
from .muscle_functions import EXPECTED_SIGN, FUNCTIONAL_RANGE_DEG, MIN_COVERAGE
from .muscle_functions import ROLE as _ROLE

_SIDE = re.compile(r"_(r|l)$")
_HEAD = re.compile(r"head|top|vertex", re.I)


def _base(name: str) -> str:
    return _SIDE.sub("", name).lower()


@dataclass
class MomentArmRow:
    muscle: str
    coordinate: str
    r_min: float  # m
    r_max: float
    consistent: bool
    expected: Optional[int]  # +1, -1 or None (unknown muscle or secondary action)
    problem: str = ""  # empty when fine
    coverage: float = float("nan")  # fraction of samples with the expected sign

    @property
    def ok(self) -> bool:
        return not self.problem


@dataclass
class FiberRow:
    muscle: str
    pose: str
    mtu_length: float
    norm_fiber_length: float
    problem: str = ""

    @property
    def ok(self) -> bool:
        return not self.problem


@dataclass
class ContactRow:
    name: str
    kind: str
    geometry_a: list
    geometry_b: list
    stiffness: float
    dissipation: float
    friction: tuple
    origin: str  # "model" (in the file) or "chair" (added by stsbio.chair.add_environment)


@dataclass
class CheckReport:
    model: str
    file: str
    mass: float
    standing_height: float
    height_source: str
    n_coordinates: int
    n_muscles: int
    moment_arms: list = field(default_factory=list)
    fibers: list = field(default_factory=list)
    contacts: list = field(default_factory=list)
    unpaired_geometry: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    ranges: dict = field(default_factory=dict)  # coordinate -> sampled (min, max) deg
    warnings: list = field(default_factory=list)
    anomalies: list = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.anomalies


# ----------------------------------------------------------------- helpers
def _spanned(spec: ModelSpec) -> dict[str, list[str]]:
    """muscle -> rotational coordinates of the joints between its path's bodies."""
    parent_joint = {j.child_body: j for j in spec.joints}

    def chain(body):  # joints from body up to ground
        out = []
        while body in parent_joint:
            j = parent_joint[body]
            out.append(j)
            body = j.parent_body
        return out

    result = {}
    for m in spec.muscles():
        joints = []
        bodies = [p.body for p in m.path.points]
        for a, b in zip(bodies, bodies[1:]):
            ca, cb = chain(a), chain(b)
            ids_a, ids_b = {id(j) for j in ca}, {id(j) for j in cb}
            for j in ca + cb:
                if (id(j) in ids_a) != (id(j) in ids_b) and j not in joints:
                    joints.append(j)
        coords = [c.name for j in joints for c in j.coordinates
                  if c.motion_type == "rotational" and j.parent_body != GROUND]
        result[m.name] = coords
    return result


def _ranges(spec: ModelSpec, full_range: bool = False) -> dict[str, tuple[float, float]]:
    """Coordinate ranges clipped to CoordinateLimitForce limits and (unless
    ``full_range``) to :data:`FUNCTIONAL_RANGE_DEG`."""
    rng = {c.name: tuple(c.range) for c in spec.coordinates()}
    if not full_range:
        for c, (lo, hi) in list(rng.items()):
            f = FUNCTIONAL_RANGE_DEG.get(_base(c))
            if f is not None:
                rng[c] = (max(lo, math.radians(f[0])), min(hi, math.radians(f[1])))
    for f in spec.forces:
        if isinstance(f, CoordinateLimitForceSpec) and f.coordinate in rng:
            lo, hi = rng[f.coordinate]
            rng[f.coordinate] = (max(lo, math.radians(f.lower_limit_deg)),
                                 min(hi, math.radians(f.upper_limit_deg)))
    return rng


def _standing(spec):
    from .poses import standing_pose
    return standing_pose(spec)


def _seated(spec) -> Optional[dict]:
    from .poses import seated_pose
    try:
        return seated_pose(spec)
    except KeyError:
        return None


def _state(model, pose: dict):
    st = model.make_state()
    for k, v in pose.items():
        st.set_coordinate(k, v)
    return st


def _height(spec: ModelSpec, model, st) -> tuple[float, str]:
    from .kinematics import body_transforms, marker_positions, station_positions
    if spec.markers:
        pos = marker_positions(model, st)
        names = list(model.marker_names)
        heads = [i for i, n in enumerate(names) if _HEAD.search(n)]
        idx = heads or list(range(len(names)))
        i = max(idx, key=lambda k: pos[k, 1])
        return float(pos[i, 1]), f"marker '{names[i]}' on {spec.markers[i].body}"
    best, src = -math.inf, "none"
    tf = body_transforms(model, st)
    for b, T in zip(model.body_names, tf):
        if T[1, 3] > best:
            best, src = float(T[1, 3]), f"origin of body '{b}'"
    for g in spec.contact_geometry:
        if isinstance(g, ContactSphereSpec) and g.body != GROUND:
            y = float(station_positions(model, st, g.body, g.location)[0, 1]) + g.radius
            if y > best:
                best, src = y, f"top of contact sphere '{g.name}'"
    return best, src + " (no marker: add a head_top marker for a real height)"


def _contacts(spec: ModelSpec) -> tuple[list[ContactRow], list[str]]:
    """The model's contact pairs, then those :func:`stsbio.chair.add_environment` adds."""
    from .chair import add_environment

    def row(f, origin):
        if isinstance(f, ContactForceSpec):
            return ContactRow(f.name, "ContactForce", list(f.geometry_a), list(f.geometry_b),
                              f.stiffness, f.dissipation,
                              (f.static_friction, f.dynamic_friction), origin)
        if isinstance(f, HuntCrossleyForceSpec):
            return ContactRow(f.name, "HuntCrossleyForce", list(f.geometry), [], f.stiffness,
                              f.dissipation, (f.static_friction, f.dynamic_friction), origin)
        if isinstance(f, SmoothSphereHalfSpaceForceSpec):
            return ContactRow(f.name, "SmoothSphereHalfSpaceForce", [f.sphere],
                              [f.half_space], f.stiffness, f.dissipation,
                              (f.static_friction, f.dynamic_friction), origin)
        return None

    rows = [r for r in (row(f, "model") for f in spec.forces) if r is not None]
    own = {r.name for r in rows}
    env = add_environment(spec)
    rows += [r for r in (row(f, "chair") for f in env.forces if f.name not in own)
             if r is not None]
    used = {g for r in rows for g in r.geometry_a + r.geometry_b}
    unpaired = [g.name for g in env.contact_geometry if g.name not in used and g.body != GROUND]
    return rows, unpaired


# ------------------------------------------------------------------- check
def check_model(model: Union[str, Path, ModelSpec], n_samples: int = N_SAMPLES,
                full_range: bool = False) -> CheckReport:
    """Run every check on a model (a shipped name, an .osim path or a ModelSpec).
    ``full_range``: sample moment arms over the whole limit range, not the functional one."""
    from .compile import compile_model
    from .paths import moment_arms, path_lengths
    from .poses import _spec_of
    spec = _spec_of(model)
    m = compile_model(spec)
    stand = _standing(spec)
    seated = _seated(spec)
    backgrounds = [("standing", stand)] + ([("seated", seated)] if seated else [])
    st = _state(m, stand)
    height, hsrc = _height(spec, m, st)
    rep = CheckReport(spec.name, spec.source_file, float(m.total_mass), height, hsrc,
                      m.n_coordinates, m.n_muscles, warnings=list(m.warnings))
    if not seated:
        rep.notes.append(f"no seated-pose recipe for '{spec.name}' in stsbio.poses: "
                         "seated fiber lengths and moment arms not checked")
    if not m.total_mass > 0:
        rep.anomalies.append(f"total mass {m.total_mass:g} kg: give the bodies their masses")

    # moment arms
    spanned = _spanned(spec)
    rng = _ranges(spec, full_range)
    rep.ranges = {c: (math.degrees(a), math.degrees(b)) for c, (a, b) in rng.items()}
    ci = m.coordinate_index
    samples: dict[str, np.ndarray] = {}
    for c in sorted({c for cs in spanned.values() for c in cs}):
        lo, hi = rng[c]
        lo, hi = max(lo, -math.pi), min(hi, math.pi)
        grid = np.linspace(lo, hi, n_samples)
        rows = []
        for _, bg in backgrounds:
            s = _state(m, bg)
            for q in grid:
                s.q[ci[c]] = q
                rows.append(moment_arms(m, s)[:, ci[c]])
        samples[c] = np.array(rows)  # (n_bg * n_samples, n_muscles)
    for k, name in enumerate(m.muscle_names):
        exp_table = EXPECTED_SIGN.get(_base(name))
        for c in spanned.get(name, []):
            r = samples[c][:, k]
            rmin, rmax = float(r.min()), float(r.max())
            consistent = not (rmin < -MIN_MOMENT_ARM and rmax > MIN_MOMENT_ARM)
            exp = (exp_table or {}).get(_base(c))
            cover = float(np.mean(exp * r > 0)) if exp else float("nan")
            row = MomentArmRow(name, c, rmin, rmax, consistent, exp, coverage=cover)
            pts = ", ".join(sorted({p.body for p in spec.muscles()[k].path.points}))
            if exp_table is not None and exp is None:
                pass  # a secondary action of a known muscle: reported, not judged
            elif max(abs(rmin), abs(rmax)) < MIN_MOMENT_ARM:
                row.problem = (f"{name} spans {c} but its moment arm stays below "
                               f"{MIN_MOMENT_ARM * 1e3:g} mm: check its path points ({pts})")
            elif exp is None and not consistent:
                row.problem = (f"{name} moment arm about {c} changes sign over the range "
                               f"({rmin * 100:+.2f}..{rmax * 100:+.2f} cm): a path point "
                               f"crosses the joint axis; check the points on {pts}")
            elif exp is not None and cover < MIN_COVERAGE:
                role = _ROLE.get((_base(c), exp), "")
                got = _ROLE.get((_base(c), -exp), "the opposite")
                if not consistent:
                    row.problem = (f"{name} moment arm about {c} changes sign over the range "
                                   f"({rmin * 100:+.2f}..{rmax * 100:+.2f} cm; {role} over "
                                   f"only {100 * cover:.0f}% of it): a path point crosses "
                                   f"the joint axis; check the points on {pts}")
                else:
                    row.problem = (f"{name} is a {role} but acts as a {got} about {c} "
                                   f"(r {rmin * 100:+.2f}..{rmax * 100:+.2f} cm): a path point"
                                   f" is on the wrong side of the joint; check the points on "
                                   f"{pts}")
            rep.moment_arms.append(row)
            if row.problem:
                rep.anomalies.append(row.problem)

    # fiber lengths
    mus = spec.muscles()
    lo_ = np.array([x.optimal_fiber_length for x in mus])
    lts = np.array([x.tendon_slack_length for x in mus])
    pen = np.array([x.pennation_angle_at_optimal for x in mus])
    for pname, pose in backgrounds:
        L = path_lengths(m, _state(m, pose))
        lm = np.sqrt(np.maximum(L - lts, 0.0) ** 2 + (lo_ * np.sin(pen)) ** 2) / lo_
        for k, name in enumerate(m.muscle_names):
            row = FiberRow(name, pname, float(L[k]), float(lm[k]))
            if not FIBER_RANGE[0] <= lm[k] <= FIBER_RANGE[1]:
                # tendon slack length that would give l_M = l_opt at this pose
                want = L[k] - lo_[k] * math.cos(pen[k])
                row.problem = (f"{name} normalized fiber length {lm[k]:.2f} when {pname} "
                               f"(outside {FIBER_RANGE[0]}..{FIBER_RANGE[1]}; L_MT "
                               f"{L[k]:.3f} m): check tendon_slack_length "
                               f"{lts[k]:.3f} m (l_M = l_opt here needs {want:.3f} m), "
                               "optimal_fiber_length or the path points")
                rep.anomalies.append(row.problem)
            rep.fibers.append(row)

    rep.contacts, rep.unpaired_geometry = _contacts(spec)
    if not rep.contacts:
        rep.notes.append("no contact pairs (the model has no contact geometry on its bodies)")
    for g in rep.unpaired_geometry:
        rep.notes.append(f"contact geometry '{g}' is in no contact pair")
    return rep


# ------------------------------------------------------------------ report
def format_report(rep: CheckReport) -> str:
    out = []
    w = out.append
    w(f"model            {rep.model}  ({rep.file})")
    w(f"mass             {rep.mass:.4f} kg")
    w(f"standing height  {rep.standing_height:.3f} m  ({rep.height_source})")
    w(f"coordinates      {rep.n_coordinates}    muscles {rep.n_muscles}")
    w("")
    mw = max([10] + [len(r.muscle) for r in rep.moment_arms + rep.fibers])
    w("moment arms (cm; OpenSim sign: + hip flexion, + knee extension, + dorsiflexion)")
    w(f"  {'muscle':<{mw}} {'coordinate':<18} {'range deg':>11} {'min':>7} {'max':>7}  "
      f"{'sign':<13} {'expected':<14} ok")
    for r in rep.moment_arms:
        sign = ("+" if r.r_min > -MIN_MOMENT_ARM else "-" if r.r_max < MIN_MOMENT_ARM
                else "mixed") if max(abs(r.r_min), abs(r.r_max)) >= MIN_MOMENT_ARM else "zero"
        exp = _ROLE.get((_base(r.coordinate), r.expected), "-") if r.expected else "-"
        lo, hi = rep.ranges.get(r.coordinate, (math.nan, math.nan))
        w(f"  {r.muscle:<{mw}} {r.coordinate:<18} {lo:5.0f}..{hi:<4.0f} {r.r_min * 100:7.2f} "
          f"{r.r_max * 100:7.2f}  {sign + (' consistent' if r.consistent else ''):<13} "
          f"{exp:<14} {'yes' if r.ok else 'NO'}")
    w("")
    poses = sorted({f.pose for f in rep.fibers}, key=lambda p: p != "standing")
    w("normalized fiber length l_M/l_opt (rigid tendon), ok within "
      f"{FIBER_RANGE[0]}..{FIBER_RANGE[1]}")
    w(f"  {'muscle':<{mw}} " + " ".join(f"{p:>10}" for p in poses) + "  ok")
    by = {(f.muscle, f.pose): f for f in rep.fibers}
    for name in dict.fromkeys(f.muscle for f in rep.fibers):
        cells = [by[(name, p)] for p in poses]
        w(f"  {name:<{mw}} " + " ".join(f"{c.norm_fiber_length:10.2f}" for c in cells)
          + f"  {'yes' if all(c.ok for c in cells) else 'NO'}")
    w("")
    w("contact pairs (from: model = the file, chair = stsbio.chair.add_environment with the "
      "default chair)")
    w(f"  {'name':<10} {'from':<6} {'kind':<13} {'stiffness':>10} {'damping':>8} "
      f"{'mu s/d':>8}  geometry")
    for c in rep.contacts:
        w(f"  {c.name:<10} {c.origin:<6} {c.kind:<13} {c.stiffness:8.4g}Pa {c.dissipation:6g}s/m"
          f" {c.friction[0]:g}/{c.friction[1]:g}  {' '.join(c.geometry_a)} x "
          f"{' '.join(c.geometry_b)}")
    for n in rep.notes:
        w(f"note: {n}")
    for x in rep.warnings:
        w(f"warning: {x}")
    w("")
    if rep.anomalies:
        w(f"{len(rep.anomalies)} anomal{'y' if len(rep.anomalies) == 1 else 'ies'} (fix these):")
        for a in rep.anomalies:
            w(f"  - {a}")
    else:
        w("OK: no anomalies")
    return "\n".join(out)


def report_dict(rep: CheckReport) -> dict:
    """A JSON-ready dict of the report."""
    import dataclasses
    d = dataclasses.asdict(rep)
    d["ok"] = rep.ok
    return d
