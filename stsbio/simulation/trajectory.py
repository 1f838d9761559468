"""A simulated trajectory: named channels recorded into one preallocated array.

Channel names
-------------
Every channel is one column of floats over time, SI units (angles in rad):

======================================  ==============================================
``<coordinate>``                        coordinate value, OpenSim name (``knee_angle_r``),
                                        rad or m
``<coordinate>.speed``                  coordinate speed (the generalized speed u), rad/s
                                        or m/s
``<muscle>.excitation``                 excitation (control) of the step that starts here
``<muscle>.activation``                 activation
``<muscle>.mtu_length``                 musculotendon (path) length, m
``<muscle>.fiber_length``               fiber length, m
``<muscle>.tendon_force``               tendon force = the tension along the path, N
``<actuator>.control``                  CoordinateActuator control (``model.actuator_names``)
``<contact>.force_x/_y/_z``             contact force on the body, in ground, N
``<contact>.point_x/_y/_z``             contact point, in ground, m
``com.x`` ``com.y`` ``com.z``           whole-body mass center, m (computed when asked for)
======================================  ==============================================

Row ``k`` holds the state at ``time[k]`` and the inputs (excitation, tension, controls)
applied over the step that starts there; the last row's inputs are those the loop would
apply next.  ``time`` is not a channel: it is :attr:`Trajectory.time` and the index of
:meth:`Trajectory.to_dataframe`.

:meth:`Trajectory.write_sto` writes an OpenSim ``.sto`` (``opensim.TimeSeriesTable``
and ``opensim.Storage`` read it) whose column labels are the channel names.
"""
from __future__ import annotations

import os
from typing import Callable, Iterable, Mapping, Optional, Sequence

import numpy as np
import pandas as pd

__all__ = ["Trajectory", "channel_names"]

SPEED = ".speed"


def channel_names(model) -> dict[str, list[str]]:
    """The recorded channel groups of ``model`` in recording order (see module doc)."""
    coords = list(model.coordinate_names)
    muscles = list(model.muscle_names)
    actuators = list(getattr(model, "actuator_names", ()))
    contacts = list(getattr(model, "contact_names", ()))
    return {
        "q": coords,
        "u": [c + SPEED for c in coords],
        "excitation": [m + ".excitation" for m in muscles],
        "activation": [m + ".activation" for m in muscles],
        "mtu_length": [m + ".mtu_length" for m in muscles],
        "fiber_length": [m + ".fiber_length" for m in muscles],
        "tendon_force": [m + ".tendon_force" for m in muscles],
        "control": [a + ".control" for a in actuators],
        "contact_force": [f"{c}.force_{x}" for c in contacts for x in "xyz"],
        "contact_point": [f"{c}.point_{x}" for c in contacts for x in "xyz"],
    }


