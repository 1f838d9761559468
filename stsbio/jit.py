"""numba, when it is there: compiled kernels and the small functions they share.

``compile_kernel(fn)`` is numba's ``njit`` of a kernel (cached on disk, GIL released,
numpy's error model), or None when numba is missing or ``STSBIO_NUMBA=0``; callers then
use their numpy version.  ``inline(fn)`` marks a helper that compiled kernels call: it is
compiled and inlined into them (the same operations in the same order, so results do not
change), and stays a plain Python function without numba.
"""
from __future__ import annotations

import os

__all__ = ["NUMBA_ENABLED", "compile_kernel", "inline"]


def _numba():
    if os.environ.get("STSBIO_NUMBA", "1").strip().lower() in ("0", "no", "false", "off"):
        return None
    try:
        import numba
    except ImportError:
        return None
    return numba


_nb = _numba()
#: True when compiled kernels are used
NUMBA_ENABLED = _nb is not None


def compile_kernel(fn):
    if _nb is None:
        return None
    return _nb.njit(cache=True, nogil=True, error_model="numpy")(fn)


def inline(fn):
    if _nb is None:
        return fn
    return _nb.njit(cache=True, inline="always", error_model="numpy")(fn)
