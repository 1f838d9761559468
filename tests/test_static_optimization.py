"""Static optimization (min Σa², DeGrooteFregly2016 rigid tendon): QP identities and a
gait10 run whose moments must be reproduced."""
from __future__ import annotations

import numpy as np
import pytest

from stsbio.compile import compile_model
from stsbio.io import read_storage
from stsbio.osim import read_osim
from stsbio.inverse import run_inverse_dynamics
from stsbio.inverse.static_optimization import solve_frame, static_optimization


def test_one_dof_two_muscles_closed_form():
    """τ = k1 a1 + k2 a2 (+ a weak reserve): min a1² + a2² gives a_i = k_i τ / Σk²."""
    k = np.array([[40.0, 10.0]])
    tau = np.array([12.0])
    a, e, ok = solve_frame(k, np.zeros(1), tau, np.array([1e-3]))
    assert ok
    want = k[0] * tau[0] / (k[0] @ k[0])
    assert np.allclose(a, want, atol=1e-6)
    assert abs(k[0] @ a + 1e-3 * e[0] - tau[0]) < 1e-9


def test_interior_solution_is_the_minimum_norm_solution():
    rng = np.random.default_rng(1)
    A = rng.uniform(5, 30, (3, 8))           # agonists on three coordinates
    b = rng.uniform(-2, 2, 3)                # passive moments
    tau = A @ rng.uniform(0.2, 0.4, 8) + b
    s = np.full(3, 1.0)
    a, e, ok = solve_frame(A, b, tau, s)
    M = np.hstack([A, np.diag(s)])
    x = M.T @ np.linalg.solve(M @ M.T, tau - b)
    assert ok and (x[:8] > 0).all() and (x[:8] < 1).all()
    assert np.allclose(np.concatenate([a, e]), x, atol=1e-6)


def test_activations_saturate_and_reserves_take_the_rest():
    A = np.array([[50.0, 50.0]])
    a, e, ok = solve_frame(A, np.zeros(1), np.array([400.0]), np.array([1.0]))
    assert ok and np.allclose(a, 1.0, atol=1e-6)
    assert e[0] == pytest.approx(300.0, abs=1e-4)


def test_gait10_moments_reproduced_with_bounded_activations(shared_dir):
    d = shared_dir / "data" / "opensim_gait10"
    model = compile_model(read_osim(d / "subject01.osim"))
    coords = read_storage(d / "example_gait10_subject01_walk_ik.mot")
    tau = run_inverse_dynamics(model, coords, lowpass_cutoff=6.0, time_range=(0.5, 0.8))
    so = static_optimization(model, coords, tau, lowpass_cutoff=6.0)
    assert so.success.all() and len(so.time) == 19
    assert set(so.coordinate_names) == {"hip_flexion_r", "knee_angle_r", "ankle_angle_r",
                                        "hip_flexion_l", "knee_angle_l", "ankle_angle_l"}
    assert np.abs(so.muscle_moment + so.reserve - so.target).max() < 1e-6
    assert np.abs(so.reserve).max() < 0.1           # muscles carry the moments
    assert so.activation.min() >= -1e-9 and so.activation.max() <= 1 + 1e-9
    assert so.activation.max() > 0.05               # and something is active
    table = so.activations_table()
    assert table.shape == (19, 18) and so.forces_table().shape == (19, 18)
