"""Compile a :class:`~stsbio.spec.ModelSpec` into a frozen :class:`~stsbio.model.Model`.

``compile_model(spec)`` validates the spec (``stsbio.validate.validate_spec``), checks the
tree topology, and builds the Simbody system in the private shim (``stsbio._shim``) from
flat arrays.  Everything the shim receives has been checked here first.

How OpenSim joints become Simbody mobilizers (as OpenSim 4.6 does it):

* ``CustomJoint`` -> ``MobilizedBody::FunctionBased`` with one mobility per coordinate,
  numbered by the coordinate's first appearance across rotation1..translation3 (OpenSim
  4.6 reorders the joint's coordinates the same way).  Each of the six
  ``SpatialTransform`` axes gets its function of (at most) one coordinate; an axis without
  a function is Constant 0, as OpenSim 4's ``TransformAxis`` default, even if it names a
  coordinate (a warning says so).  Axes are passed as written (OpenSim 4 no longer
  rewrites unused rotation axes; ``constructIndependentAxes`` only converts pre-1.9 files).
  Where a native Simbody mobilizer moves the body identically -- every axis function affine
  (Constant, LinearFunction, ...), each moving axis driven by its own coordinate with slope
  +-1, the moving axes orthonormal -- that mobilizer is used instead (Pin, Slider, Planar,
  Gimbal or Bushing, with constant rotations folded into the joint frames; u = qdot as
  before): same kinematics and dynamics to round-off, several times cheaper per step
  (``shim/joint_mapping.cpp``).  Rajagopal2016's pelvis, hips, back and shoulders are such.
* Pin, Slider, Weld, Universal, Ball, Free, Planar, Gimbal -> the Simbody mobilizer of the
  same name; Ball and Free use body-fixed X-Y-Z Euler angles (``setUseEulerAngles``), so
  their u are angular velocities, not angle rates.
* Frames: ``parent_offset``/``child_offset`` are the joint frames in the parent and child
  bodies (translation + body-fixed XYZ angles).

Unsupported here (reported in ``model.warnings``): wrap objects on muscle paths (the path
is the straight line through its points).

Simulation elements (used by :class:`stsbio.integrator.Integrator`, never by the kinematic
and dynamic queries): locked coordinates (a mobilizer whose coordinates are all locked is
locked as a whole, Simbody's prescribed-motion lock, rather than constrained), CoordinateLimitForce, CoordinateActuator, contact
geometry and contact pairs.  Every element is compiled, also those with
``applies_force=False`` (they keep their name and index and apply nothing).  Contact pairs,
one reported name each (``model.contact_names``):

* ``ContactForceSpec``: every geometry of ``geometry_a`` with every one of ``geometry_b``
  (pairs on one body are skipped); named ``name`` if there is one pair, else
  ``name.<a>.<b>``; the force is reported on a's body.
* ``HuntCrossleyForceSpec``: every two geometries of ``geometry`` on different bodies
  (OpenSim's contact set); a is the one that is not a half-space (the first listed when
  both or neither are); names as above.
* ``SmoothSphereHalfSpaceForceSpec``: the sphere (a) and the half-space (b), named ``name``.
"""
from __future__ import annotations

import copy
import math
from typing import Optional

import numpy as np

from .errors import ModelError, warning_text
from .spec import (GROUND, Constant, ContactBoxSpec, ContactCapsuleSpec, ContactForceSpec,
                   ContactHalfSpaceSpec, ContactSphereSpec, CoordinateActuatorSpec,
                   CoordinateCouplerConstraintSpec, CoordinateLimitForceSpec, Function,
                   HuntCrossleyForceSpec, JointSpec, LinearFunction, ModelSpec,
                   MultiplierFunction, MuscleSpec, PiecewiseLinearFunction, PolynomialFunction,
                   SimmSpline, SmoothSphereHalfSpaceForceSpec, Source)

__all__ = ["compile_model"]

