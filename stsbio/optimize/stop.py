"""A stop asked for from outside a run (SIGTERM: kill, pkill, a cluster's time limit;
SIGINT: Ctrl-C).

``stsbio optimize``'s signal handlers call :func:`request_stop` and raise at once
(``SystemExit`` for SIGTERM, ``KeyboardInterrupt`` for SIGINT).  That exception can be
lost: one raised while Python runs a finalizer (``__del__``, a weakref callback) is printed
as "Exception ignored" and the run goes on.  So every run also calls :func:`check_stop`
before each generation's candidates are asked for, and the stop happens there at the
latest, as the same exception: one generation later, with the checkpoint of the last one
written.
"""
from __future__ import annotations

from typing import Optional

__all__ = ["request_stop", "check_stop", "clear_stop"]

_requested: Optional[int] = None
_interrupt = False


def request_stop(code: int, *, interrupt: bool = False) -> None:
    """Ask every run in this process to stop, exiting with ``code`` (``interrupt``: as
    Ctrl-C does, with ``KeyboardInterrupt``)."""
    global _requested, _interrupt
    _requested, _interrupt = int(code), bool(interrupt)


def clear_stop() -> None:
    global _requested, _interrupt
    _requested, _interrupt = None, False


def check_stop() -> None:
    """Raise ``SystemExit(code)``, or ``KeyboardInterrupt`` for an interrupt, if a stop was
    asked for."""
    if _requested is not None:
        if _interrupt:
            raise KeyboardInterrupt
        raise SystemExit(_requested)
