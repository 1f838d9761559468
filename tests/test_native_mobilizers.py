"""CustomJoints built as native mobilizers, and locked mobilizers, move exactly as
OpenSim's construction (FunctionBased mobilizers, ConstantSpeed lock constraints).

``stsbio.compile._ENGINE_OPTIONS`` switches the engine choices off; both builds of one spec
must agree to round-off in every query and in simulation (see shim/joint_mapping.cpp).
"""
from __future__ import annotations

import contextlib
import math

import numpy as np
import pytest

import stsbio.compile as compile_mod
from stsbio.compile import compile_model
from stsbio.dynamics import forward_dynamics, inverse_dynamics, joint_reaction_forces, mass_matrix
from stsbio.integrator import Integrator, StepStatus
from stsbio.kinematics import body_transforms
from stsbio.paths import moment_arms, path_lengths
from stsbio.spec import (BodySpec, Constant, CoordinateSpec, GeometryPathSpec, JointSpec,
                         LinearFunction, ModelSpec, MultiplierFunction, MuscleSpec, Offset,
                         PathPointSpec, PolynomialFunction, TransformAxisSpec)


@contextlib.contextmanager
def _engine(native: bool):
    old = dict(compile_mod._ENGINE_OPTIONS)
    compile_mod._ENGINE_OPTIONS.update(native_custom_joints=native, mobilizer_locks=native)
    try:
        yield
    finally:
        compile_mod._ENGINE_OPTIONS.update(old)


def _both(spec):
    with _engine(False):
        ref = compile_model(spec)
    with _engine(True):
        fast = compile_model(spec)
    return ref, fast


def _ax(name, coords, axis, f=None):
    return TransformAxisSpec(name, list(coords), axis, f)


def _lin(s=1.0, c=0.0):
    return LinearFunction(s, c)