#: engine choices passed to the shim (tests switch them off to compare with OpenSim's
#: construction: FunctionBased mobilizers for every CustomJoint, ConstantSpeed locks;
#: contact_broadphase off runs every contact pair's narrow-phase test, same forces;
#: direct_couplers off leaves the coordinate couplers to Simbody's constraints, same dynamics)
_ENGINE_OPTIONS = {"native_custom_joints": True, "mobilizer_locks": True,
                   "contact_broadphase": True, "direct_couplers": True}

_N_COORDS = {"PinJoint": 1, "SliderJoint": 1, "WeldJoint": 0, "UniversalJoint": 2,
             "BallJoint": 3, "FreeJoint": 6, "PlanarJoint": 3, "GimbalJoint": 3}
_AXIS_NAMES = ("rotation1", "rotation2", "rotation3",
               "translation1", "translation2", "translation3")
_DEFAULT_AXES = ((1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 0, 0), (0, 1, 0), (0, 0, 1))


class _FunctionTable:
    """Function descriptors for the shim: (kind, params, inner id)."""

    def __init__(self, system):
        self._sys = system

    def add(self, f: Function, src: Source) -> int:
        s = self._sys
        if isinstance(f, Constant):
            return s.add_function(0, [float(f.value)], -1)
        if isinstance(f, LinearFunction):
            return s.add_function(1, [float(f.slope), float(f.intercept)], -1)
        if isinstance(f, (SimmSpline, PiecewiseLinearFunction)):
            x, y = [float(v) for v in f.x], [float(v) for v in f.y]
            if len(x) != len(y) or len(x) < 2:
                raise ModelError(f"{type(f).__name__} needs >= 2 points with as many x as y "
                                 f"(got {len(x)} x, {len(y)} y)", src)
            if any(b < a for a, b in zip(x, x[1:])):
                raise ModelError(f"{type(f).__name__} x values must be non-decreasing", src)
            return s.add_function(2 if isinstance(f, SimmSpline) else 3, x + y, -1)
        if isinstance(f, PolynomialFunction):
            c = [float(v) for v in f.coefficients] or [0.0]
            return s.add_function(4, c, -1)
        if isinstance(f, MultiplierFunction):
            inner = self.add(f.function, src)
            return s.add_function(5, [float(f.scale)], inner)
        raise ModelError(f"unsupported function type {type(f).__name__}", src)


def _offset6(off) -> list[float]:
    return [float(v) for v in off.translation] + [float(v) for v in off.orientation]


def _simbody_inertia(b) -> tuple[list[float], Optional[str]]:
    """The inertia (about the mass center) that Simbody will accept, and a warning if it had
    to change it.  Simbody rejects inertias whose principal moments violate the triangle
    inequality (OpenSim's Release build does not check; LaiArnold's toes have
    0.0001, 0.0002, 0.001).  The smallest principal moment is raised just enough."""
    I6 = [float(v) for v in b.inertia]
    ixx, iyy, izz, ixy, ixz, iyz = I6
    J = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    w, V = np.linalg.eigh(J)
    slop = max(float(np.sum(np.diag(J))), 1.0) * 1e-9
    if b.mass == 0 or w[0] + w[1] + slop >= w[2]:
        return I6, None
    w2 = w.copy()
    w2[0] = w[2] - w[1]
    J2 = (V * w2) @ V.T
    fixed = [J2[0, 0], J2[1, 1], J2[2, 2], J2[0, 1], J2[0, 2], J2[1, 2]]
    msg = (f"body '{b.name}': inertia {tuple(I6)} violates the triangle inequality "
           f"(principal moments {tuple(float(f'{v:.6g}') for v in w)}); Simbody rejects it, "
           f"so its smallest principal moment was raised to {w2[0]:.6g} "
           f"(inertia used: {tuple(float(f'{v:.9g}') for v in fixed)})")
    return fixed, warning_text(msg, b.source)


