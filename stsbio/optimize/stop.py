"""A stop asked for from outside a run (SIGTERM: kill, pkill, a cluster's time limit).

``stsbio optimize``'s SIGTERM handler calls :func:`request_stop` and raises ``SystemExit``
at once.  That exception can be lost: one raised while Python runs a finalizer (``__del__``,
a weakref callback) is printed as "Exception ignored" and the run goes on.  So every run
also calls :func:`check_stop` before each generation's candidates are asked for, and the
stop happens there at the latest: one generation later, with the checkpoint of the last one
written.
"""
from __future__ import annotations

from typing import Optional

__all__ = ["request_stop", "check_stop", "clear_stop"]

_requested: Optional[int] = None


def request_stop(code: int) -> None:
    """Ask every run in this process to stop, exiting with ``code``."""
    global _requested
    _requested = int(code)


def clear_stop() -> None:
    global _requested
    _requested = None


def check_stop() -> None:
    """Raise ``SystemExit(code)`` if a stop was asked for."""
    if _requested is not None:
        raise SystemExit(_requested)
