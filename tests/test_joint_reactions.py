"""Integrator.joint_reactions: joint loads under every force a step applies.

Convention (OpenSim's Joint.calcReactionOnChildExpressedInGround): row j is
``[moment(3), force(3)]``, the load joint j's parent applies to its child body at the
origin of the joint's child frame, expressed in ground.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from stsbio.compile import compile_model
from stsbio.dynamics import joint_reaction_forces
from stsbio.integrator import Integrator, StepStatus
from stsbio.spec import (BodySpec, ContactForceSpec, ContactHalfSpaceSpec, ContactSphereSpec,
                         CoordinateActuatorSpec, CoordinateSpec, GeometryPathSpec, JointSpec,
                         ModelSpec, MuscleSpec, Offset, PathPointSpec)

G = 9.80665


def _dict_rows(integ, R):
    return {j: R[i] for i, j in enumerate(integ.joint_names)}


def test_equals_dynamics_joint_reaction_forces_without_muscles_or_contacts():
    """Joint zoo (every joint type, couplers, FunctionBased mobilizers), zero tensions: the
    same loads as stsbio.dynamics.joint_reaction_forces (gravity only) to round-off."""
    from engine_cases import synthetic_spec

    m = compile_model(synthetic_spec())
    st = m.make_state()
    rng = np.random.default_rng(3)
    st.u = rng.uniform(-1, 1, m.n_coordinates)
    st.satisfy_couplers()
    ref = joint_reaction_forces(m, st)
    integ = Integrator(m, st)
    R = integ.joint_reactions()
    assert R.shape == (len(m._joint_body), 6)
    assert sorted(integ.joint_names) == sorted(ref)
    scale = max(np.abs(v).max() for v in ref.values())
    for j, v in _dict_rows(integ, R).items():
        np.testing.assert_allclose(v, ref[j], rtol=0, atol=1e-10 * scale, err_msg=j)
    out = np.empty_like(R)
    assert integ.joint_reactions(out=out) is out
    np.testing.assert_array_equal(out, R)
    with pytest.raises(ValueError):
        integ.joint_reactions(out=np.empty((R.shape[0] + 1, 6)))


def _chain_spec(q0=0.0, upright=False, forces=(), muscles=(), weld0=False):
    """ground -pin0-> link0 -pin1-> link1; links 0.5 m, com 0.25 m from the proximal end
    (below it, or above it when ``upright``); ``weld0``: link0 welded to ground."""
    s = 1.0 if upright else -1.0
    bodies = [BodySpec("link0", 2.0, (0.0, 0.25 * s, 0.0), (0.03, 0.003, 0.03, 0, 0, 0)),
              BodySpec("link1", 1.5, (0.0, 0.25 * s, 0.0), (0.02, 0.002, 0.02, 0, 0, 0))]
    c0 = [] if weld0 else [CoordinateSpec("q0", default_value=q0, range=(-10, 10))]
    joints = [JointSpec("pin0", "WeldJoint" if weld0 else "PinJoint", "ground", "link0",
                        Offset((0.0, 1.0, 0.0)), Offset(), c0),
              JointSpec("pin1", "PinJoint", "link0", "link1", Offset((0.0, 0.5 * s, 0.0)),
                        Offset(), [CoordinateSpec("q1", default_value=0.0, range=(-10, 10))])]
    return ModelSpec("chain", (0.0, -G, 0.0), bodies, joints, forces=list(forces) + list(muscles))


@pytest.mark.parametrize("upright", [False, True])
def test_static_chain_reaction_balances_the_weight_below(upright):
    """Hanging (or balanced upright) at rest: each joint carries the weight of what lies
    beyond it, straight up, with no moment."""
    m = compile_model(_chain_spec(upright=upright))
    integ = Integrator(m, m.make_state())
    R = _dict_rows(integ, integ.joint_reactions())
    w0, w1 = 2.0 * G, 1.5 * G
    np.testing.assert_allclose(R["pin1"], [0, 0, 0, 0, w1, 0], atol=1e-11)
    np.testing.assert_allclose(R["pin0"], [0, 0, 0, 0, w0 + w1, 0], atol=1e-11)


def test_actuator_torque_is_part_of_the_joint_load():
    """A horizontal one-link pendulum held still by a CoordinateActuator: the joint's load
    is the weight up and the holding moment m g l (the actuator acts inside the joint)."""
    spec = _chain_spec(q0=math.pi / 2, forces=[CoordinateActuatorSpec("tau", "q0", 1.0)])
    spec.bodies, spec.joints = spec.bodies[:1], spec.joints[:1]
    m = compile_model(spec)
    st = m.make_state()
    integ = Integrator(m, st)
    integ.actuator_control[:] = [2.0 * G * 0.25]  # m g l about +z lifts the link
    R = integ.joint_reactions()[0]
    np.testing.assert_allclose(R, [0, 0, 2.0 * G * 0.25, 0, 2.0 * G, 0], atol=1e-11)
    assert integ.step() is StepStatus.OK and abs(st.u[0]) < 1e-12  # it really is static


def test_muscle_tension_spanning_a_joint_hand_calculation():
    """link0 welded to ground, link1 on a pin below it; a vertical muscle line from link0
    to link1, offset d from the pin axis, tension T.  At rest link1 gets the torque d*T
    about z: alpha = d*T / (I_zz + m1 l_c^2), a_com = alpha l_c x.  The pin's load is
    F = (m1 alpha l_c, m1 g - T, 0): the muscle pulls link1 up into the joint and the joint
    pushes back down, a compressive -T; no moment (a pin, nothing else acts about z).  The
    muscle is internal to link0 + link1: the weld carries both weights, m1 a_com, and the
    moment dH/dt = I_zz alpha + (0.75 m) m1 alpha l_c about its origin."""
    d, T = 0.03, 200.0
    mus = MuscleSpec("mus", "DeGrooteFregly2016Muscle", GeometryPathSpec([
        PathPointSpec("o", "link0", (d, -0.35, 0.0)),
        PathPointSpec("i", "link1", (d, -0.15, 0.0))]))
    m = compile_model(_chain_spec(muscles=[mus], weld0=True))
    st = m.make_state()
    integ = Integrator(m, st)
    assert integ.path_length[0] == pytest.approx(0.3, abs=1e-14)
    integ.muscle_tension[:] = [T]
    R = _dict_rows(integ, integ.joint_reactions())
    m0, m1, lc, izz = 2.0, 1.5, 0.25, 0.02
    alpha = d * T / (izz + m1 * lc ** 2)
    np.testing.assert_allclose(R["pin1"], [0, 0, 0, m1 * alpha * lc, m1 * G - T, 0],
                               rtol=0, atol=1e-10)
    np.testing.assert_allclose(
        R["pin0"], [0, 0, izz * alpha + 0.75 * m1 * alpha * lc, m1 * alpha * lc, (m0 + m1) * G, 0],
        rtol=0, atol=1e-10)
    assert integ.step() is StepStatus.OK  # and the step applies that alpha
    assert st.u[0] == pytest.approx(alpha * integ.dt, rel=1e-12)
    # without the tension, the static weights only
    integ2 = Integrator(m, m.make_state())
    R2 = _dict_rows(integ2, integ2.joint_reactions())
    np.testing.assert_allclose(R2["pin1"], [0, 0, 0, 0, m1 * G, 0], atol=1e-11)


def test_contact_force_is_included_slider_carries_nothing_along_its_axis():
    """A body on a vertical slider, pressed into a floor by a contact sphere: along the
    slider axis the joint transmits nothing (so the contact force must be counted); across
    it, nothing moves: the joint load balances nothing else (0)."""
    floor = ContactHalfSpaceSpec("floor", "ground", orientation=(0.0, 0.0, -math.pi / 2))
    ball = ContactSphereSpec("ball", "body", 0.05, (0.02, 0.0, 0.0))
    coords = [CoordinateSpec("ty", "translational", default_value=0.049, range=(-10, 10))]
    spec = ModelSpec("press", (0.0, -G, 0.0),
                     [BodySpec("body", 3.0, (0, 0, 0), (1e-2,) * 3 + (0,) * 3)],
                     [JointSpec("slide", "SliderJoint", "ground", "body",
                                Offset(orientation=(0, 0, math.pi / 2)),
                                Offset(orientation=(0, 0, math.pi / 2)), coords)],
                     contact_geometry=[floor, ball],
                     forces=[ContactForceSpec("ball_floor", ["ball"], ["floor"], 1e6, 1.0)])
    m = compile_model(spec)
    integ = Integrator(m, m.make_state())
    fc = integ.contact_force[0]
    assert fc[1] > 1.0  # touching
    R = integ.joint_reactions()[0]
    assert R[4] == pytest.approx(0.0, abs=1e-10)  # the axis: free
    # moment about the body origin: the off-center contact force's moment is held
    r = integ.contact_point[0] - np.array([0.0, 0.049, 0.0])
    np.testing.assert_allclose(R[:3], -np.cross(r, fc), atol=1e-10)


def test_calling_it_does_not_change_the_steps():
    """Same trajectory, bit for bit, with or without joint_reactions calls between steps."""
    from engine_cases import synthetic_spec

    m = compile_model(synthetic_spec())

    def run(query):
        st = m.make_state()
        st.u = np.linspace(-0.5, 0.5, m.n_coordinates)
        st.satisfy_couplers()
        integ = Integrator(m, st)
        integ.muscle_tension[:] = [50.0, 20.0, 30.0]
        for k in range(20):
            if query and k % 3 == 0:
                integ.joint_reactions()
            assert integ.step() is StepStatus.OK
        return st.q.copy(), st.u.copy()

    a, b = run(False), run(True)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])


def test_nan_input_gives_nan_rows_not_a_crash():
    m = compile_model(_chain_spec())
    integ = Integrator(m, m.make_state())
    integ.generalized_force[:] = [np.nan, 0.0]
    assert np.isnan(integ.joint_reactions()).all()
    integ.generalized_force[:] = 0.0
    assert np.isfinite(integ.joint_reactions()).all()


@pytest.mark.parametrize("name", ["2D_gait", "Rajagopal2016"])
def test_root_joint_carries_nothing_along_its_mobilities_in_a_whole_model(name, shared_dir):
    """Muscles (random tensions), contacts (2D_gait's feet on the floor), FunctionBased
    knees: the root joint has no mobility forces, so along its free directions it carries
    nothing — every applied force must have been counted for that to hold.  (2D_gait's root
    is planar: Mz, Fx, Fy; Rajagopal2016's is free: all six.)"""
    from stsbio.osim import read_osim
    from stsbio.simulation import initial_state_from_storage

    path = shared_dir / "models" / "opensim" / f"{name}.osim"
    if not path.is_file():
        pytest.skip(f"{path} missing")
    m = compile_model(read_osim(path))
    if name == "2D_gait":
        st = initial_state_from_storage(
            m, shared_dir / "data" / "moco_2d_walk" / "referenceCoordinates.sto")
        free = [2, 3, 4]
    else:
        st = m.make_state()
        free = list(range(6))
    integ = Integrator(m, st, penetration_fraction=3.0)
    integ.muscle_tension[:] = np.random.default_rng(0).uniform(0, 300, m.n_muscles)
    if name == "2D_gait":
        assert np.abs(integ.contact_force).sum() > 100.0  # standing on the floor
    R = integ.joint_reactions()
    root = R[integ.joint_names.index(next(iter(m._joint_body)))]
    scale = np.abs(R).max()
    assert np.abs(root[free]).max() < 1e-12 * scale, root