def _topological_joints(spec: ModelSpec) -> list[JointSpec]:
    """Joints ordered parent before child; checks that the bodies form a tree on ground."""
    bodies = {b.name for b in spec.bodies}
    parent_of: dict[str, JointSpec] = {}
    for j in spec.joints:
        if j.child_body == GROUND:
            raise ModelError(f"joint '{j.name}': ground cannot be a child body "
                             "(reversed joints are not supported)", j.source)
        if j.child_body not in bodies:
            raise ModelError(f"joint '{j.name}': unknown child body '{j.child_body}'", j.source)
        if j.parent_body != GROUND and j.parent_body not in bodies:
            raise ModelError(f"joint '{j.name}': unknown parent body '{j.parent_body}'", j.source)
        if j.child_body in parent_of:
            raise ModelError(f"joint '{j.name}': body '{j.child_body}' already has joint "
                             f"'{parent_of[j.child_body].name}' (closed loops are not "
                             "supported)", j.source)
        parent_of[j.child_body] = j
    for b in spec.bodies:
        if b.name not in parent_of:
            raise ModelError(f"body '{b.name}' has no joint connecting it to the model",
                             b.source)
    order: list[JointSpec] = []
    placed = {GROUND}
    pending = list(spec.joints)
    while pending:
        rest = [j for j in pending if j.parent_body not in placed]
        ready = [j for j in pending if j.parent_body in placed]
        if not ready:
            j = rest[0]
            raise ModelError(f"joint '{j.name}': body '{j.child_body}' is not connected to "
                             "ground (kinematic loop)", j.source)
        for j in ready:
            order.append(j)
            placed.add(j.child_body)
        pending = rest
    return order


def _custom_joint_args(j: JointSpec, table: _FunctionTable, warnings: list[str]):
    names = [c.name for c in j.coordinates]
    axes_specs = list(j.spatial_transform)
    if not axes_specs:
        axes_specs = [None] * 6
    if len(axes_specs) != 6:
        raise ModelError(f"CustomJoint '{j.name}': SpatialTransform needs 6 axes, "
                         f"got {len(axes_specs)}", j.source)
    # OpenSim numbers axis arguments by first appearance over the six axes.
    st_order: list[str] = []
    for ax in axes_specs:
        for c in (ax.coordinates if ax else []):
            if c not in st_order:
                st_order.append(c)
    if set(st_order) != set(names) or len(st_order) != len(names):
        raise ModelError(f"CustomJoint '{j.name}': coordinates {names} must be exactly the "
                         f"SpatialTransform's coordinates {st_order}", j.source)
    axes, fns, args = [], [], []
    for i, ax in enumerate(axes_specs):
        src = ax.source if ax else j.source
        coords = list(ax.coordinates) if ax else []
        vec = tuple(float(v) for v in (ax.axis if ax else _DEFAULT_AXES[i]))
        if not all(math.isfinite(v) for v in vec) or math.sqrt(sum(v * v for v in vec)) < 1e-12:
            raise ModelError(f"CustomJoint '{j.name}' {_AXIS_NAMES[i]}: axis must be a "
                             f"nonzero vector, got {vec}", src)
        f = ax.function if ax else None
        if len(coords) > 1:
            raise ModelError(f"CustomJoint '{j.name}' {_AXIS_NAMES[i]}: functions of several "
                             "coordinates are not supported", src)
        if f is None:
            # OpenSim 4: TransformAxis.function defaults to Constant(0), coordinates or not
            if coords:
                warnings.append(warning_text(
                    f"CustomJoint '{j.name}' {_AXIS_NAMES[i]}: axis names coordinate(s) "
                    f"{coords} but has no function; as in OpenSim 4.6 it is Constant 0 (the "
                    "coordinate does not move this axis)", src))
            f = Constant(0.0)
        axes.extend(vec)
        fns.append(table.add(f, src))
        args.append([st_order.index(c) for c in coords])
    return st_order, axes, fns, args


