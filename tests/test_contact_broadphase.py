"""The contact broad phase (shim/contact_broadphase.cpp) changes no force.

MCFB1 seated in the AP (armrest push-off) pose on the normal chair with armrests: 43
contact pairs (feet on the floor, butt and thighs on the seat, arm capsules against the
torso, thighs, shanks and armrests), most of them apart at any time.  The same scenario is
compiled with the broad phase on (the default) and off (``_ENGINE_OPTIONS``), and both
integrators are driven identically: every contact force and every state must be equal bit
for bit; the reported point of a touching pair too.  The broad phase must also have skipped
something (the reported point of a skipped pair is the midpoint between the bounding
spheres, not the narrow phase's closest-point midpoint).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from stsbio import compile as compile_mod
from stsbio.integrator import Integrator
from stsbio.scenario import load_scenario
from stsbio.scenario.setup import build

SCENARIO = Path(__file__).resolve().parents[1] / "studies" / "sts3d" / "AP_normal.toml"


def _setup(broadphase: bool):
    old = dict(compile_mod._ENGINE_OPTIONS)
    compile_mod._ENGINE_OPTIONS["contact_broadphase"] = broadphase
    try:
        return build(load_scenario(SCENARIO))
    finally:
        compile_mod._ENGINE_OPTIONS.clear()
        compile_mod._ENGINE_OPTIONS.update(old)


@pytest.fixture(scope="module")
def pair():
    on, off = _setup(True), _setup(False)
    assert on.model.contact_names == off.model.contact_names
    assert len(on.model.contact_names) > 20
    return on, off


def _integrators(on, off, dt=5e-4):
    a = Integrator(on.model, on.initial_state(), dt)
    b = Integrator(off.model, off.initial_state(), dt)
    rng = np.random.default_rng(3)
    tension = 20.0 * rng.random(on.model.n_muscles)
    a.muscle_tension[:] = tension
    b.muscle_tension[:] = tension
    return a, b


def _same_forces(a, b, where):
    fa, fb = a.contact_force, b.contact_force
    assert np.array_equal(fa, fb), (where, np.flatnonzero((fa != fb).any(axis=1)))
    touching = (fb != 0).any(axis=1)
    assert np.array_equal(a.contact_point[touching], b.contact_point[touching]), where
    return touching


def test_forces_and_states_identical_over_a_settling_run(pair):
    on, off = pair
    a, b = _integrators(on, off)
    _same_forces(a, b, "t0")
    touched = np.zeros(len(on.model.contact_names), dtype=bool)
    skipped = False
    for k in range(600):
        sa, sb = a.step(), b.step()
        assert sa == sb, (k, a.status_message, b.status_message)
        assert np.array_equal(a.state.q, b.state.q) and np.array_equal(a.state.u, b.state.u), k
        touching = _same_forces(a, b, f"step {k}")
        touched |= touching
        skipped |= bool((a.contact_point[~touching] != b.contact_point[~touching]).any())
        if sa.name != "OK":
            break
    # the run exercises both touching pairs (feet, seat) and broad-phase skips
    assert touched.sum() >= 4, [n for n, t in zip(on.model.contact_names, touched) if t]
    assert skipped


def test_forces_identical_over_perturbed_poses(pair):
    """Poses scattered around the seated one (arms swung into the thighs, torso, armrests,
    deeper into the seat): every pair's force equal, whether skipped or not."""
    on, off = pair
    a, b = _integrators(on, off)
    rng = np.random.default_rng(11)
    q0, n = a.state.q.copy(), on.model.n_coordinates
    rot = np.array([t == "rotational" for t in on.model.motion_types])
    touched = np.zeros(len(on.model.contact_names), dtype=bool)
    for i in range(300):
        dq = np.where(rot, 0.4, 0.05) * rng.standard_normal(n)
        u = rng.standard_normal(n)
        for it in (a, b):
            it.state.q[:] = q0 + dq
            it.state.u[:] = u
            it.refresh()
        touched |= _same_forces(a, b, f"pose {i}")
    assert touched.sum() >= 8
