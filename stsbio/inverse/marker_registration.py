"""Place markers on a model from a known motion: marker registration.

When a model comes without a marker set (OpenCap's generic LaiArnold model) but a
motion of it is known for some frames (a reference IK result), each marker's location
in each candidate body's frame is the mean of ``R_kᵀ (m_k − o_k)`` over those frames;
the body where that location stays most constant (smallest RMS spread) carries the
marker.  The markers can then drive :func:`stsbio.inverse.inverse_kinematics` on every
other frame.  Segment-length differences between the model and the subject end up in
the spread (reported per marker).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..compile import compile_model
from ..io.trc import MarkerTable
from ..kinematics import body_transforms
from ..model import Model
from ..spec import MarkerSpec

__all__ = ["RegisteredMarker", "register_markers", "model_with_markers", "side_of"]


@dataclass(frozen=True)
class RegisteredMarker:
    name: str
    body: str
    location: tuple[float, float, float]
    spread: float          # m, RMS distance of the per-frame locations from the mean
    second_body: str = ""  # the runner-up, and its spread
    second_spread: float = np.inf


def side_of(name: str) -> str:
    """'r', 'l' or '' from a name's side prefix or suffix (``r_knee``, ``L.ASIS``,
    ``R_HJC``, ``tibia_r``)."""
    low = name.lower()
    for side in ("r", "l"):
        if low.startswith((side + "_", side + ".")) or low.endswith(("_" + side, "." + side)):
            return side
    return ""


def register_markers(model: Model, markers: MarkerTable, q: np.ndarray, *,
                     exclude_bodies: tuple[str, ...] = (),
                     same_side: bool = True) -> list[RegisteredMarker]:
    """Markers of ``markers`` (all frames, any unit) registered on ``model`` moving as
    ``q`` (one row per frame of ``markers``, rad/m, ``model.coordinate_names`` order).
    Frames where a marker is NaN are left out for that marker.  ``same_side`` keeps a
    right marker (``r_``/``R_``/``R.`` prefix) off left bodies (``_l``) and vice versa."""
    table = markers.in_meters()
    q = np.asarray(q, dtype=float)
    if q.shape != (len(table.time), model.n_coordinates):
        raise ValueError(f"q needs shape ({len(table.time)}, {model.n_coordinates}), "
                         f"got {q.shape}")
    bodies = [b for b in model.body_names if b not in exclude_bodies]
    idx = [model.body_names.index(b) for b in bodies]
    state = model.make_state()
    X = np.empty((len(q), len(bodies), 4, 4))
    for k in range(len(q)):
        state.q = q[k]
        state.satisfy_couplers()
        X[k] = body_transforms(model, state)[idx]
    R, o = X[:, :, :3, :3], X[:, :, :3, 3]
    out = []
    for j, name in enumerate(table.names):
        m = table.xyz[:, j, :]
        ok = np.isfinite(m).all(axis=1)
        if ok.sum() < 1:
            continue
        # local[k, b] = R[k, b]^T (m[k] - o[k, b])
        local = np.einsum("kbji,kbj->kbi", R[ok], m[ok][:, None, :] - o[ok])
        mean = local.mean(axis=0)
        spread = np.sqrt(((local - mean) ** 2).sum(axis=2).mean(axis=0))
        side = side_of(name) if same_side else ""
        if side:
            other = "l" if side == "r" else "r"
            spread = np.where([side_of(b) == other for b in bodies], np.inf, spread)
        order = np.argsort(spread)
        best, second = order[0], order[1] if len(order) > 1 else order[0]
        out.append(RegisteredMarker(name, bodies[best], tuple(float(v) for v in mean[best]),
                                    float(spread[best]), bodies[second],
                                    float(spread[second])))
    return out


def model_with_markers(model: Model, registered: list[RegisteredMarker]) -> Model:
    """A new compiled model: ``model``'s spec with its markers replaced."""
    spec = replace(model.spec, markers=[MarkerSpec(r.name, r.body, r.location)
                                        for r in registered])
    return compile_model(spec)