def _spec():
    """One CustomJoint of every kind the mapping handles, and one it must not."""
    I = (0.02, 0.015, 0.01, 0.001, -0.002, 0.0005)
    bodies = [BodySpec(n, 1.0 + 0.2 * i, (0.01, -0.1, 0.02), I)
              for i, n in enumerate(["base", "pin", "slide", "plane", "gim", "bush", "skew", "lock",
                                         "pre"])]
    c = lambda n, d=0.1, kind="rotational": CoordinateSpec(n, kind, default_value=d, range=(-3, 3))
    tr = "translational"
    o = Offset
    joints = [
        # Bushing: rotations z, -x, -y (right-handed after the signs), translations -x, -y, z
        JointSpec("j_base", "CustomJoint", "ground", "base", o((0.1, 1.0, 0.0), (0.1, 0.2, 0.3)),
                  o((0.0, 0.05, 0.0), (0.0, 0.1, 0.0)),
                  [c("b_rz", 0.2), c("b_rx", -0.1), c("b_ry", 0.3), c("b_tx", 0.05, tr),
                   c("b_ty", 0.9, tr), c("b_tz", -0.1, tr)],
                  [_ax("rotation1", ["b_rz"], (0, 0, 1), _lin()),
                   _ax("rotation2", ["b_rx"], (1, 0, 0), _lin(-1.0)),
                   _ax("rotation3", ["b_ry"], (0, 1, 0), MultiplierFunction(_lin(-0.5), 2.0)),
                   _ax("translation1", ["b_tx"], (1, 0, 0), _lin(-1.0, 0.02)),
                   _ax("translation2", ["b_ty"], (0, 1, 0), _lin(-1.0)),
                   _ax("translation3", ["b_tz"], (0, 0, 1), PolynomialFunction([0.0, 1.0, -0.01]))]),
        # Pin: a constant rotation after the moving one, intercept, translation
        JointSpec("j_pin", "CustomJoint", "base", "pin", o((0.0, -0.2, 0.05), (0.0, 0.3, 0.0)), o(),
                  [c("p_q", 0.4)],
                  [_ax("rotation1", [], (0, 0, 1), Constant(0.0)),
                   _ax("rotation2", ["p_q"], (0.6, 0.8, 0), _lin(-1.0, 0.1)),
                   _ax("rotation3", [], (0, 0.6, 0.8), Constant(-0.3)),
                   _ax("translation1", [], (1, 0, 0), Constant(0.01)),
                   _ax("translation2", [], (0, 1, 0), Constant(-0.02)),
                   _ax("translation3", [], (0, 0, 1), Constant(0.0))]),
        # Slider along a skew axis, with constant rotations
        JointSpec("j_slide", "CustomJoint", "pin", "slide", o((0.02, -0.3, 0.0)), o((0.0, 0.01, 0.0)),
                  [c("s_t", 0.03, tr)],
                  [_ax("rotation1", [], (1, 0, 0), Constant(0.1)),
                   _ax("rotation2", [], (0, 1, 0), Constant(0.0)),
                   _ax("rotation3", [], (0, 0, 1), Constant(-0.2)),
                   _ax("translation1", ["s_t"], (0, 2.0, 0), _lin(-1.0, 0.01)),
                   _ax("translation2", [], (0, 0, 1), Constant(0.005)),
                   _ax("translation3", [], (1, 0, 0), Constant(0.0))]),
        # Planar: rotation about x, translations along z and y (swapped to be right-handed)
        JointSpec("j_plane", "CustomJoint", "slide", "plane", o((0.0, -0.1, 0.0)), o(),
                  [c("pl_r", 0.2), c("pl_a", 0.01, tr), c("pl_b", -0.02, tr)],
                  [_ax("rotation1", ["pl_r"], (1, 0, 0), _lin()),
                   _ax("rotation2", [], (0, 1, 0), Constant(0.0)),
                   _ax("rotation3", [], (0, 0, 1), Constant(0.15)),
                   _ax("translation1", ["pl_a"], (0, 0, 1), _lin()),
                   _ax("translation2", ["pl_b"], (0, 1, 0), _lin(1.0, 0.03)),
                   _ax("translation3", [], (1, 0, 0), Constant(0.0))]),
        # Gimbal with a coordinate order differing from the axis order
        JointSpec("j_gim", "CustomJoint", "base", "gim", o((0.0, 0.2, 0.1), (0.2, 0.0, 0.0)), o(),
                  [c("g_c", 0.3), c("g_a", -0.2), c("g_b", 0.5)],
                  [_ax("rotation1", ["g_a"], (0, 1, 0), _lin()),
                   _ax("rotation2", ["g_b"], (0, 0, 1), _lin()),
                   _ax("rotation3", ["g_c"], (-1, 0, 0), _lin(-1.0)),
                   _ax("translation1", [], (1, 0, 0), Constant(0.01)),
                   _ax("translation2", [], (0, 1, 0), Constant(0.0)),
                   _ax("translation3", [], (0, 0, 1), Constant(0.02))]),
        # Gimbal-like but left-handed axes: must stay FunctionBased
        JointSpec("j_bush", "CustomJoint", "gim", "bush", o((0.0, -0.2, 0.0)), o(),
                  [c("h_1"), c("h_2"), c("h_3")],
                  [_ax("rotation1", ["h_1"], (1, 0, 0), _lin()),
                   _ax("rotation2", ["h_2"], (0, 0, 1), _lin()),
                   _ax("rotation3", ["h_3"], (0, 1, 0), _lin()),
                   _ax("translation1", [], (1, 0, 0), Constant(0.0)),
                   _ax("translation2", [], (0, 1, 0), Constant(0.0)),
                   _ax("translation3", [], (0, 0, 1), Constant(0.0))]),
        # slope 0.5: must stay FunctionBased
        JointSpec("j_skew", "CustomJoint", "bush", "skew", o((0.0, -0.1, 0.0)), o(),
                  [c("k_1")],
                  [_ax("rotation1", ["k_1"], (0, 0, 1), _lin(0.5)),
                   _ax("rotation2", [], (1, 0, 0)), _ax("rotation3", [], (0, 1, 0)),
                   _ax("translation1", [], (1, 0, 0)), _ax("translation2", [], (0, 1, 0)),
                   _ax("translation3", [], (0, 0, 1))]),
        # a constant rotation before the moving one: Simbody's FunctionBased H ignores it
        # (OpenSim simulates with that), so it must stay FunctionBased
        JointSpec("j_pre", "CustomJoint", "skew", "pre", o((0.0, -0.1, 0.0)), o(),
                  [c("r_1")],
                  [_ax("rotation1", [], (0, 0, 1), Constant(0.2)),
                   _ax("rotation2", ["r_1"], (1, 0, 0), _lin()), _ax("rotation3", [], (0, 1, 0)),
                   _ax("translation1", [], (1, 0, 0)), _ax("translation2", [], (0, 1, 0)),
                   _ax("translation3", [], (0, 0, 1))]),
        # a Universal whose two coordinates are both locked (mobilizer lock)
        JointSpec("j_lock", "UniversalJoint", "gim", "lock", o((0.05, 0.0, 0.0)), o(),
                  [CoordinateSpec("l_1", default_value=0.3, locked=True),
                   CoordinateSpec("l_2", default_value=-0.2, locked=True)]),
    ]
    # a partially locked joint keeps its ConstantSpeed constraint
    joints[4].coordinates[0].locked = True
    mus = MuscleSpec("m", "DeGrooteFregly2016Muscle", GeometryPathSpec([
        PathPointSpec("o", "base", (0.02, 0.0, 0.03)), PathPointSpec("v", "slide", (0.0, 0.02, 0.0)),
        PathPointSpec("i", "plane", (0.01, -0.03, 0.0))]))
    mus2 = MuscleSpec("m2", "DeGrooteFregly2016Muscle", GeometryPathSpec([
        PathPointSpec("o", "pin", (0.02, 0.0, 0.03)), PathPointSpec("i", "skew", (0.01, -0.03, 0.0))]))
    return ModelSpec("native_zoo", (0.0, -9.80665, 0.0), bodies, joints, forces=[mus, mus2])


