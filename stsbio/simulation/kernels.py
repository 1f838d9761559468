"""The per-step muscle maths of the simulation loop, fused into one call.

:func:`muscle_step` does, for every muscle, in one call per step: activation
(OpenSim's DeGrooteFregly2016 first-order form, explicit Euler; ``ignore_activation_
dynamics`` muscles take their excitation), the DeGrooteFregly2016 MTU force (rigid tendon:
explicit; compliant: from the normalized tendon force state F̃_T, the tension is
F_max F̃_T, and F̃_T advances by linearly implicit Euler on its explicit-form rate g:
F̃_T += dt g / max(1, 1 - dt g'), g' by a forward difference of g in F̃_T; this is explicit
Euler where g does not damp, and stays stable where the tendon is stiff (short tendons,
low activation: explicit Euler at 1 ms diverges in Rajagopal2016)), the tension written to the integrator's buffer, and the
recording of the row.  The equations are those of :mod:`stsbio.muscles` (which match
OpenSim 4.6), rewritten per muscle so one compiled call does them all.

Two implementations with the same signature and results (to rounding: the compiled
``exp``/``asinh`` and numpy's differ in the last bit):

* numba (``@njit(cache=True)``), used when numba imports and ``STSBIO_NUMBA`` is not
  ``0``: about 1 µs per step for 18-80 muscles;
* numpy, the fallback: about 25 numpy calls per step (tens of µs).

Muscle parameters are packed once into a ``(N_PARAM_ROWS, n_muscles)`` array
(:func:`pack_parameters`); muscle states live in a ``(2, n_muscles)`` array: row 0
activation, row 1 normalized tendon force (compliant muscles; rigid ones hold their
tension / F_max, for information).
"""
from __future__ import annotations

import math
import time

import numpy as np

from ..muscles.parameters import TENDON_C1, TENDON_C2, TENDON_C3, MuscleParameters
from ..muscles.activation import OPENSIM_TANH_STEEPNESS
from ..jit import compile_kernel, inline

__all__ = ["pack_parameters", "muscle_step", "muscle_step_numpy", "NUMBA", "jit_seconds",
           "ACT", "FT"]

# rows of the packed parameter array
(FMAX, APPLIES, LOPT_INV, LTS, W2, VMAX_INV, VMAX_MPS, KT, PEXP, PSCALE, POFFSET,
 PSOFF, DAMP, AFW_SLOPE, AFW_INT, TAU_A, TAU_D, RIGID, IGNORE_ACT) = range(19)
N_PARAM_ROWS = 19
# rows of the muscle state array
ACT, FT = 0, 1

# DeGrooteFregly2016 curve constants (as stsbio.muscles.degroote_fregly_2016)
_B1 = (0.8150671134243542, 0.433004984392647, 0.1)
_B2 = (1.055033428970575, 0.716775413397760, 1.0)
_B3 = (0.162384573599574, -0.029947116970696, 0.353553390593274)
_B4 = (0.063303448465465, 0.200356847296188, 0.0)
_D1, _D2, _D3, _D4 = -0.3211346127989808, -8.149, -0.374, 0.8825327733249912
_TANH_B = OPENSIM_TANH_STEEPNESS
#: normalized-tendon-force step of the finite difference that gives the rate's slope
FD_STEP = 1e-6
#: compliant tendons: the force-velocity multiplier that the tendon force implies is kept in
#: the curve's range over |v| <= v_max (and a*f_L away from 0) before it is inverted, so a
#: fiber driven to an extreme length (f_L ~ 0) gets |v| = v_max instead of an overflow
FV_MIN = _D1 * math.asinh(-_D2 + _D3) + _D4
FV_MAX = _D1 * math.asinh(_D2 + _D3) + _D4
ACTIVE_FLOOR = 1e-9
#: the normalized tendon force state stays above the tendon curve's asymptote (-c3) so its
#: inverse (the tendon length) stays finite after a large explicit step
FT_FLOOR = -0.9 * TENDON_C3


