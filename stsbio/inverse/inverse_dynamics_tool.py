"""Inverse dynamics of a measured motion with external loads (OpenSim's
``InverseDynamicsTool``): generalized forces per frame, labelled ``<coord>_moment`` /
``<coord>_force`` and written as ``Inverse Dynamics Generalized Forces`` ``.sto``.

Per frame: q, q̇, q̈ from quintic splines of the (optionally padded and 3rd-order
Butterworth-filtered) coordinates (:mod:`stsbio.inverse.splines`), the external loads at
that time as generalized forces (:mod:`stsbio.inverse.external_forces`), then
``τ = M q̈ + C − G − τ_ext`` (:func:`stsbio.dynamics.inverse_dynamics`).  Muscles and
other model forces are left out (OpenSim's default ``forces_to_exclude`` = Muscles; the
models here have no other force that is non-zero without controls).  Constraints are
ignored as in OpenSim.  Coordinates missing from the table are held at their default
value (OpenSim's behaviour), with a warning.
"""
from __future__ import annotations

import os
import time as _time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

from ..dynamics import inverse_dynamics
from ..io.errors import DataFileError, DataFileWarning
from ..io.external_loads import ExternalLoads
from ..io.storage import find_column, write_storage
from ..model import Model
from .external_forces import ExternalLoadSplines, check_u_is_qdot, external_generalized_forces
from .splines import CoordinateSplines

__all__ = ["coordinate_columns", "run_inverse_dynamics", "generalized_force_labels",
           "write_generalized_forces"]


def generalized_force_labels(model: Model) -> list[str]:
    return [f"{c}_moment" if m == "rotational" else f"{c}_force"
            for c, m in zip(model.coordinate_names, model.motion_types)]


def coordinate_columns(model: Model, table: pd.DataFrame) -> tuple[np.ndarray, np.ndarray]:
    """(time, q (n, n_coordinates) in rad/m) from a coordinates table (plain names or
    state paths; degrees converted when the header says ``inDegrees=yes``)."""
    source = table.attrs.get("source", "<table>")
    deg = bool(table.attrs.get("in_degrees", False))
    time = table.index.to_numpy(dtype=float)
    q = np.tile(np.asarray(model.default_q, dtype=float), (len(time), 1))
    missing = []
    for j, name in enumerate(model.coordinate_names):
        try:
            col = find_column(table, name)
        except DataFileError:
            missing.append(name)
            continue
        v = table[col].to_numpy(dtype=float)
        if not np.isfinite(v).all():
            row = int(np.flatnonzero(~np.isfinite(v))[0])
            raise DataFileError(f"column {col!r} has NaN at time {time[row]:g} s "
                                f"(row {row + 1}); fill the gap before inverse dynamics",
                                source)
        q[:, j] = np.deg2rad(v) if deg and model.motion_types[j] == "rotational" else v
    if len(missing) == model.n_coordinates:
        raise DataFileError(f"no column names a coordinate of model '{model.name}' "
                            f"(columns: {', '.join(map(str, table.columns[:8]))}...)", source)
    if missing:
        warnings.warn(f"{source}: coordinates not in the table are held at their default "
                      f"value (as OpenSim does): {', '.join(missing)}", DataFileWarning,
                      stacklevel=3)
    return time, q


def run_inverse_dynamics(model: Model, coordinates: pd.DataFrame,
                         loads: ExternalLoads | None = None, *,
                         lowpass_cutoff: float | None = None,
                         time_range: tuple[float, float] | None = None) -> pd.DataFrame:
    """Generalized forces (DataFrame indexed by time, OpenSim labels) of ``coordinates``
    (a table from :func:`stsbio.io.read_storage`) under ``loads``.  ``lowpass_cutoff``
    (Hz; None: no filtering) is OpenSim's ``lowpass_cutoff_frequency_for_coordinates``.
    ``time_range`` defaults to the table's own rows."""
    check_u_is_qdot(model, "inverse dynamics")
    time, q = coordinate_columns(model, coordinates)
    source = coordinates.attrs.get("source", "<table>")
    if len(time) < 6:
        raise DataFileError(f"{len(time)} rows: inverse dynamics needs at least 6 (quintic "
                            f"splines)", source)
    if not np.all(np.diff(time) > 0):
        raise DataFileError("time must strictly increase", source)
    splines = CoordinateSplines(time, q, lowpass_cutoff)
    t0, t1 = (time[0], time[-1]) if time_range is None else time_range
    rows = time[(time >= t0 - 1e-9) & (time <= t1 + 1e-9)]
    if rows.size == 0:
        raise DataFileError(f"no rows in the time range [{t0}, {t1}] (the table spans "
                            f"{time[0]} to {time[-1]} s)", source)
    ext = None
    if loads is not None:
        ext = ExternalLoadSplines(loads, model)
        lo, hi = ext.time_span
        if rows[0] < lo - 1e-9 or rows[-1] > hi + 1e-9:
            raise DataFileError(f"external loads span {lo:g} to {hi:g} s but the motion "
                                f"needs {rows[0]:g} to {rows[-1]:g} s",
                                loads.datafile or loads.source)
    Q, U, A = splines(rows, 0), splines(rows, 1), splines(rows, 2)
    state = model.make_state()
    out = np.empty((len(rows), model.n_coordinates))
    start = _time.perf_counter()
    for k, t in enumerate(rows):
        state.q, state.u, state.time = Q[k], U[k], float(t)
        f_ext = None
        if ext is not None:
            f_ext = external_generalized_forces(model, Q[k], ext.at(float(t)))
        out[k] = inverse_dynamics(model, state, A[k], f_ext)
    table = pd.DataFrame(out, columns=generalized_force_labels(model),
                         index=pd.Index(rows, name="time"))
    table.attrs.update(name="Inverse Dynamics Generalized Forces", in_degrees=False,
                       seconds=_time.perf_counter() - start)
    return table


def write_generalized_forces(path: str | os.PathLike, table: pd.DataFrame) -> Path:
    return write_storage(path, table, name="Inverse Dynamics Generalized Forces",
                         in_degrees=False, version=1)