def _path_arrays(m: MuscleSpec, body_index: dict, coord_index: dict, table: _FunctionTable,
                 coord_range: dict, warnings: list[str]):
    pts = m.path.points
    k = len(pts)
    mobod = np.zeros(k, dtype=np.int32)
    kind = np.zeros(k, dtype=np.int32)
    loc = np.zeros((k, 3))
    coord = np.full(k, -1, dtype=np.int32)
    rng = np.zeros((k, 2))
    fn = np.full((k, 3), -1, dtype=np.int32)
    fcoord = np.full((k, 3), -1, dtype=np.int32)
    frame = np.zeros((k, 6))
    for i, p in enumerate(pts):
        if p.body not in body_index:
            raise ModelError(f"muscle '{m.name}' point '{p.name}': unknown body '{p.body}'",
                             p.source)
        mobod[i] = body_index[p.body]
        loc[i] = p.location
        if p.kind == "fixed":
            pass
        elif p.kind == "conditional":
            kind[i] = 1
            if p.coordinate not in coord_index:
                raise ModelError(f"muscle '{m.name}' point '{p.name}': unknown coordinate "
                                 f"'{p.coordinate}'", p.source)
            coord[i] = coord_index[p.coordinate]
            rng[i] = p.range
        elif p.kind == "moving":
            kind[i] = 2
            frame[i] = _offset6(p.frame_offset)
            for a in range(3):
                f, c = p.location_functions[a], p.location_coordinates[a]
                if f is None:
                    continue
                if c not in coord_index:
                    raise ModelError(f"muscle '{m.name}' point '{p.name}': unknown coordinate "
                                     f"'{c}' for the {'xyz'[a]} location", p.source)
                fn[i, a] = table.add(f, p.source)
                fcoord[i, a] = coord_index[c]
            # OpenSim evaluates a MovingPathPoint at its coordinate clamped to the
            # coordinate's range (whatever `clamped` says); the shim clamps to rng[i].
            used = {c for c, f in zip(p.location_coordinates, p.location_functions) if f}
            if used:
                ranges = {coord_range[c] for c in used}
                rng[i] = next(iter(ranges))
                if len(ranges) > 1:
                    warnings.append(warning_text(
                        f"muscle {m.name} point {p.name}: location functions of coordinates "
                        f"with different ranges ({', '.join(sorted(used))}); all are clamped "
                        f"to the range of one of them", p.source))
        else:
            raise ModelError(f"muscle '{m.name}' point '{p.name}': unknown kind '{p.kind}'",
                             p.source)
    return mobod, kind, loc, coord, rng, fn, fcoord, frame


def _run_validator(spec: ModelSpec) -> None:
    try:
        from .validate import validate_spec
    except ImportError:  # the validator is optional at this layer
        return
    validate_spec(spec)


