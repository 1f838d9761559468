"""The compiled Simbody shim (``stsbio._shim``), or a clear error when it is not built.

Every model compile goes through :func:`shim`.  A source checkout used without
``pip install`` (or an install whose build step failed) has the Python package but not
the extension module; without this check the first simulation fails deep inside a replay
with a bare ``ImportError`` and a long-running job such as ``stsbio study`` reports twelve
failed replays instead of one missing build.
"""
from __future__ import annotations

import importlib
from pathlib import Path

from .errors import StsbioError

__all__ = ["ShimNotBuiltError", "shim"]

BUILD_HINT = ("build it with `pip install .` (or `pip install --no-build-isolation -e .` "
              "for a development checkout) from the repository root; it needs Debian's "
              "libsimbody-dev, cmake and a C++17 compiler")


class ShimNotBuiltError(StsbioError, ImportError):
    """``stsbio._shim`` cannot be imported: the C++ extension is not built or not loadable."""


def shim():
    """The ``stsbio._shim`` extension module; :class:`ShimNotBuiltError` if it will not load."""
    try:
        return importlib.import_module("stsbio._shim")
    except ImportError as err:
        where = Path(__file__).resolve().parent
        raise ShimNotBuiltError(
            f"the compiled Simbody shim stsbio._shim is not available in {where} ({err}); "
            + BUILD_HINT) from err