# ----------------------------------------------------- per-muscle pieces (shared)
@inline
def active_force_length(P, i, lmn):
    """DeGrooteFregly2016 active force-length multiplier of muscle i at l_M / l_opt."""
    x = lmn * P[13, i] + P[14, i]
    fal = 0.0
    for k in range(3):
        z = (x - _B2[k]) / (_B4[k] * x + _B3[k])
        fal += _B1[k] * math.exp(-0.5 * (z * z))
    return fal


@inline
def rigid_fiber(P, i, Li, Vi, a):
    """Rigid tendon: (fiber length, cos pennation, l_M/l_opt, v_M/(v_max l_opt), MTU force
    multiplier along the fiber) of muscle i."""
    along = Li - P[3, i]
    lm = math.sqrt(along * along + P[4, i])
    cos = along / lm
    lmn = lm * P[2, i]
    vmn = Vi * cos * P[5, i]
    fal = active_force_length(P, i, lmn)
    fv = _D1 * math.asinh(_D2 * vmn + _D3) + _D4
    f = fal * fv * a + math.exp(P[8, i] * (lmn - 1.0)) * P[9, i] - P[11, i] + vmn * P[12, i]
    return lm, cos, lmn, vmn, f


@inline
def compliant_fiber(P, i, Li, a, ft):
    """Compliant tendon at normalized tendon force ft: (fiber length, cos pennation,
    l_M/l_opt, fiber velocity (m/s), normalized tendon length) of muscle i; the implied
    f_V is kept in the curve's range (see FV_MIN)."""
    kt = P[7, i]
    ltn = math.log((ft + TENDON_C3) / TENDON_C1) / kt + TENDON_C2
    along = Li - P[3, i] * ltn
    lm = math.sqrt(along * along + P[4, i])
    cos = along / lm
    lmn = lm * P[2, i]
    fal = active_force_length(P, i, lmn)
    fpe = P[9, i] * (math.exp(P[8, i] * (lmn - 1.0)) - P[10, i])
    fv = (ft / cos - fpe) / max(a * fal, ACTIVE_FLOOR)
    fv = min(max(fv, FV_MIN), FV_MAX)
    vm = (math.sinh((fv - _D4) / _D1) - _D3) / _D2 * P[6, i]
    return lm, cos, lmn, vm, ltn


def pack_parameters(params: MuscleParameters, applies_force=None) -> np.ndarray:
    """The ``(N_PARAM_ROWS, n_muscles)`` parameter array the kernels read."""
    p = params
    m = p.n_muscles
    P = np.zeros((N_PARAM_ROWS, m))
    P[FMAX] = p.max_isometric_force
    P[APPLIES] = 1.0 if applies_force is None else np.asarray(applies_force, dtype=float)
    P[LOPT_INV] = p.inv_optimal_fiber_length
    P[LTS] = p.tendon_slack_length
    P[W2] = p.square_fiber_width
    P[VMAX_INV] = p.inv_max_contraction_velocity_mps
    P[VMAX_MPS] = p.max_contraction_velocity_mps
    P[KT] = p.kT
    P[PEXP] = p.passive_exponent
    P[PSCALE] = p.passive_scale
    P[POFFSET] = p.passive_offset
    P[PSOFF] = p.passive_scaled_offset
    P[DAMP] = p.fiber_damping
    P[AFW_SLOPE] = p.active_force_width_slope
    P[AFW_INT] = p.active_force_width_intercept
    P[TAU_A] = p.activation_time_constant
    P[TAU_D] = p.deactivation_time_constant
    P[RIGID] = p.ignore_tendon_compliance
    P[IGNORE_ACT] = p.ignore_activation_dynamics
    return P


