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

import numpy as np

from ..jit import compile_kernel
from ..simulation.kernels import compliant_fiber, rigid_fiber

__all__ = ["muscle_sensors", "muscle_sensors_numpy"]


def _sensors_py(P, S, L, V, out):
    m = L.shape[0]
    for i in range(m):
        a = S[0, i]
        if P[17, i] != 0.0:  # rigid tendon
            lm, cos, lmn, vmn, f = rigid_fiber(P, i, L[i], V[i], a)
            out[0, i] = lmn
            out[1, i] = V[i] * cos * P[2, i]
            out[2, i] = f * cos
        else:
            lm, cos, lmn, vm, ltn = compliant_fiber(P, i, L[i], a, S[1, i])
            out[0, i] = lmn
            out[1, i] = vm * P[2, i]
            out[2, i] = S[1, i]
    return out


def muscle_sensors_numpy(P, S, L, V, out):
    """Same as :func:`muscle_sensors`, without numba (slow; for tests and fallback)."""
    return _sensors_py(P, S, np.asarray(L, float), np.asarray(V, float), out)


#: L, V, F of every muscle into ``out`` (3, n_muscles); see the module docstring.
muscle_sensors = compile_kernel(_sensors_py) or muscle_sensors_numpy