def _agree(ref, fast, rng, n_states=3):
    assert ref.coordinate_names == fast.coordinate_names
    for _ in range(n_states):
        s_ref = ref.make_state()
        s_ref.q = s_ref.q + rng.uniform(-0.3, 0.3, ref.n_coordinates)
        s_ref.u = rng.uniform(-1, 1, ref.n_coordinates)
        s_ref.satisfy_couplers()
        s_fast = fast.make_state()
        s_fast.q, s_fast.u = s_ref.q, s_ref.u
        M = mass_matrix(ref, s_ref)
        np.testing.assert_allclose(mass_matrix(fast, s_fast), M, rtol=0, atol=1e-12 * np.abs(M).max())
        a = forward_dynamics(ref, s_ref)
        np.testing.assert_allclose(forward_dynamics(fast, s_fast), a, rtol=0,
                                   atol=1e-10 * max(np.abs(a).max(), 1.0))
        tau = inverse_dynamics(ref, s_ref, a * 0.5)
        np.testing.assert_allclose(inverse_dynamics(fast, s_fast, a * 0.5), tau, rtol=0,
                                   atol=1e-10 * max(np.abs(tau).max(), 1.0))
        np.testing.assert_allclose(body_transforms(fast, s_fast), body_transforms(ref, s_ref),
                                   rtol=0, atol=1e-13)
        r_ref, r_fast = joint_reaction_forces(ref, s_ref, a), joint_reaction_forces(fast, s_fast, a)
        scale = max(np.abs(v).max() for v in r_ref.values())
        for j in r_ref:
            np.testing.assert_allclose(r_fast[j], r_ref[j], rtol=0, atol=1e-10 * scale, err_msg=j)
        if ref.n_muscles:
            np.testing.assert_allclose(path_lengths(fast, s_fast), path_lengths(ref, s_ref),
                                       rtol=0, atol=1e-13)
            np.testing.assert_allclose(moment_arms(fast, s_fast), moment_arms(ref, s_ref),
                                       rtol=0, atol=1e-12)


