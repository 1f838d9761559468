"""Position and velocity kinematics of a compiled model (free functions, SI units).

All results are in the ground frame.  Station arguments name bodies by ``body_names``
(or ``'ground'``) and give points in those bodies' frames.
"""
from __future__ import annotations

from typing import Sequence, Union

import numpy as np

from .model import Model, State, check_state

__all__ = ["center_of_mass", "center_of_mass_velocity", "station_positions",
           "station_velocities", "marker_positions", "marker_jacobian", "body_transforms"]


def center_of_mass(model: Model, state: State) -> np.ndarray:
    """Whole-body mass center, (3,)."""
    check_state(model, state)
    out = np.empty(3)
    model._sys.center_of_mass(state.q, out)
    return out


def center_of_mass_velocity(model: Model, state: State) -> np.ndarray:
    """Whole-body mass-center velocity, (3,)."""
    check_state(model, state)
    out = np.empty(3)
    model._sys.center_of_mass_velocity(state.q, state.u, out)
    return out


def _stations(model: Model, bodies: Union[str, Sequence[str]], points) -> tuple:
    p = np.ascontiguousarray(points, dtype=float)
    if p.ndim == 1 and p.shape == (3,):
        p = p.reshape(1, 3)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points need shape (k, 3), got {p.shape}")
    if not np.isfinite(p).all():
        raise ValueError("points hold non-finite values")
    k = p.shape[0]
    names = [bodies] * k if isinstance(bodies, str) else list(bodies)
    if len(names) != k:
        raise ValueError(f"{len(names)} body names for {k} points")
    idx = np.array([model.body_index(b) for b in names], dtype=np.int32)
    return idx, p


def station_positions(model: Model, state: State, bodies, points) -> np.ndarray:
    """Ground positions (k, 3) of points (k, 3) fixed in ``bodies`` (k names, or one)."""
    check_state(model, state)
    idx, p = _stations(model, bodies, points)
    out = np.empty_like(p)
    model._sys.station_positions(state.q, idx, p, out)
    return out


def station_velocities(model: Model, state: State, bodies, points) -> np.ndarray:
    """Ground velocities (k, 3) of points (k, 3) fixed in ``bodies``."""
    check_state(model, state)
    idx, p = _stations(model, bodies, points)
    out = np.empty_like(p)
    model._sys.station_velocities(state.q, state.u, idx, p, out)
    return out


def marker_positions(model: Model, state: State) -> np.ndarray:
    """Ground positions (n_markers, 3) in ``model.marker_names`` order."""
    check_state(model, state)
    out = np.empty((model.n_markers, 3))
    model._sys.marker_positions(state.q, out)
    return out


def marker_jacobian(model: Model, state: State, *, along_couplers: bool = False) -> np.ndarray:
    """d(marker positions)/dq, (3 n_markers, n_coordinates): row 3 i + a is component a of
    marker i (``model.marker_names`` order), columns in ``model.coordinate_names`` order.

    Exact (Simbody's station Jacobian of the marker stations, mapped from mobility speeds to
    coordinate rates: u = q̇ for CustomJoint, Pin, Slider, Universal, Gimbal, Planar; Ball
    and Free rotations through N⁻¹).  Each coordinate is varied alone, as
    :func:`marker_positions` takes them.  ``along_couplers=True``: coupled coordinates
    follow their independent coordinate (the derivative along the CoordinateCouplers); the
    coupled coordinates' own columns are then 0."""
    check_state(model, state)
    out = np.empty((3 * model.n_markers, model.n_coordinates))
    if out.size:
        model._sys.marker_jacobian(state.q, out, bool(along_couplers))
    return out


def body_transforms(model: Model, state: State) -> np.ndarray:
    """(n_bodies, 4, 4) homogeneous body-to-ground transforms, ``model.body_names`` order."""
    check_state(model, state)
    raw = np.empty((model._sys.n_bodies, 12))
    model._sys.body_transforms(state.q, raw)
    idx = [model.body_index(b) for b in model.body_names]
    out = np.zeros((len(idx), 4, 4))
    out[:, :3, :3] = raw[idx, :9].reshape(-1, 3, 3)
    out[:, :3, 3] = raw[idx, 9:]
    out[:, 3, 3] = 1.0
    return out
