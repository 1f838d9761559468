"""One control tick of the ReflexController in one compiled call.

:func:`reflex_tick` does what ``ReflexController.update`` did with ~15 numpy calls: store
the sensor sample (muscle L, V, F gathered into layout order, the dofs' values and
speeds) in the delay ring, read every tap at its delay (exact, or the same two-sample
blend as :class:`~stsbio.control.delay_buffer.DelayBuffer`), subtract the length offset,
clip the nonnegative sensors, multiply by the active state's gain matrix in CSR form
(the 3-D layout's 54 x 145 matrix has ~520 nonzeros), clip the outputs and (when given
actuator indices) write the motor torques as clipped actuator controls.

Same arithmetic as the numpy path (the blend ``new*w_new + old*w_old``, clips that let NaN
through as ``np.maximum``/``np.minimum`` do); only the order of the mat-vec sum differs
(row-wise over the nonzeros instead of BLAS's dense dot): round-off.

numba when available (``STSBIO_NUMBA`` not ``0``), else the same code in Python.
"""
from __future__ import annotations


import numpy as np

from ..jit import compile_kernel

__all__ = ["reflex_tick", "to_csr", "NUMBA"]


def _reflex_tick_py(ring, head, fill, sens, order, q, u, dof, idx_new, w_new, idx_old,
                    w_old, exact, x, l_lo, l_hi, l_off, clip, indptr, indices, data,
                    lower, upper, out, act_index, act_scale, act_lo, act_hi, act_out):
    nm = order.shape[0]
    nd = dof.shape[0]
    row = ring[head]
    for i in range(nm):
        j = order[i]
        row[i] = sens[0, j]
        row[nm + i] = sens[1, j]
        row[2 * nm + i] = sens[2, j]
    o = 3 * nm
    for i in range(nd):
        row[o + i] = q[dof[i]]
        row[o + nd + i] = u[dof[i]]
    if fill:                                  # history before the first sample = it
        for r in range(ring.shape[0]):
            if r != head:
                ring[r, :] = row
    flat = ring.reshape(-1)
    inew = idx_new[head]
    nt = inew.shape[0]
    if exact:
        for c in range(nt):
            x[c] = flat[inew[c]]
    else:
        iold = idx_old[head]
        for c in range(nt):
            x[c] = flat[inew[c]] * w_new[c] + flat[iold[c]] * w_old[c]
    if l_off != 0.0:
        for c in range(l_lo, l_hi):
            x[c] -= l_off
    for k in range(clip.shape[0]):
        for c in range(clip[k, 0], clip[k, 1]):
            if x[c] < 0.0:
                x[c] = 0.0
    for r in range(out.shape[0]):
        acc = 0.0
        for k in range(indptr[r], indptr[r + 1]):
            acc += data[k] * x[indices[k]]
        if acc < lower[r]:
            acc = lower[r]
        if acc > upper[r]:
            acc = upper[r]
        out[r] = acc
    # motor torques (rows nm..) -> actuator controls: clip(torque / optimal force)
    for k in range(act_index.shape[0]):
        c = out[nm + k] * act_scale[k]
        if c < act_lo[k]:
            c = act_lo[k]
        if c > act_hi[k]:
            c = act_hi[k]
        act_out[act_index[k]] = c
    return 0


def to_csr(G: np.ndarray):
    """``(indptr, indices, data)`` of a dense matrix's nonzeros, row by row."""
    G = np.asarray(G, dtype=float)
    rows, cols = np.nonzero(G)
    indptr = np.zeros(G.shape[0] + 1, dtype=np.intp)
    np.add.at(indptr, rows + 1, 1)
    return (np.cumsum(indptr).astype(np.intp), cols.astype(np.intp),
            np.ascontiguousarray(G[rows, cols]))


_compiled = compile_kernel(_reflex_tick_py)
NUMBA = _compiled is not None
#: one control tick (see the module docstring); returns 0
reflex_tick = _compiled if _compiled is not None else _reflex_tick_py