def compile_model(spec: ModelSpec):
    """Validate ``spec`` and build the frozen :class:`~stsbio.model.Model`.

    The spec is deep-copied: later edits to ``spec`` do not change the model.
    Raises :class:`~stsbio.errors.ModelError` for bad input.
    """
    from .model import Model
    from .native import shim

    _shim = shim()

    if not isinstance(spec, ModelSpec):
        raise TypeError(f"compile_model expects a ModelSpec, got {type(spec).__name__}")
    spec = copy.deepcopy(spec)
    _run_validator(spec)
    warnings = list(spec.warnings)

    g = [float(v) for v in spec.gravity]
    if len(g) != 3 or not all(math.isfinite(v) for v in g):
        raise ModelError(f"gravity must be 3 finite numbers, got {spec.gravity!r}")

    coords = spec.coordinates()
    coord_index: dict[str, int] = {}
    for i, c in enumerate(coords):
        if c.name in coord_index:
            raise ModelError(f"duplicate coordinate name '{c.name}'", c.source)
        coord_index[c.name] = i
    names = [b.name for b in spec.bodies]
    if len(set(names)) != len(names) or GROUND in names:
        dup = next(n for n in names if names.count(n) > 1 or n == GROUND)
        raise ModelError(f"duplicate or reserved body name '{dup}'", spec.body(dup).source)

    sys_ = _shim.System()
    sys_.set_engine_options(bool(_ENGINE_OPTIONS["native_custom_joints"]),
                            bool(_ENGINE_OPTIONS["mobilizer_locks"]),
                            bool(_ENGINE_OPTIONS.get("contact_broadphase", True)),
                            bool(_ENGINE_OPTIONS.get("direct_couplers", True)))
    sys_.set_gravity(g)
    table = _FunctionTable(sys_)
    body_index = {GROUND: 0}
    joint_body: dict[str, int] = {}
    for j in _topological_joints(spec):
        b = spec.body(j.child_body)
        ids = [coord_index[c.name] for c in j.coordinates]
        if j.type == "CustomJoint":
            # mobility k is the k-th coordinate in SpatialTransform order (as OpenSim 4.6,
            # which also reorders the joint's coordinates that way)
            st_order, axes, fns, args = _custom_joint_args(j, table, warnings)
            ids = [coord_index[c] for c in st_order]
        elif j.type in _N_COORDS:
            if len(ids) != _N_COORDS[j.type]:
                raise ModelError(f"{j.type} '{j.name}' needs {_N_COORDS[j.type]} coordinates, "
                                 f"got {len(ids)}", j.source)
            axes, fns, args = [], [], []
        else:
            raise ModelError(f"joint '{j.name}': unsupported joint type '{j.type}'", j.source)
        inertia, msg = _simbody_inertia(b)
        if msg:
            warnings.append(msg)
        try:
            mob = sys_.add_body(j.type, body_index[j.parent_body], float(b.mass),
                                [float(v) for v in b.mass_center], inertia,
                                _offset6(j.parent_offset), _offset6(j.child_offset), ids, axes,
                                fns, args)
        except (ValueError, RuntimeError) as e:
            raise ModelError(f"joint '{j.name}' / body '{b.name}': {e}", j.source) from None
        body_index[b.name] = mob
        joint_body[j.name] = mob

    for k in spec.constraints:
        if not isinstance(k, CoordinateCouplerConstraintSpec):
            warnings.append(warning_text(f"constraint '{k.name}' ({type(k).__name__}) is not "
                                         "supported and was ignored", k.source))
            continue
        if not k.enforced:
            continue
        if len(k.independent_coordinates) != 1:
            raise ModelError(f"CoordinateCouplerConstraint '{k.name}': exactly one independent "
                             f"coordinate is supported, got {k.independent_coordinates}",
                             k.source)
        for c in [k.dependent_coordinate, *k.independent_coordinates]:
            if c not in coord_index:
                raise ModelError(f"CoordinateCouplerConstraint '{k.name}': unknown coordinate "
                                 f"'{c}'", k.source)
        sys_.add_coupler(coord_index[k.dependent_coordinate],
                         coord_index[k.independent_coordinates[0]], table.add(k.function, k.source))

    for mk in spec.markers:
        if mk.body not in body_index:
            raise ModelError(f"marker '{mk.name}': unknown body '{mk.body}'", mk.source)
        sys_.add_marker(body_index[mk.body], [float(v) for v in mk.location])

    coord_range = {c.name: tuple(float(v) for v in c.range) for c in coords}
    muscles = spec.muscles()
    for m in muscles:
        if m.path.wraps:
            warnings.append(warning_text(f"muscle {m.name}: wrapping not supported, path "
                                         "ignores wrap objects", m.source))
        sys_.add_path(*_path_arrays(m, body_index, coord_index, table, coord_range, warnings))
    for i, m in enumerate(muscles):
        if not m.applies_force:
            sys_.set_path_enabled(i, False)
    sim = _simulation_elements(spec, sys_, coords, coord_index, body_index, warnings)

    try:
        sys_.finalize()
    except (ValueError, RuntimeError) as e:
        raise ModelError(f"model '{spec.name}' could not be built: {e}") from None
    return Model._from_compiled(spec, sys_, coord_index, body_index, joint_body, warnings, sim)