def _simulate_both(ref, fast, q, u, steps, tension=20.0, **opts):
    out = []
    for m in (ref, fast):
        st = m.make_state()
        st.q, st.u = q, u
        integ = Integrator(m, st, **opts)
        integ.muscle_tension[:] = tension
        R = integ.joint_reactions()
        assert integ.step_n(steps) is StepStatus.OK
        out.append((st.q.copy(), st.u.copy(), R, integ.joint_reactions()))
    return out


def test_each_convertible_custom_joint_becomes_its_native_mobilizer():
    ref, fast = _both(_spec())

    def kinds(m):
        return {j: m._sys.mobilizer_types[b] for j, b in m._joint_body.items()}
    assert set(kinds(ref).values()) == {"FunctionBased", "Universal"}
    assert kinds(fast) == {"j_base": "Bushing", "j_pin": "Pin", "j_slide": "Slider",
                           "j_plane": "Planar", "j_gim": "Gimbal", "j_bush": "FunctionBased",
                           "j_skew": "FunctionBased", "j_pre": "FunctionBased",
                           "j_lock": "Universal"}
    _agree(ref, fast, np.random.default_rng(7))


def test_native_and_locked_build_simulates_like_opensims_construction():
    ref, fast = _both(_spec())
    st = ref.make_state()
    q = st.q + np.random.default_rng(2).uniform(-0.2, 0.2, ref.n_coordinates)
    u = np.random.default_rng(3).uniform(-0.5, 0.5, ref.n_coordinates)
    (q0, u0, R0, R0e), (q1, u1, R1, R1e) = _simulate_both(ref, fast, q, u, 200)
    np.testing.assert_allclose(q1, q0, rtol=0, atol=1e-10)
    np.testing.assert_allclose(u1, u0, rtol=0, atol=1e-9)
    np.testing.assert_allclose(R1, R0, rtol=0, atol=1e-9 * np.abs(R0).max())
    np.testing.assert_allclose(R1e, R0e, rtol=0, atol=1e-8 * np.abs(R0e).max())
    i1, i2 = ref.coordinate_names.index("l_1"), ref.coordinate_names.index("l_2")
    ig = ref.coordinate_names.index("g_c")  # the partially locked Gimbal's locked coordinate
    for i in (i1, i2, ig):
        assert q1[i] == q[i] and u1[i] == 0.0  # locks hold exactly


@pytest.mark.parametrize("name", ["Rajagopal2016", "MCFB1"])
def test_shipped_models_agree(name, shared_dir):
    from stsbio.models import resolve_model_path
    from stsbio.osim import read_osim

    if name == "MCFB1":
        path = resolve_model_path(name)
    else:
        path = shared_dir / "models" / "opensim" / f"{name}.osim"
        if not path.is_file():
            pytest.skip(f"{path} missing")
    ref, fast = _both(read_osim(str(path)))
    assert fast._sys.mobilizer_types.count("FunctionBased") < ref._sys.mobilizer_types.count(
        "FunctionBased")
    _agree(ref, fast, np.random.default_rng(11), n_states=2)
    st = ref.make_state()
    (q0, u0, R0, _), (q1, u1, R1, _) = _simulate_both(ref, fast, st.q, st.u, 100,
                                                       penetration_fraction=3.0)
    np.testing.assert_allclose(q1, q0, rtol=0, atol=1e-10)
    np.testing.assert_allclose(u1, u0, rtol=0, atol=1e-8)
    np.testing.assert_allclose(R1, R0, rtol=0, atol=1e-9 * np.abs(R0).max())