# ------------------------------------------------------------------ the kernel
def _muscle_step_py(P, S, e, L, V, T, dt, rec, row, t, q, u):
    """One step of every muscle; records the row ``row`` of ``rec`` unless row < 0.

    In: P parameters, S states (activation, norm tendon force) at t, e excitations,
    L, V path lengths and lengthening speeds at t.  Out: T tensions (N) for the step,
    S advanced to t + dt (dt = 0 leaves it), and when row >= 0: rec[row] =
    [t, q, u, e, a, L, fiber length, T] (activation at t).
    Returns 0, or 1 + the index of the first muscle whose force is not finite.
    """
    m = L.shape[0]
    n = q.shape[0]
    bad = 0
    r = rec[row if row >= 0 else 0]
    o = 1 + 2 * n
    if row >= 0:
        r[0] = t
        for j in range(n):
            r[1 + j] = q[j]
            r[1 + n + j] = u[j]
    for i in range(m):
        a = S[0, i]
        ei = e[i]
        if P[18, i] != 0.0:  # IGNORE_ACT
            a = ei
        lts = P[3, i]
        if P[17, i] != 0.0:  # RIGID
            lm, cos, lmn, vmn, f = rigid_fiber(P, i, L[i], V[i], a)
            tension = f * (cos * P[0, i])
            ft = tension / P[0, i]
            dft = 0.0
        else:
            ft0 = S[1, i]
            kt = P[7, i]
            g0 = 0.0
            for j in range(2):  # the rate at ft0, then at ft0 + FD_STEP (its slope)
                ft = ft0 if j == 0 else ft0 + FD_STEP
                lmj, cos, lmn, vm, ltn = compliant_fiber(P, i, L[i], a, ft)
                vt = V[i] - vm / cos
                rate = (vt / lts) * (TENDON_C1 * kt * math.exp(kt * (ltn - TENDON_C2)))
                if j == 0:
                    g0 = rate
                    lm = lmj
            slope = (rate - g0) / FD_STEP
            den = 1.0 - dt * slope
            if not den > 1.0:  # explicit where the rate does not damp (or is not finite)
                den = 1.0
            ft = ft0
            dft = g0 / den
            tension = P[0, i] * ft0
        tension *= P[1, i]  # APPLIES
        if not (math.isfinite(tension) and math.isfinite(dft)) and bad == 0:
            bad = i + 1
        T[i] = tension
        if row >= 0:
            r[o + i] = ei
            r[o + m + i] = a
            r[o + 2 * m + i] = L[i]
            r[o + 3 * m + i] = lm
            r[o + 4 * m + i] = tension
        # advance the states to t + dt
        if P[18, i] != 0.0:
            S[0, i] = ei
        else:
            d = ei - a
            zz = 0.5 + 1.5 * a
            fb = 0.5 * math.tanh(_TANH_B * d)
            S[0, i] = a + dt * (((fb + 0.5) / (P[15, i] * zz) + (0.5 - fb) * zz / P[16, i]) * d)
        S[1, i] = max(ft + dt * dft, FT_FLOOR)
    return bad


