"""Static optimization: per frame, the muscle activations that minimise Σ a² while
their forces (DeGrooteFregly2016 force–length–velocity, rigid tendon) and reserve
actuators reproduce the inverse-dynamics moments (OpenSim's StaticOptimization with
``activation_exponent`` 2 and ``use_muscle_physiology`` on).

With a rigid tendon a muscle's force is affine in its activation,
``F = F₀(l, v) + a·(F₁(l, v) − F₀(l, v))``, so a frame is a small QP:

    min Σ a_i² + Σ e_j²   s.t.   Rᵀ (F₀ + diag(F₁ − F₀) a) + s_j e_j = τ_j,   0 ≤ a ≤ 1

for the coordinates that muscles span (``R``: OpenSim's moment arms −∂L/∂q; reserve j
with optimal force ``s_j``, unbounded excitation e_j).  It is solved with SLSQP from the
previous frame's solution.  Coordinates no muscle crosses (the pelvis, say) are left to
their residual actuators and not constrained.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import minimize

from ..model import Model
from ..muscles import MuscleParameters, rigid_tendon_force
from ..paths import lengthening_speeds, moment_arms, path_lengths
from .inverse_dynamics_tool import coordinate_columns
from .splines import CoordinateSplines

__all__ = ["StaticOptimizationResult", "static_optimization", "solve_frame"]


@dataclass
class StaticOptimizationResult:
    time: np.ndarray
    muscle_names: tuple[str, ...]
    coordinate_names: tuple[str, ...]   # the constrained (muscle-spanned) coordinates
    activation: np.ndarray              # (n_frames, n_muscles)
    force: np.ndarray                   # (n_frames, n_muscles) tendon force, N
    reserve: np.ndarray                 # (n_frames, n_coordinates) reserve moments, N·m
    muscle_moment: np.ndarray           # (n_frames, n_coordinates) Σ r F, N·m
    target: np.ndarray                  # (n_frames, n_coordinates) ID moments, N·m
    success: np.ndarray                 # (n_frames,) bool

    def activations_table(self) -> pd.DataFrame:
        return pd.DataFrame(self.activation, columns=list(self.muscle_names),
                            index=pd.Index(self.time, name="time"))

    def forces_table(self) -> pd.DataFrame:
        return pd.DataFrame(self.force, columns=list(self.muscle_names),
                            index=pd.Index(self.time, name="time"))


def solve_frame(A: np.ndarray, b: np.ndarray, tau: np.ndarray, reserve_strength: np.ndarray,
                x0: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, bool]:
    """One frame: activations a (m,) and reserve excitations e (k,) minimising
    Σa² + Σe² with A a + b + diag(s) e = tau, 0 <= a <= 1."""
    m, k = A.shape[1], A.shape[0]
    S = np.diag(reserve_strength)
    M = np.hstack([A, S])
    rhs = tau - b

    def cost(x):
        return x @ x, 2 * x

    cons = {"type": "eq", "fun": lambda x: M @ x - rhs, "jac": lambda x: M}
    bounds = [(0.0, 1.0)] * m + [(None, None)] * k
    if x0 is None:
        a0 = np.full(m, 0.1)
        x0 = np.concatenate([a0, (rhs - A @ a0) / reserve_strength])
    res = minimize(cost, x0, jac=True, method="SLSQP", bounds=bounds, constraints=[cons],
                   options={"maxiter": 200, "ftol": 1e-12 * max(1.0, float(x0 @ x0))})
    x = res.x
    feasible = np.abs(M @ x - rhs).max() <= 1e-8 * (1.0 + np.abs(rhs).max())
    return x[:m], x[m:], bool(res.success or feasible)


def static_optimization(model: Model, coordinates: pd.DataFrame, moments: pd.DataFrame,
                        *, lowpass_cutoff: float | None = None,
                        reserve_strength: float = 1.0) -> StaticOptimizationResult:
    """Activations and forces of ``model``'s muscles over ``moments``' rows (a table from
    :func:`stsbio.inverse.run_inverse_dynamics`), with the kinematics of
    ``coordinates`` (splined and filtered as for inverse dynamics)."""
    params = MuscleParameters.from_muscles(model.spec.muscles())
    time, q = coordinate_columns(model, coordinates)
    splines = CoordinateSplines(time, q, lowpass_cutoff)
    rows = moments.index.to_numpy(dtype=float)
    Q, U = splines(rows, 0), splines(rows, 1)
    state = model.make_state()
    labels = []
    for j in range(model.n_coordinates):
        name = model.coordinate_names[j]
        labels.append(f"{name}_moment" if model.motion_types[j] == "rotational"
                      else f"{name}_force")
    R_all = []
    for k in range(len(rows)):
        state.q, state.u = Q[k], U[k]
        R_all.append(moment_arms(model, state))
    R_all = np.array(R_all)
    # the coordinates any muscle crosses in any frame
    spanned = np.flatnonzero(np.any(np.abs(R_all) > 1e-9, axis=(0, 1)))
    tau = moments[[labels[j] for j in spanned]].to_numpy(dtype=float)
    n, m, c = len(rows), model.n_muscles, len(spanned)
    act, force = np.zeros((n, m)), np.zeros((n, m))
    reserve, musc = np.zeros((n, c)), np.zeros((n, c))
    ok = np.zeros(n, dtype=bool)
    s = np.full(c, float(reserve_strength))
    x0 = None
    for k in range(n):
        state.q, state.u = Q[k], U[k]
        L, V = path_lengths(model, state), lengthening_speeds(model, state)
        F0 = rigid_tendon_force(params, 0.0, L, V)
        F1 = rigid_tendon_force(params, 1.0, L, V)
        R = R_all[k][:, spanned]                      # (muscles, coords)
        A = R.T * (F1 - F0)[None, :]
        b = R.T @ F0
        a, e, ok[k] = solve_frame(A, b, tau[k], s, x0)
        x0 = np.concatenate([a, e])
        act[k], reserve[k] = a, s * e
        force[k] = F0 + a * (F1 - F0)
        musc[k] = R.T @ force[k]
    return StaticOptimizationResult(rows, tuple(model.muscle_names),
                                    tuple(model.coordinate_names[j] for j in spanned),
                                    act, force, reserve, musc, tau, ok)
