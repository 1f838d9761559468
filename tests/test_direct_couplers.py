"""The Stepper solves coordinate couplers itself (shim/direct_couplers.cpp, engine option
``direct_couplers``): stepping must give what Simbody's own constraint machinery gives, on
a model with couplers and locks, and the couplers must hold."""
from __future__ import annotations

import numpy as np
import pytest

import stsbio.compile as compile_mod
from stsbio.compile import compile_model
from stsbio.integrator import Integrator, StepStatus
from stsbio.osim import read_osim

H = 1e-3


def _compile(path, direct: bool):
    old = dict(compile_mod._ENGINE_OPTIONS)
    compile_mod._ENGINE_OPTIONS["direct_couplers"] = direct
    try:
        return compile_model(read_osim(str(path)))
    finally:
        compile_mod._ENGINE_OPTIONS.clear()
        compile_mod._ENGINE_OPTIONS.update(old)


@pytest.fixture(scope="module")
def rajagopal(opensim_models_dir):
    path = opensim_models_dir / "Rajagopal2016.osim"
    return _compile(path, True), _compile(path, False)


def _random_state(model, rng):
    st = model.make_state()
    lo, hi = model.coordinate_ranges[:, 0], model.coordinate_ranges[:, 1]
    mid, half = 0.5 * (lo + hi), np.minimum(0.25 * (hi - lo), 0.5)
    st.q = np.where(model.locked, st.q, mid + rng.uniform(-1, 1, lo.size) * half)
    st.u = np.where(model.locked, 0.0, rng.uniform(-2, 2, lo.size))
    st.satisfy_couplers()
    return st


def _twin(model, state):
    """The same (t, q, u) as a state of ``model``."""
    out = model.make_state()
    out.q, out.u, out.time = state.q.copy(), state.u.copy(), state.time
    return out


def _twin_integrators(rajagopal, seed, max_tension):
    """The same random state and muscle tensions on both builds: (states, integrators),
    direct first."""
    direct, simbody = rajagopal
    rng = np.random.default_rng(seed)
    st_a = _random_state(direct, rng)
    states = (st_a, _twin(simbody, st_a))
    tension = rng.uniform(0, max_tension, direct.n_muscles)
    integs = []
    for m, st in zip(rajagopal, states):
        integ = Integrator(m, st, dt=H)
        integ.muscle_tension[:] = tension
        integs.append(integ)
    return states, integs


def _dependent(model):
    return sorted(model.coordinate_index[c.dependent_coordinate] for c in model.spec.constraints
                  if hasattr(c, "dependent_coordinate"))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_step_matches_simbody_constraints(rajagopal, seed):
    """Rajagopal2016 (two patella couplers, four locked mobilizers), random (q, u), random
    generalized forces and muscle tensions: one step, direct vs Simbody's constraints,
    agrees to 1e-9 in q and u."""
    direct, simbody = rajagopal
    assert _dependent(direct), "Rajagopal2016 should have coupled coordinates"
    rng = np.random.default_rng(seed)
    st_a = _random_state(direct, rng)
    st_b = _twin(simbody, st_a)
    tau = rng.uniform(-50, 50, direct.n_coordinates)
    tension = rng.uniform(0, 500, direct.n_muscles)
    out = []
    for m, st in ((direct, st_a), (simbody, st_b)):
        integ = Integrator(m, st, dt=H)
        integ.generalized_force[:] = tau
        integ.muscle_tension[:] = tension
        assert integ.step() is StepStatus.OK
        out.append((st.q.copy(), st.u.copy()))
    (qa, ua), (qb, ub) = out
    assert np.allclose(qa, qb, rtol=1e-9, atol=1e-12)
    assert np.allclose(ua, ub, rtol=1e-9, atol=1e-9)
    assert np.all(ua[direct.locked] == 0)


def test_trajectory_matches_and_couplers_hold(rajagopal):
    """0.2 s of free fall with constant tensions: direct and Simbody's constraints stay
    within 1e-6 rad (m) of each other, and the patellae follow their knees exactly."""
    direct = rajagopal[0]
    (st_a, st_b), integs = _twin_integrators(rajagopal, 7, 200.0)
    for _ in range(200):
        for integ in integs:
            assert integ.step() is StepStatus.OK
    assert np.max(np.abs(st_a.q - st_b.q)) < 1e-6
    check = st_a.copy()
    check.satisfy_couplers()
    dep = _dependent(direct)
    assert np.allclose(st_a.q[dep], check.q[dep], atol=1e-12)
    assert np.allclose(st_a.u[dep], check.u[dep], atol=1e-12)


def test_joint_reactions_match_simbody_constraints(rajagopal):
    """The knee's reaction load (what the knee-load measure reads) is the same whether the
    couplers' multipliers come from the Stepper or from Simbody."""
    _, integs = _twin_integrators(rajagopal, 3, 500.0)
    loads = [integ.joint_reactions() for integ in integs]
    assert np.allclose(loads[0], loads[1], rtol=1e-8, atol=1e-6)