def muscle_step_numpy(P, S, e, L, V, T, dt, rec, row, t, q, u):
    """numpy version of the kernel (same signature and results, see :func:`muscle_step`)."""
    m = L.shape[0]
    n = q.shape[0]
    ign = P[IGNORE_ACT] != 0.0
    rigid = P[RIGID] != 0.0
    a = np.where(ign, e, S[ACT])
    kt = P[KT]
    lts = P[LTS]
    with np.errstate(all="ignore"):
        ftc = S[FT]
        ltn = np.where(rigid, 1.0, np.log((ftc + TENDON_C3) / TENDON_C1) / kt + TENDON_C2)
        along = L - lts * ltn
        lm = np.sqrt(along * along + P[W2])
        cos = along / lm
        lmn = lm * P[LOPT_INV]
        x = lmn * P[AFW_SLOPE] + P[AFW_INT]
        fal = np.zeros(m)
        for k in range(3):
            z = (x - _B2[k]) / (_B4[k] * x + _B3[k])
            fal += _B1[k] * np.exp(-0.5 * (z * z))
        vmn = V * cos * P[VMAX_INV]
        fv = _D1 * np.arcsinh(_D2 * vmn + _D3) + _D4
        f = fal * fv * a + np.exp(P[PEXP] * (lmn - 1.0)) * P[PSCALE] - P[PSOFF] \
            + vmn * P[DAMP]
        t_rigid = f * (cos * P[FMAX])
        g0 = _tendon_rate_numpy(P, ftc, a, L, V)
        slope = (_tendon_rate_numpy(P, ftc + FD_STEP, a, L, V) - g0) / FD_STEP
        den = 1.0 - dt * slope
        den = np.where(den > 1.0, den, 1.0)
        dft = np.where(rigid, 0.0, g0 / den)
        tension = np.where(rigid, t_rigid, P[FMAX] * ftc) * P[APPLIES]
        ft = np.where(rigid, t_rigid / P[FMAX], ftc)
        bad_mask = ~(np.isfinite(tension) & np.isfinite(dft))
        T[:] = tension
        if row >= 0:
            r = rec[row]
            r[0] = t
            r[1:1 + n] = q
            r[1 + n:1 + 2 * n] = u
            o = 1 + 2 * n
            r[o:o + m] = e
            r[o + m:o + 2 * m] = a
            r[o + 2 * m:o + 3 * m] = L
            r[o + 3 * m:o + 4 * m] = lm
            r[o + 4 * m:o + 5 * m] = tension
        d = e - a
        zz = 0.5 + 1.5 * a
        fb = 0.5 * np.tanh(_TANH_B * d)
        S[ACT] = np.where(ign, e, a + dt * (((fb + 0.5) / (P[TAU_A] * zz)
                                             + (0.5 - fb) * zz / P[TAU_D]) * d))
        S[FT] = np.maximum(ft + dt * dft, FT_FLOOR)
    if bad_mask.any():
        return int(np.flatnonzero(bad_mask)[0]) + 1
    return 0


def _tendon_rate_numpy(P, ft, a, L, V):
    """d(normalized tendon force)/dt of the compliant explicit form (numpy)."""
    kt, lts = P[KT], P[LTS]
    ltn = np.log((ft + TENDON_C3) / TENDON_C1) / kt + TENDON_C2
    along = L - lts * ltn
    lm = np.sqrt(along * along + P[W2])
    cos = along / lm
    lmn = lm * P[LOPT_INV]
    x = lmn * P[AFW_SLOPE] + P[AFW_INT]
    fal = np.zeros(L.shape[0])
    for k in range(3):
        z = (x - _B2[k]) / (_B4[k] * x + _B3[k])
        fal += _B1[k] * np.exp(-0.5 * (z * z))
    fpe = P[PSCALE] * (np.exp(P[PEXP] * (lmn - 1.0)) - P[POFFSET])
    fv = np.clip((ft / cos - fpe) / np.maximum(a * fal, ACTIVE_FLOOR), FV_MIN, FV_MAX)
    vm = (np.sinh((fv - _D4) / _D1) - _D3) / _D2 * P[VMAX_MPS]
    vt = V - vm / cos
    return (vt / lts) * (TENDON_C1 * kt * np.exp(kt * (ltn - TENDON_C2)))


_compiled = compile_kernel(_muscle_step_py)
#: True when the compiled (numba) kernel is used.
NUMBA = _compiled is not None
#: the kernel the loop uses: compiled when numba is available, else the numpy version
muscle_step = _compiled if NUMBA else muscle_step_numpy


def jit_seconds() -> float:
    """Compile (or load from numba's cache) the kernel now; the seconds it took.
    0 when numba is not used.  Later calls return at once."""
    if not NUMBA or _compiled.signatures:
        return 0.0
    t0 = time.perf_counter()
    P = np.ones((N_PARAM_ROWS, 1))
    S = np.array([[0.1], [0.1]])
    one = np.ones(1)
    _compiled(P, S, one, one * 0.3, one * 0.0, np.zeros(1), 0.0, np.zeros((1, 8)), 0,
              0.0, np.zeros(1), np.zeros(1))
    return time.perf_counter() - t0
