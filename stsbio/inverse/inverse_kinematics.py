"""Inverse kinematics: a weighted least-squares marker fit per frame (OpenSim's IK).

Per frame, minimise ``Σ w_i |x_i(q) − m_i|² + Σ w_j (q_j − r_j)²`` over the free
coordinates, as OpenSim's ``InverseKinematicsTool`` does with Simbody's Assembler:

* markers tracked: those with an applied task (all common markers when there is no
  task set); a marker whose sample is NaN in a frame is skipped in that frame (OpenSim
  gives it zero weight there) and counted in :attr:`IKResult.skipped`;
* locked coordinates stay at their default value, coordinates of enforced coupler
  constraints follow their independent coordinates exactly (constraint weight ∞),
  clamped coordinates stay inside their range (bounds);
* the first frame starts from the model's default pose, every later frame from the
  previous solution (OpenSim's ``assemble`` then ``track``).

The solver is a bounded Levenberg–Marquardt iteration on the marker residuals with a
forward-difference Jacobian of the marker positions (one shim call per free
coordinate); it stops when a step moves no coordinate by more than ``accuracy``·1e-3.
"""
from __future__ import annotations

import time as _time
import warnings
from dataclasses import dataclass, field

import numpy as np

from ..io.errors import DataFileError, DataFileWarning
from ..io.trc import MarkerTable
from ..model import Model
from .ik_tasks import IKTaskSet
from .marker_fit import MarkerFit

__all__ = ["IKResult", "inverse_kinematics"]


@dataclass
class IKResult:
    """Coordinates per frame (``q``: rad/m, ``coordinate_names`` order) and marker errors
    (``marker_errors``: metres, NaN where a marker was skipped)."""

    time: np.ndarray
    q: np.ndarray
    coordinate_names: tuple[str, ...]
    motion_types: tuple[str, ...]
    marker_names: tuple[str, ...]
    marker_errors: np.ndarray
    skipped: dict[str, int] = field(default_factory=dict)
    iterations: np.ndarray | None = None
    seconds: float = 0.0

    @property
    def total_squared_error(self) -> np.ndarray:
        return np.nansum(self.marker_errors ** 2, axis=1)

    @property
    def marker_error_rms(self) -> np.ndarray:
        n = np.sum(np.isfinite(self.marker_errors), axis=1)
        return np.sqrt(self.total_squared_error / np.maximum(n, 1))

    @property
    def marker_error_max(self) -> np.ndarray:
        e = np.where(np.isfinite(self.marker_errors), self.marker_errors, 0.0)
        return e.max(axis=1) if e.shape[1] else np.zeros(len(self.time))

    def coordinate(self, name: str) -> np.ndarray:
        return self.q[:, self.coordinate_names.index(name)]

    def seconds_per_frame(self) -> float:
        return self.seconds / max(len(self.time), 1)


def _tracked_markers(model: Model, markers: MarkerTable, tasks: IKTaskSet | None
                     ) -> tuple[list[str], np.ndarray]:
    in_file = set(markers.names)
    in_model = set(model.marker_names)
    if tasks is None or not (tasks.marker_weights or tasks.coordinate_tasks):
        names = [m for m in model.marker_names if m in in_file]
        return names, np.ones(len(names))
    names, weights, missing = [], [], []
    for name, w in tasks.marker_weights.items():
        if name not in in_model or name not in in_file:
            missing.append(name)
            continue
        if w > 0:
            names.append(name)
            weights.append(w)
    if missing:
        where = ("model" if any(m not in in_model for m in missing) else "marker file")
        warnings.warn(f"{tasks.source}: IK tasks for markers not in both the model and "
                      f"{markers.source or 'the marker table'} are ignored ({where}): "
                      f"{', '.join(missing)}", DataFileWarning, stacklevel=3)
    return names, np.array(weights, dtype=float)


def _select_frames(markers: MarkerTable, time_range) -> np.ndarray:
    idx = np.arange(len(markers.time))
    if time_range is None:
        return idx
    t0, t1 = time_range
    eps = 1e-9
    keep = idx[(markers.time >= t0 - eps) & (markers.time <= t1 + eps)]
    if keep.size == 0:
        raise DataFileError(f"no frames in the time range [{t0}, {t1}] (the file spans "
                            f"{markers.time[0]} to {markers.time[-1]} s)",
                            markers.source or "<markers>")
    return keep


def inverse_kinematics(model: Model, markers: MarkerTable, tasks: IKTaskSet | None = None,
                       *, time_range: tuple[float, float] | None = None,
                       accuracy: float = 1e-5, max_iterations: int = 100,
                       initial_q: np.ndarray | None = None) -> IKResult:
    """Fit ``model`` to ``markers`` frame by frame (see the module docstring).

    ``markers`` may be in any unit :class:`MarkerTable` knows; they are converted to
    metres.  ``initial_q`` (default: the model's default pose) seeds the first frame.
    """
    table = markers.in_meters()
    names, weights = _tracked_markers(model, table, tasks)
    if not names:
        raise DataFileError(f"no marker of the model '{model.name}' is in the marker file "
                            f"(model markers: {', '.join(model.marker_names[:8])}...; file "
                            f"markers: {', '.join(table.names[:8])}...)",
                            table.source or "<markers>")
    fit = MarkerFit(model, names, weights, tasks, accuracy=accuracy,
                    max_iterations=max_iterations)
    frames = _select_frames(table, time_range)
    cols = [table.names.index(n) for n in names]
    targets = table.xyz[frames][:, cols, :]
    q = np.array(model.default_q if initial_q is None else initial_q, dtype=float)
    out_q = np.empty((len(frames), model.n_coordinates))
    errors = np.full((len(frames), len(names)), np.nan)
    iters = np.zeros(len(frames), dtype=int)
    t_start = _time.perf_counter()
    for k in range(len(frames)):
        q, err, iters[k] = fit.solve(targets[k], q, time=float(table.time[frames[k]]),
                                     assemble=(k == 0))
        out_q[k] = q
        errors[k] = err
    seconds = _time.perf_counter() - t_start
    valid = np.isfinite(targets).all(axis=2)
    skipped = {n: int((~valid[:, j]).sum()) for j, n in enumerate(names)
               if not valid[:, j].all()}
    if skipped:
        text = ", ".join(f"{n} ({c} frames)" for n, c in skipped.items())
        warnings.warn(f"{table.source or 'markers'}: markers with gaps were skipped in "
                      f"those frames, as OpenSim does: {text}", DataFileWarning,
                      stacklevel=2)
    return IKResult(time=table.time[frames].copy(), q=out_q,
                    coordinate_names=tuple(model.coordinate_names),
                    motion_types=tuple(model.motion_types), marker_names=tuple(names),
                    marker_errors=errors, skipped=skipped, iterations=iters,
                    seconds=seconds)
