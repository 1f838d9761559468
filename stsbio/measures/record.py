"""What measures read: one simulation's channels as arrays over time (a MeasureInput).

Built once per evaluation from the :class:`~stsbio.simulation.SimulationResult` (every
measure then works on whole arrays; nothing runs per step in Python).  Sampled channels:

* ``t`` (k,), ``q`` / ``u`` (k, n) in ``model.coordinate_names`` order;
* muscles (k, m): ``excitation``, ``activation``, ``fiber_length`` (m), ``fiber_velocity``
  (m/s, the time derivative of the recorded fiber length), ``force`` (tendon force, N),
  ``active_fiber_force`` (N along the fiber, computed on demand);
* ``motor_torque`` (k, n_motors) of the model's CoordinateActuators (control × optimal
  force); ``grf`` (k, 3): the sum of the foot–floor contact forces (``ground_*`` pairs);
  ``contact`` {pair name: (k, 3)} of every pair (``seat``, ``armrest_r``, ...);
  ``contact_detail`` {"pair.geometry_a.geometry_b": (k, 3)} of every geometry pair;
* ``com`` (k, 3) and ``pelvis_height`` (k,) (the pelvis mass centre's height), computed on
  demand;
* ``joint_load`` {joint: (j, 6)} and ``joint_load_t`` (j,): reaction loads sampled during
  the simulation when a measure asked for them (:class:`JointLoadSampler`).

``duration`` is the planned simulated time; ``end_time`` the time actually reached (less when
the run terminated or failed early), ``status`` the simulation status string.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Optional

import numpy as np

from ..simulation.trajectory import sample_rows

__all__ = ["MeasureInput", "GRAVITY", "KINEMATICS_INTERVAL"]

GRAVITY = 9.80665
#: s between the samples of kinematics computed per row (pelvis height); linear in between
KINEMATICS_INTERVAL = 0.005



def contact_selected(name: str, pairs, exclude_env=()) -> bool:
    """Whether contact ``"pair.geometry_a.geometry_b"`` belongs to one of ``pairs`` and its
    environment geometry (``geometry_b``) is not in ``exclude_env``."""
    parts = name.split(".")
    return parts[0] in pairs and (len(parts) < 3 or parts[2] not in exclude_env)


@dataclass
class MeasureInput:
    model: object
    t: np.ndarray
    q: np.ndarray
    u: np.ndarray
    excitation: np.ndarray
    activation: np.ndarray
    fiber_length: np.ndarray
    force: np.ndarray
    motor_torque: np.ndarray
    contact: dict
    duration: float
    status: str
    joint_load: dict = field(default_factory=dict)
    joint_load_t: np.ndarray = field(default_factory=lambda: np.zeros(0))
    contact_detail: dict = field(default_factory=dict)

    # ------------------------------------------------------------------ building
    @classmethod
    def from_result(cls, model, result, duration: float, joint_load=None,
                    joint_load_t=None) -> "MeasureInput":
        tr = result.trajectory
        mus = list(model.muscle_names)
        acts = list(getattr(model, "actuator_names", ()))
        optimal = _actuator_optimal_force(model)
        contact, detail = {}, {}
        for name in getattr(model, "contact_names", ()):
            pair = name.split(".", 1)[0]
            f = detail[name] = tr.get([f"{name}.force_{x}" for x in "xyz"])
            contact[pair] = contact[pair] + f if pair in contact else f
        return cls(
            model=model, t=tr.time.copy(), q=tr.get(model.coordinate_names),
            u=tr.get([c + ".speed" for c in model.coordinate_names]),
            excitation=tr.get([m + ".excitation" for m in mus]),
            activation=tr.get([m + ".activation" for m in mus]),
            fiber_length=tr.get([m + ".fiber_length" for m in mus]),
            force=tr.get([m + ".tendon_force" for m in mus]),
            motor_torque=(tr.get([a + ".control" for a in acts]) * optimal
                          if acts else np.zeros((len(tr), 0))),
            contact=contact, duration=float(duration), status=str(result.status),
            joint_load=dict(joint_load or {}),
            joint_load_t=np.asarray(joint_load_t if joint_load_t is not None else []),
            contact_detail=detail)

    # ------------------------------------------------------------------ derived
    @property
    def end_time(self) -> float:
        return float(self.t[-1]) if self.t.size else 0.0

    @cached_property
    def body_mass(self) -> float:
        return float(sum(b.mass for b in self.model.spec.bodies))

    @property
    def body_weight(self) -> float:
        return self.body_mass * GRAVITY

    @cached_property
    def fiber_velocity(self) -> np.ndarray:
        if self.t.size < 2:
            return np.zeros_like(self.fiber_length)
        return np.gradient(self.fiber_length, self.t, axis=0)

    @cached_property
    def active_fiber_force(self) -> np.ndarray:
        """(k, m): each fiber's active force F_max a f_L f_V, N along the fiber (SCONE's
        ``GetActiveFiberForce``), as the simulation's DeGrooteFregly2016 muscles balanced it:
        the recorded tendon force over cos(pennation) less the passive fiber force, the
        fiber damping included for rigid tendons only (the compliant-tendon kernel has none).
        No fiber velocity is differentiated for a compliant tendon, so it holds at every
        sample, also where a f_L f_V from the differentiated velocity lags a fast tendon."""
        from ..muscles import MuscleParameters, calc_fiber_force
        p = MuscleParameters.from_muscles(self.model.spec.muscles())
        lm = self.fiber_length
        cos = np.sqrt(np.maximum(lm * lm - p.square_fiber_width, 0.0)) / lm
        vmn = np.where(p.ignore_tendon_compliance,
                       self.fiber_velocity / p.max_contraction_velocity_mps, 0.0)
        _, passive, _ = calc_fiber_force(p, 0.0, lm / p.optimal_fiber_length, vmn)
        return self.force / cos - passive

    @cached_property
    def grf(self) -> np.ndarray:
        out = np.zeros((self.t.size, 3))
        for pair, f in self.contact.items():
            if pair.startswith("ground"):
                out += f
        return out

    @cached_property
    def com(self) -> np.ndarray:
        out = np.full((self.t.size, 3), np.nan)
        c = np.empty(3)
        sys_ = self.model._sys
        for i in range(self.t.size):
            if np.isfinite(self.q[i]).all():
                sys_.center_of_mass(np.ascontiguousarray(self.q[i]), c)
                out[i] = c
        return out

    @cached_property
    def pelvis_height(self) -> np.ndarray:
        """Height (m) of the pelvis mass centre (the root body when there is no 'pelvis'),
        computed every :data:`KINEMATICS_INTERVAL` s and linearly interpolated between."""
        m = self.model
        names = [b.name for b in m.spec.bodies]
        body = "pelvis" if "pelvis" in names else names[0]
        mc = np.ascontiguousarray(np.reshape(m.spec.body(body).mass_center, (1, 3)),
                                  dtype=float)
        idx = np.array([m.body_index(body)], dtype=np.int32)
        rows = sample_rows(self.t, KINEMATICS_INTERVAL)
        h = np.full(rows.size, np.nan)
        p = np.empty((1, 3))
        for j, i in enumerate(rows):
            if np.isfinite(self.q[i]).all():
                m._sys.station_positions(np.ascontiguousarray(self.q[i]), idx, mc, p)
                h[j] = p[0, 1]
        if rows.size == self.t.size:
            return h
        ok = np.isfinite(h)
        if not ok.any():
            return np.full(self.t.size, np.nan)
        out = np.interp(self.t, self.t[rows[ok]], h[ok])
        out[self.t > self.t[rows[ok]][-1]] = np.nan if not ok[-1] else out[-1]
        return out

    def coordinate(self, name: str) -> np.ndarray:
        return self.q[:, list(self.model.coordinate_names).index(name)]

    def window(self, start: float, stop: float) -> np.ndarray:
        """Boolean mask of the samples with start <= t <= stop."""
        return (self.t >= start - 1e-12) & (self.t <= stop + 1e-12)


def _actuator_optimal_force(model) -> np.ndarray:
    from ..spec import CoordinateActuatorSpec
    by_name = {f.name: f for f in model.spec.forces if isinstance(f, CoordinateActuatorSpec)}
    return np.array([by_name[a].optimal_force if a in by_name else 1.0
                     for a in getattr(model, "actuator_names", ())])
