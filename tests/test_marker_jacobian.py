"""marker_jacobian (Simbody's station Jacobian, shim/kinematics.cpp) against central
differences of marker_positions: gait10 (CustomJoints, u = q̇) and the joint-zoo model
(Free, Ball, Gimbal, Slider, Universal, Planar, Pin, CustomJoint, a coupler)."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import SHARED_DIR
from engine_cases import synthetic_spec
from stsbio.compile import compile_model
from stsbio.kinematics import marker_jacobian, marker_positions
from stsbio.osim import read_osim

GAIT10 = SHARED_DIR / "data" / "opensim_gait10" / "subject01.osim"
H = 1e-6


def _fd(model, state, along_couplers=False):
    n = model.n_coordinates
    q0 = state.q.copy()
    J = np.empty((3 * model.n_markers, n))
    u = np.zeros(n)
    for c in range(n):
        cols = []
        for s in (1.0, -1.0):
            state.q[:] = q0
            state.q[c] += s * H
            if along_couplers:
                model._sys.satisfy_couplers(state.q, u)
            cols.append(marker_positions(model, state).ravel())
        J[:, c] = (cols[0] - cols[1]) / (2 * H)
    state.q[:] = q0
    return J


def _random_states(model, k, seed, spread=0.5):
    rng = np.random.default_rng(seed)
    rot = np.array([t == "rotational" for t in model.motion_types])
    for _ in range(k):
        st = model.make_state()
        st.q[:] = model.default_q + np.where(rot, spread, 0.05) * rng.standard_normal(
            model.n_coordinates)
        yield st


@pytest.fixture(scope="module")
def gait10():
    if not GAIT10.exists():
        pytest.skip(f"shared model missing: {GAIT10}")
    return compile_model(read_osim(str(GAIT10)))


@pytest.fixture(scope="module")
def zoo():
    from stsbio.spec import MarkerSpec
    spec = synthetic_spec()
    # a marker on the coupled patella, so that the coupler moves a marker
    spec.markers.append(MarkerSpec("m_patella", "patella", (0.01, 0.02, 0.005)))
    return compile_model(spec)


def test_gait10_matches_finite_differences(gait10):
    m = gait10
    for st in _random_states(m, 5, 1):
        J = marker_jacobian(m, st)
        assert J.shape == (3 * m.n_markers, m.n_coordinates)
        fd = _fd(m, st)
        assert np.abs(J - fd).max() < 1e-7 * max(1.0, np.abs(fd).max())
        # a column that must move: the pelvis translations carry every marker
        assert np.abs(J).max() > 0.5


def test_ball_free_and_every_joint_match_finite_differences(zoo):
    m = zoo
    assert {"BallJoint", "FreeJoint"} <= {j.type for j in m.spec.joints}
    for st in _random_states(m, 6, 2, spread=0.7):
        J = marker_jacobian(m, st)
        fd = _fd(m, st)
        assert np.abs(J - fd).max() < 1e-7 * max(1.0, np.abs(fd).max()), (
            np.unravel_index(np.abs(J - fd).argmax(), J.shape))
        # the ground marker never moves
        g = m.marker_names.index("m_ground")
        assert not J[3 * g:3 * g + 3].any()


def test_along_couplers_matches_coupled_differences(zoo):
    m = zoo
    dep = m.coordinate_names.index("pat")
    for st in _random_states(m, 4, 3, spread=0.3):
        m._sys.satisfy_couplers(st.q, st.u)
        J = marker_jacobian(m, st, along_couplers=True)
        fd = _fd(m, st, along_couplers=True)
        free = [c for c in range(m.n_coordinates) if c != dep]
        assert np.abs(J[:, free] - fd[:, free]).max() < 1e-7 * max(1.0, np.abs(fd).max())
        assert not J[:, dep].any()
        # the knee carries the patella marker through the coupler: differs from the partials
        knee = m.coordinate_names.index("knee_z")
        p = 3 * m.marker_names.index("m_patella")
        assert np.abs(J[p:p + 3, knee] - marker_jacobian(m, st)[p:p + 3, knee]).max() > 1e-4


def test_bad_state_raises(zoo, gait10):
    with pytest.raises((TypeError, ValueError)):
        marker_jacobian(zoo, gait10.make_state())