_GEOM_KIND = {ContactSphereSpec: 0, ContactHalfSpaceSpec: 1, ContactBoxSpec: 2,
              ContactCapsuleSpec: 3}
_CURVED = (ContactSphereSpec, ContactCapsuleSpec)


def _simulation_elements(spec, sys_, coords, coord_index, body_index, warnings) -> dict:
    """Locks, limit forces, actuators and contacts into the shim; returns their names."""
    for c in coords:
        if c.locked:
            sys_.add_lock(coord_index[c.name])
        if c.prescribed:
            warnings.append(warning_text(f"coordinate '{c.name}' is prescribed; the "
                                         "Integrator does not prescribe it (it moves freely)",
                                         c.source))
    rotational = {c.name: c.motion_type == "rotational" for c in coords}
    limit_names, actuator_names, contact_names = [], [], []
    for f in spec.forces:
        if isinstance(f, CoordinateLimitForceSpec):
            if f.coordinate not in coord_index:
                raise ModelError(f"CoordinateLimitForce '{f.name}': unknown coordinate "
                                 f"'{f.coordinate}'", f.source)
            w = math.pi / 180.0 if rotational[f.coordinate] else 1.0
            vals = [f.upper_limit_deg, f.lower_limit_deg, f.upper_stiffness, f.lower_stiffness,
                    f.damping, f.transition_deg]
            if not all(math.isfinite(v) for v in vals) or f.transition_deg < 0:
                raise ModelError(f"CoordinateLimitForce '{f.name}': parameters must be finite "
                                 "(transition >= 0)", f.source)
            sys_.add_limit_force(coord_index[f.coordinate], w * f.upper_limit_deg,
                                 w * f.lower_limit_deg, f.upper_stiffness / w,
                                 f.lower_stiffness / w, f.damping / w, w * f.transition_deg,
                                 bool(f.applies_force))
            limit_names.append(f.name)
        elif isinstance(f, CoordinateActuatorSpec):
            if f.coordinate not in coord_index:
                raise ModelError(f"CoordinateActuator '{f.name}': unknown coordinate "
                                 f"'{f.coordinate}'", f.source)
            lo = float(f.min_control) if math.isfinite(f.min_control) else -1e300
            hi = float(f.max_control) if math.isfinite(f.max_control) else 1e300
            if not math.isfinite(f.optimal_force) or lo > hi:
                raise ModelError(f"CoordinateActuator '{f.name}': optimal_force must be finite "
                                 "and min_control <= max_control", f.source)
            sys_.add_actuator(coord_index[f.coordinate], float(f.optimal_force), lo, hi,
                              bool(f.applies_force))
            actuator_names.append(f.name)

    geoms = {g.name: g for g in spec.contact_geometry}
    gid: dict[str, int] = {}

    def geom_id(name: str, f) -> int:
        if name in gid:
            return gid[name]
        g = geoms.get(name)
        if g is None:
            raise ModelError(f"{type(f).__name__[:-4]} '{f.name}': unknown contact geometry "
                             f"'{name}'", f.source)
        if g.body not in body_index:
            raise ModelError(f"contact geometry '{g.name}': unknown body '{g.body}'", g.source)
        radius = float(getattr(g, "radius", 0.0))
        half_length = float(getattr(g, "half_length", 0.0))
        hd = [float(v) for v in getattr(g, "half_dimensions", (1.0, 1.0, 1.0))]
        X6 = [float(v) for v in g.location] + [float(v) for v in g.orientation]
        try:
            gid[name] = sys_.add_contact_geometry(_GEOM_KIND[type(g)], body_index[g.body], X6,
                                                  radius, half_length, hd)
        except ValueError as e:
            raise ModelError(f"contact geometry '{g.name}': {e}", g.source) from None
        return gid[name]

    def supported(a, b) -> bool:
        return isinstance(a, _CURVED) or isinstance(b, _CURVED)

    def add_pair(f, model_kind, a, b, params, name):
        ga, gb = geoms[a], geoms[b]
        if not supported(ga, gb):
            raise ModelError(f"{type(f).__name__[:-4]} '{f.name}': contact between "
                             f"{type(ga).__name__[:-4]} '{a}' and {type(gb).__name__[:-4]} "
                             f"'{b}' is not supported (one of them must be a sphere or a "
                             "capsule)", f.source)
        ia, ib = geom_id(a, f), geom_id(b, f)
        try:
            sys_.add_contact_pair(model_kind, ia, ib, *params, bool(f.applies_force))
        except ValueError as e:
            raise ModelError(f"{type(f).__name__[:-4]} '{f.name}': {e}", f.source) from None
        contact_names.append(name)

    def add_hunt_crossley_pairs(f, model_kind, pairs):
        """Every pair of ``f`` (a ContactForce or HuntCrossleyForce: the same parameters),
        named ``f.name`` when it is the only one, else ``f.name.a.b``."""
        params = (float(f.stiffness), float(f.dissipation), float(f.static_friction),
                  float(f.dynamic_friction), float(f.viscous_friction),
                  float(f.transition_velocity), 0.0, 0.0, 0.0)
        for a, b in pairs:
            add_pair(f, model_kind, a, b, params,
                     f.name if len(pairs) == 1 else f"{f.name}.{a}.{b}")

    for f in spec.forces:
        if isinstance(f, ContactForceSpec):
            pairs = [(a, b) for a in f.geometry_a for b in f.geometry_b
                     if a in geoms and b in geoms and geoms[a].body != geoms[b].body]
            for a in list(f.geometry_a) + list(f.geometry_b):
                if a not in geoms:
                    raise ModelError(f"ContactForce '{f.name}': unknown contact geometry "
                                     f"'{a}'", f.source)
            if not pairs:
                warnings.append(warning_text(f"ContactForce '{f.name}' has no geometry pair on "
                                             "two different bodies; it applies nothing",
                                             f.source))
            add_hunt_crossley_pairs(f, 0, pairs)
        elif isinstance(f, HuntCrossleyForceSpec):
            for g in f.geometry:
                if g not in geoms:
                    raise ModelError(f"HuntCrossleyForce '{f.name}': unknown contact geometry "
                                     f"'{g}'", f.source)
            pairs = []
            for i, a in enumerate(f.geometry):
                for b in f.geometry[i + 1:]:
                    if geoms[a].body == geoms[b].body:
                        continue
                    if isinstance(geoms[a], ContactHalfSpaceSpec) and not isinstance(
                            geoms[b], ContactHalfSpaceSpec):
                        a, b = b, a
                    pairs.append((a, b))
            add_hunt_crossley_pairs(f, 1, pairs)
        elif isinstance(f, SmoothSphereHalfSpaceForceSpec):
            if not isinstance(geoms.get(f.sphere), ContactSphereSpec) or not isinstance(
                    geoms.get(f.half_space), ContactHalfSpaceSpec):
                raise ModelError(f"SmoothSphereHalfSpaceForce '{f.name}': needs a ContactSphere "
                                 "and a ContactHalfSpace", f.source)
            params = (float(f.stiffness), float(f.dissipation), float(f.static_friction),
                      float(f.dynamic_friction), float(f.viscous_friction),
                      float(f.transition_velocity), float(f.constant_contact_force),
                      float(f.hertz_smoothing), float(f.hunt_crossley_smoothing))
            add_pair(f, 2, f.sphere, f.half_space, params, f.name)
    return {"limit_force_names": tuple(limit_names), "actuator_names": tuple(actuator_names),
            "contact_names": tuple(contact_names)}
