"""Proprioceptive muscle sensors for reflex control: SCONE's L, V and F of every muscle.

``muscle_sensors(P, S, L, V, out)`` fills ``out`` (3, n_muscles) with, at the current state:

* row 0, **L**: fiber length / optimal fiber length;
* row 1, **V**: fiber velocity in optimal fiber lengths per second (negative shortening);
* row 2, **F**: the muscle's force along the tendon / max isometric force.

from the packed muscle parameters ``P`` (:func:`stsbio.simulation.kernels.pack_parameters`),
the muscle states ``S`` (activation, normalized tendon force), the path lengths ``L`` and
lengthening speeds ``V``.  The equations are DeGrooteFregly2016's, as the simulation kernel
uses them (rigid tendon: fiber velocity = MTU speed · cos(pennation); compliant tendon:
fiber length from the tendon force state, fiber velocity from the inverted
force-velocity curve).  These are the values the muscles have at the instant the
controller samples them; one compiled call per control step.
"""
from __future__ import annotations

import math
import os

import numpy as np

from ..muscles.parameters import TENDON_C1, TENDON_C2, TENDON_C3
from ..simulation import kernels as _k

__all__ = ["muscle_sensors", "muscle_sensors_numpy"]

_B1, _B2, _B3, _B4 = _k._B1, _k._B2, _k._B3, _k._B4
_D1, _D2, _D3, _D4 = _k._D1, _k._D2, _k._D3, _k._D4


def _sensors_py(P, S, L, V, out):
    m = L.shape[0]
    for i in range(m):
        lts = P[3, i]
        if P[17, i] != 0.0:  # rigid tendon
            along = L[i] - lts
            lm = math.sqrt(along * along + P[4, i])
            cos = along / lm
            lmn = lm * P[2, i]
            vmn = V[i] * cos * P[5, i]
            x = lmn * P[13, i] + P[14, i]
            fal = 0.0
            for k in range(3):
                z = (x - _B2[k]) / (_B4[k] * x + _B3[k])
                fal += _B1[k] * math.exp(-0.5 * (z * z))
            a = S[0, i]
            fv = _D1 * math.asinh(_D2 * vmn + _D3) + _D4
            f = fal * fv * a + math.exp(P[8, i] * (lmn - 1.0)) * P[9, i] - P[11, i] \
                + vmn * P[12, i]
            out[0, i] = lmn
            out[1, i] = V[i] * cos * P[2, i]
            out[2, i] = f * cos
        else:
            ft = S[1, i]
            kt = P[7, i]
            ltn = math.log((ft + TENDON_C3) / TENDON_C1) / kt + TENDON_C2
            along = L[i] - lts * ltn
            lm = math.sqrt(along * along + P[4, i])
            cos = along / lm
            lmn = lm * P[2, i]
            x = lmn * P[13, i] + P[14, i]
            fal = 0.0
            for k in range(3):
                z = (x - _B2[k]) / (_B4[k] * x + _B3[k])
                fal += _B1[k] * math.exp(-0.5 * (z * z))
            fpe = P[9, i] * (math.exp(P[8, i] * (lmn - 1.0)) - P[10, i])
            a = S[0, i]
            fv = (ft / cos - fpe) / max(a * fal, _k.ACTIVE_FLOOR)
            fv = min(max(fv, _k.FV_MIN), _k.FV_MAX)
            vm = (math.sinh((fv - _D4) / _D1) - _D3) / _D2 * P[6, i]
            out[0, i] = lmn
            out[1, i] = vm * P[2, i]
            out[2, i] = ft
    return out


def muscle_sensors_numpy(P, S, L, V, out):
    """Same as :func:`muscle_sensors`, without numba (slow; for tests and fallback)."""
    return _sensors_py(P, S, np.asarray(L, float), np.asarray(V, float), out)


def _load():
    if os.environ.get("STSBIO_NUMBA", "1").strip().lower() in ("0", "no", "false", "off"):
        return None
    try:
        import numba
    except ImportError:
        return None
    return numba.njit(cache=True, nogil=True, error_model="numpy")(_sensors_py)


_compiled = _load()
#: L, V, F of every muscle into ``out`` (3, n_muscles); see the module docstring.
muscle_sensors = _compiled if _compiled is not None else muscle_sensors_numpy
