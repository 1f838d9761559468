"""External loads (GRF) as generalized forces: point forces at the centre of pressure
plus free torques on the named bodies, mapped through the Jacobian (τ = Jᵀ F + J_ωᵀ M).

OpenSim's ``ExternalForce`` interpolates its data with natural cubic splines
(``GCVSpline(3, ...)``, error variance 0) when a table has more than three rows;
points and forces given in ground are applied at that ground point at each time.
Forces or points expressed in a body frame are rotated with that body's pose.
"""
from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from ..io.errors import DataFileError
from ..io.external_loads import ExternalLoads
from ..model import Model

__all__ = ["ExternalLoadSplines", "external_generalized_forces", "check_u_is_qdot"]

_H = 1e-6  # central-difference step for the Jacobians (rad or m)


def check_u_is_qdot(model: Model, what: str) -> None:
    """Refuse models with Ball/Free joints (u is an angular velocity, not q̇), for which
    these finite-difference Jacobians in q would be wrong."""
    bad = [j for j in model.spec.joints if j.type in ("BallJoint", "FreeJoint")]
    if bad:
        j = bad[0]
        raise DataFileError(f"{what} supports joints whose speeds are coordinate "
                            f"derivatives (CustomJoint, PinJoint, ...); joint {j.name!r} "
                            f"is a {j.type}", j.source.file or model.spec.source_file,
                            j.source.line)


class ExternalLoadSplines:
    """Natural cubic splines of every ExternalForce's force, point and torque columns."""

    def __init__(self, loads: ExternalLoads, model: Model):
        self.loads = loads
        self.items = []
        t = loads.time
        for f in loads.forces:
            if f.applied_to_body not in model.body_names:
                raise DataFileError(f"ExternalForce {f.name!r}: applied_to_body "
                                    f"{f.applied_to_body!r} is not a body of model "
                                    f"'{model.name}'", loads.source, f.line)
            for frame in (f.force_expressed_in_body, f.point_expressed_in_body):
                if frame != "ground" and frame not in model.body_names:
                    raise DataFileError(f"ExternalForce {f.name!r}: frame {frame!r} is "
                                        f"not a body of model '{model.name}'",
                                        loads.source, f.line)
            blocks = {}
            for kind in ("force", "point", "torque"):
                data = loads._block(f.name, kind)
                if data is None:
                    blocks[kind] = None
                    continue
                bad = ~np.isfinite(data)
                if bad.any():
                    row = int(np.argwhere(bad)[0][0])
                    raise DataFileError(f"ExternalForce {f.name!r}: {kind} column has "
                                        f"NaN at time {t[row]:g} s",
                                        loads.datafile or loads.source)
                blocks[kind] = (CubicSpline(t, data, bc_type="natural") if len(t) > 3
                                else (lambda x, d=data[0]: np.broadcast_to(d, np.shape(x) + (3,))))
            self.items.append((f, blocks))
        self.time_span = (float(t[0]), float(t[-1]))

    def at(self, time: float) -> list[tuple]:
        """[(ExternalForce, force(3), point(3) or None, torque(3) or None)] at ``time``."""
        out = []
        for f, b in self.items:
            vals = [None if b[k] is None else np.asarray(b[k](time), dtype=float)
                    for k in ("force", "point", "torque")]
            out.append((f, *vals))
        return out


def _raw_transforms(model: Model, q: np.ndarray, buf: np.ndarray) -> np.ndarray:
    model._sys.body_transforms(q, buf)
    return buf


def external_generalized_forces(model: Model, q: np.ndarray, loads: list[tuple]
                                ) -> np.ndarray:
    """Generalized forces (n,) of ``loads`` (from :meth:`ExternalLoadSplines.at`) at
    pose ``q``: for each force, F·∂p/∂q with p the application point fixed in the
    applied body, plus M·ω_q with ω_q the body's angular velocity per unit q̇."""
    n = model.n_coordinates
    nb = model._sys.n_bodies
    buf = np.empty((nb, 12))
    X0 = _raw_transforms(model, q, buf).copy()

    def pose(raw, b):
        return raw[b, :9].reshape(3, 3), raw[b, 9:]

    terms = []  # (body index, point in body or None, force ground, torque ground)
    for f, force, point, torque in loads:
        b = model.body_index(f.applied_to_body)
        R, o = pose(X0, b)
        if f.force_expressed_in_body != "ground":
            Rf, _ = pose(X0, model.body_index(f.force_expressed_in_body))
            force = Rf @ force
            torque = None if torque is None else Rf @ torque
        if point is None:
            p_body = np.zeros(3)
        else:
            if f.point_expressed_in_body != "ground":
                Rp, op = pose(X0, model.body_index(f.point_expressed_in_body))
                point = Rp @ point + op
            p_body = R.T @ (point - o)
        terms.append((b, p_body, force, torque))
    tau = np.zeros(n)
    if not terms:
        return tau
    qp, qm = q.copy(), q.copy()
    Xp, Xm = np.empty_like(buf), np.empty_like(buf)
    for j in range(n):
        qp[j] += _H
        qm[j] -= _H
        _raw_transforms(model, qp, Xp)
        _raw_transforms(model, qm, Xm)
        qp[j] = qm[j] = q[j]
        for b, p_body, force, torque in terms:
            Rp_, op_ = pose(Xp, b)
            Rm_, om_ = pose(Xm, b)
            dp = ((Rp_ @ p_body + op_) - (Rm_ @ p_body + om_)) / (2 * _H)
            tau[j] += force @ dp
            if torque is not None:
                R, _ = pose(X0, b)
                W = ((Rp_ - Rm_) / (2 * _H)) @ R.T  # skew(ω_j)
                omega = np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]]) / 2
                tau[j] += torque @ omega
    return tau