class Trajectory:
    """Named channels over time.

    ``data`` is a ``(capacity, 1 + n_channels)`` float array whose column 0 is time; a
    simulation loop writes rows into it and calls :meth:`_set_rows` with the number of
    rows written.  ``derived`` maps extra channel names to functions computing them from
    the trajectory on first access (the mass center, for instance); they are cached.
    ``rotational`` names the channels that are angles or angular speeds (converted by
    ``write_sto(..., in_degrees=True)``).
    """

    def __init__(self, channels: Sequence[str], data: Optional[np.ndarray] = None, *,
                 capacity: int = 0, n_rows: Optional[int] = None,
                 derived: Optional[Mapping[str, Callable[["Trajectory"], np.ndarray]]] = None,
                 rotational: Iterable[str] = (), name: str = "stsbio", groups=None):
        channels = [str(c) for c in channels]
        derived = dict(derived or {})
        seen: set[str] = set()
        for c in channels + list(derived):
            if not c or c in seen or c == "time":
                raise ValueError(f"channel name {c!r} is empty, reserved or repeated")
            seen.add(c)
        if data is None:
            data = np.full((int(capacity), 1 + len(channels)), np.nan)
        data = np.asarray(data, dtype=float)
        if data.ndim != 2 or data.shape[1] != 1 + len(channels):
            raise ValueError(f"data needs shape (rows, {1 + len(channels)}) "
                             f"(time + {len(channels)} channels), got {data.shape}")
        self._channels = tuple(channels)
        self._column = {c: i + 1 for i, c in enumerate(channels)}
        self._buffer = data
        self._n = data.shape[0] if n_rows is None else int(n_rows)
        self._derivers = derived
        self._derived_cache: dict[str, np.ndarray] = {}
        self.rotational = frozenset(c for c in rotational if c in seen)
        self.name = name
        #: channel groups as in :func:`channel_names` (may be empty for hand-made ones)
        self.groups: dict[str, list[str]] = dict(groups or {})

    # ------------------------------------------------------------ filling
    @property
    def buffer(self) -> np.ndarray:
        """The whole preallocated array (rows beyond ``len(self)`` are not data yet)."""
        return self._buffer

    def column(self, name: str) -> int:
        """Column of ``name`` in :attr:`buffer` (time is column 0)."""
        return self._column[name]

    def _set_rows(self, n: int) -> None:
        if not 0 <= n <= self._buffer.shape[0]:
            raise ValueError(f"{n} rows do not fit a buffer of {self._buffer.shape[0]}")
        self._n = int(n)
        self._derived_cache.clear()

    # ------------------------------------------------------------- reading
    @property
    def channels(self) -> tuple[str, ...]:
        """Every channel name: recorded ones in column order, then derived ones."""
        return self._channels + tuple(self._derivers)

    def __len__(self) -> int:
        return self._n

    def __contains__(self, name) -> bool:
        return name in self._column or name in self._derivers

    def __repr__(self) -> str:
        span = f"{self.time[0]:g}..{self.time[-1]:g} s" if self._n else "empty"
        return f"<Trajectory {self._n} rows, {len(self.channels)} channels, {span}>"

    @property
    def time(self) -> np.ndarray:
        """Times of the rows, s (a read-only view)."""
        return _ro(self._buffer[:self._n, 0])

    @property
    def values(self) -> np.ndarray:
        """Recorded channels, ``(len(self), n_recorded)``, a read-only view."""
        return _ro(self._buffer[:self._n, 1:])

    def __getitem__(self, name: str) -> np.ndarray:
        """One channel over time (a read-only view, or a cached derived array)."""
        col = self._column.get(name)
        if col is not None:
            return _ro(self._buffer[:self._n, col])
        if name in self._derivers:
            if name not in self._derived_cache:
                self._derived_cache[name] = _ro(np.asarray(self._derivers[name](self),
                                                           dtype=float).reshape(self._n))
            return self._derived_cache[name]
        near = [c for c in self.channels if name.split(".")[0] == c.split(".")[0]][:6]
        hint = f"; channels of that name: {near}" if near else ""
        raise KeyError(f"no channel {name!r} in this trajectory{hint}")

    def get(self, names: Iterable[str]) -> np.ndarray:
        """Several channels as a ``(len(self), len(names))`` array (a copy)."""
        names = list(names)
        out = np.empty((self._n, len(names)))
        for j, nm in enumerate(names):
            out[:, j] = self[nm]
        return out

    def to_numpy(self) -> np.ndarray:
        """Time and every channel (derived included), ``(len(self), 1 + n_channels)``."""
        out = np.empty((self._n, 1 + len(self.channels)))
        out[:, :1 + len(self._channels)] = self._buffer[:self._n]
        for j, nm in enumerate(self._derivers):
            out[:, 1 + len(self._channels) + j] = self[nm]
        return out

    def to_dataframe(self, channels: Optional[Iterable[str]] = None) -> pd.DataFrame:
        """A DataFrame indexed by ``time`` with one column per channel (copies)."""
        names = list(self.channels if channels is None else channels)
        if channels is None:
            values = self.to_numpy()[:, 1:]
        else:
            values = self.get(names)
        df = pd.DataFrame(values, index=pd.Index(self.time.copy(), name="time"),
                          columns=names)
        df.attrs.update(name=self.name, in_degrees=False)
        return df

    def write_sto(self, path, *, channels: Optional[Iterable[str]] = None,
                  in_degrees: bool = False, version: int = 1):
        """Write an OpenSim ``.sto`` (atomically) that ``opensim.TimeSeriesTable`` reads.

        Labels are the channel names.  ``in_degrees=True`` converts the rotational
        coordinate and speed channels to degrees and says ``inDegrees=yes``.  Non-finite
        values (a trajectory that blew up) are written as NaN.
        """
        from ..io import write_storage

        df = self.to_dataframe(channels)
        df = df.where(np.isfinite(df), np.nan)
        if in_degrees:
            for c in df.columns:
                if c in self.rotational:
                    df[c] = np.degrees(df[c].to_numpy())
        return write_storage(os.fspath(path), df, name=self.name, in_degrees=in_degrees,
                             version=version)

    def copy(self) -> "Trajectory":
        """A compact, independent copy (only the rows written)."""
        return Trajectory(self._channels, self._buffer[:self._n].copy(),
                          derived=self._derivers, rotational=self.rotational,
                          name=self.name, groups=self.groups)


def _ro(a: np.ndarray) -> np.ndarray:
    v = a.view()
    v.setflags(write=False)
    return v


def sample_rows(time: np.ndarray, interval: float) -> np.ndarray:
    """Row indices about ``interval`` seconds apart (from the median time step), first and
    last row included; every row when there are fewer than 3."""
    if time.size < 3:
        return np.arange(time.size)
    step = max(1, int(round(interval / max(float(np.median(np.diff(time))), 1e-12))))
    return np.unique(np.r_[np.arange(0, time.size, step), time.size - 1])


def rows_needed(n_steps: int, record_every: int) -> int:
    """Rows a loop of ``n_steps`` records every ``record_every`` steps, plus the last."""
    return n_steps // record_every + 2 if n_steps else 1

