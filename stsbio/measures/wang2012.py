"""Wang et al. (2012) muscle metabolic energy, as SCONE's Wang2012 effort measure.

Per muscle (u excitation, a activation, l̃ = fiber length / l_opt, v fiber velocity in m/s,
negative when shortening, F muscle force in N, m muscle mass, λ slow-twitch fraction)::

    activation heat    Ȧ = m [40 λ sin(πu/2) + 133 (1 − λ)(1 − cos(πu/2))]
    maintenance heat   Ṁ = m g(l̃) [74 λ sin(πa/2) + 111 (1 − λ)(1 − cos(πa/2))]
                        g = 0.5 (l̃ < 0.5), l̃ (l̃ < 1), 3 − 2 l̃ (l̃ < 1.5), 0 otherwise
    shortening heat    Ṡ = 0.25 F (−v)   when v < 0, else 0
    mechanical work    Ẇ = F (−v)        when v < 0, else 0

with m = F_max / σ · ρ · l_opt (σ = 0.25 MPa specific tension, ρ = 1059.7 kg/m³).  The
whole-body rate adds the basal rate 1.51 W/kg · body mass.  F is the muscle's force along
its tendon (SCONE's muscle force).  The mechanical work term's force is ``work_force``:

* ``"tendon"`` (the default): the same tendon force F, as every stsbio objective has
  been optimized with (changing it would change every recorded fitness);
* ``"active"``: the fibers' active force F_max a f_L f_V (SCONE's ``GetActiveFiberForce``,
  :attr:`MeasureInput.active_fiber_force`), as SCONE's Wang2012 has it, leaving out the
  passive fiber force: ``max(0, −F_active v)``.  The study's Table 3 measures with it, as
  the thesis's SCONE did.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .base import Measure, _trapezoid

__all__ = ["Wang2012", "wang2012_rates", "muscle_mass", "SPECIFIC_TENSION", "MUSCLE_DENSITY",
           "BASAL_RATE", "WORK_FORCES"]

SPECIFIC_TENSION = 0.25e6   # Pa
MUSCLE_DENSITY = 1059.7     # kg/m^3
BASAL_RATE = 1.51           # W/kg
#: the forces the mechanical work term can use (the module docstring)
WORK_FORCES = ("tendon", "active")


def muscle_mass(max_isometric_force, optimal_fiber_length) -> np.ndarray:
    """Muscle mass (kg) from F_max (N) and l_opt (m)."""
    return (np.asarray(max_isometric_force, float) / SPECIFIC_TENSION * MUSCLE_DENSITY
            * np.asarray(optimal_fiber_length, float))


def wang2012_rates(excitation, activation, norm_fiber_length, fiber_velocity, force,
                   mass, slow_twitch=0.5, work_force=None) -> dict[str, np.ndarray]:
    """The four heat/work rates (W), arrays broadcast over (time, muscle); ``work_force``
    (N) is the force of the work term, ``force`` when None."""
    u = np.clip(excitation, 0.0, 1.0)
    a = np.clip(activation, 0.0, 1.0)
    lam = np.asarray(slow_twitch, float)
    ln = np.asarray(norm_fiber_length, float)
    g = np.where(ln < 0.5, 0.5, np.where(ln < 1.0, ln, np.where(ln < 1.5, 3.0 - 2.0 * ln,
                                                                 0.0)))
    h = np.pi / 2
    act = mass * (40.0 * lam * np.sin(h * u) + 133.0 * (1 - lam) * (1 - np.cos(h * u)))
    main = mass * g * (74.0 * lam * np.sin(h * a) + 111.0 * (1 - lam) * (1 - np.cos(h * a)))
    short = np.where(fiber_velocity < 0, -0.25 * force * fiber_velocity, 0.0)
    fw = force if work_force is None else np.maximum(work_force, 0.0)
    work = np.where(fiber_velocity < 0, -fw * fiber_velocity, 0.0)
    return {"activation": act, "maintenance": main, "shortening": short, "work": work}


@dataclass
class Wang2012(Measure):
    """Metabolic energy (J) over [start_time, stop_time] (basal included unless
    ``include_basal`` is false); ``per_kg`` divides by the body mass; ``work_force``
    ``"tendon"`` or ``"active"`` (SCONE's), the module docstring."""

    slow_twitch: float = 0.5
    include_basal: bool = True
    per_kg: bool = False
    work_force: str = "tendon"

    kind = "Wang2012"
    effort = True

    def __post_init__(self):
        super().__post_init__()
        if self.work_force not in WORK_FORCES:
            raise ValueError(f"measure {self.name!r}: work_force {self.work_force!r}: "
                             f"expected one of {WORK_FORCES}")

    def _rates(self, rec):
        w = self._window(rec)
        mus = rec.model.spec.muscles()
        mass = muscle_mass([mm.max_isometric_force for mm in mus],
                           [mm.optimal_fiber_length for mm in mus])
        lopt = np.array([mm.optimal_fiber_length for mm in mus])
        return rec.t[w], wang2012_rates(rec.excitation[w], rec.activation[w],
                                        rec.fiber_length[w] / lopt, rec.fiber_velocity[w],
                                        rec.force[w], mass, self.slow_twitch,
                                        rec.active_fiber_force[w]
                                        if self.work_force == "active" else None)

    def _basal(self, rec, t) -> float:
        return (BASAL_RATE * rec.body_mass * (t[-1] - t[0])
                if self.include_basal and t.size > 1 else 0.0)

    def breakdown(self, rec) -> dict[str, float]:
        """Energy (J) of each term and the total, over the window."""
        t, rates = self._rates(rec)
        out = {k: _integral(t, r.sum(axis=1)) for k, r in rates.items()}
        out["basal"] = self._basal(rec, t)
        out["total"] = sum(out.values())
        return out

    def per_muscle(self, rec) -> tuple:
        """``(energies, basal)``: each muscle's energy (J, the model's muscle order; its four
        terms summed) over the window, and the basal energy; they sum to the total."""
        t, rates = self._rates(rec)
        heat = sum(rates.values())
        return (np.array([_integral(t, heat[:, j]) for j in range(heat.shape[1])]),
                self._basal(rec, t))

    def value(self, rec) -> float:
        e = self.breakdown(rec)["total"]
        return e / rec.body_mass if self.per_kg else e


def _integral(t: np.ndarray, y: np.ndarray) -> float:
    return float(_trapezoid(y, t)) if t.size > 1 else 0.0
