"""Fixed-step semi-explicit Euler simulation of a compiled model, one C++ call per step.

::

    from stsbio.integrator import Integrator, StepStatus
    integ = Integrator(model, state, dt=1e-3)
    integ.muscle_tension[:] = tensions          # (n_muscles,) N, along each muscle path
    integ.actuator_control[:] = controls        # (n_actuators,) force = control*optimal_force
    integ.generalized_force[:] = tau            # (n_coordinates,) extra mobility forces
    status = integ.step()                       # StepStatus.OK / NAN / BLOWUP
    integ.path_length, integ.lengthening_speed, integ.contact_force, integ.contact_point

The step (``shim/integrator.cpp``): ``u += h*udot(t, q, u; forces)``, ``q += h*N(q)*u``,
``t += h``.  ``state`` is advanced in place: ``state.q``/``state.u`` are the very arrays the
shim reads and writes, ``state.time`` is set after each step.  If the caller changes
``state.q``/``state.u`` between steps (a reset, say), the next step notices and starts from
the new values.

Forces in every step: gravity; the muscle tensions along their paths (straight lines through
the active path points, the geometry of :mod:`stsbio.paths`; muscles with
``applies_force=False`` get none); CoordinateLimitForce (OpenSim's form); CoordinateActuator
(control clamped to [min_control, max_control]); the contacts of ``model.contact_names``
(see :mod:`stsbio.compile`); ``generalized_force``.  Elements with ``applies_force=False``
apply nothing.

Constraints: a *locked* coordinate keeps u = 0 (Simbody ConstantSpeed constraints, so the
other coordinates feel its inertia as OpenSim's lock does) and its q is held at the value it
had when the integrator loaded the state.  A CoordinateCouplerConstraint acts through
Simbody's CoordinateCoupler (its multiplier) during the acceleration solve, and after each
update the dependent coordinate is prescribed from the independent one
(``q_dep = f(q_ind)``, ``u_dep = f'(q_ind) u_ind``), so the constraint holds exactly at every
step (no drift).  The integrator applies this to the state it is given, too.

Outputs (preallocated arrays, values of the CURRENT state, refreshed after every step):
``path_length``, ``lengthening_speed`` (n_muscles,); ``contact_force``, ``contact_point``
(n_contacts, 3; force on geometry a's body, ground frame); ``coordinate_limit_force``
(n_limit_forces,) generalized forces; ``time``.  On request: ``joint_reactions()``, the
loads in every joint under all of the step's forces (rows in ``joint_names`` order).

Failures never raise: a step that produces non-finite q/u returns ``StepStatus.NAN``; a speed
``|u| > max_speed`` or a contact penetration deeper than
``min(penetration_fraction * radius, max_penetration)`` (radius: the pair's smallest sphere or
capsule radius) returns ``StepStatus.BLOWUP``; ``status_message`` says which coordinate or contact and when.
After a non-OK step the state (and the outputs) are those of the last good step.  Bad
constructor arguments raise ``ValueError``/``TypeError``.
"""
from __future__ import annotations

import enum
import math
from typing import Optional

import numpy as np

from .model import Model, State, check_state

__all__ = ["Integrator", "StepStatus"]


class StepStatus(enum.IntEnum):
    OK = 0
    NAN = 1
    BLOWUP = 2


_STATUS = (StepStatus.OK, StepStatus.NAN, StepStatus.BLOWUP)


class _InPlace:
    """A preallocated array attribute: assignment copies into it (``integ.x = v`` works like
    ``integ.x[:] = v``), so the shim keeps reading the same memory."""

    def __set_name__(self, owner, name):
        self.attr = "_" + name

    def __get__(self, obj, objtype=None):
        if obj is None:
            return self
        return getattr(obj, self.attr)

    def __set__(self, obj, value):
        a = getattr(obj, self.attr)
        a[...] = np.broadcast_to(np.asarray(value, dtype=float), a.shape)


class _Output(_InPlace):
    """A preallocated output array (read-only attribute; the array itself is written by the
    shim after every step)."""

    def __set__(self, obj, value):
        raise AttributeError(f"{self.attr[1:]} is an output of the integrator")


class Integrator:
    """Fixed-step semi-explicit Euler integrator of ``model`` advancing ``state`` in place.

    Parameters
    ----------
    model, state : the compiled :class:`~stsbio.model.Model` and one of its States.
    dt : step, s (default 1 ms).
    max_speed : |u| bound (rad/s or m/s) beyond which a step is a BLOWUP (default 1e3).
    max_penetration : contact penetration bound, m (default 0.05).
    penetration_fraction : the bound of a pair is ``min(max_penetration,
        penetration_fraction * radius)`` with its smaller sphere/capsule radius (default 3:
        the sphere's center two radii beyond the other surface, clearly a model falling
        through it; soft small spheres legitimately sink deeper than their radius: the Moco
        walk's first frame has 2D_gait's 1.5 cm toe sphere 2.2 cm into the floor).
    """

    muscle_tension = _InPlace()
    actuator_control = _InPlace()
    generalized_force = _InPlace()
    path_length = _Output()
    lengthening_speed = _Output()
    contact_force = _Output()
    contact_point = _Output()
    coordinate_limit_force = _Output()

    def __init__(self, model: Model, state: State, dt: float = 1e-3, *,
                 max_speed: float = 1e3, max_penetration: float = 0.05,
                 penetration_fraction: float = 3.0):
        check_state(model, state)
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        if not (max_speed > 0 and max_penetration > 0 and penetration_fraction > 0):
            raise ValueError("max_speed, max_penetration and penetration_fraction must be > 0")
        from .native import shim
        _shim = shim()

        self.model = model
        self.state = state
        nm, na, nc = model.n_muscles, len(model.actuator_names), len(model.contact_names)
        n = model.n_coordinates
        self._muscle_tension = np.zeros(nm)
        self._actuator_control = np.zeros(na)
        self._generalized_force = np.zeros(n)
        self._path_length = np.zeros(nm)
        self._lengthening_speed = np.zeros(nm)
        self._contact_force = np.zeros((nc, 3))
        self._contact_point = np.zeros((nc, 3))
        self._coordinate_limit_force = np.zeros(len(model.limit_force_names))
        self._c = _shim.Stepper(model._sys, dt, state.q, state.u, self._muscle_tension,
                                self._actuator_control, self._generalized_force,
                                self._path_length, self._lengthening_speed, self._contact_force,
                                self._contact_point, self._coordinate_limit_force,
                                float(state.time), float(max_speed), float(max_penetration),
                                float(penetration_fraction),
                                list(model.coordinate_names), list(model.contact_names))
        self.dt = dt
        self.status_message = ""
        #: joint names, in the row order of :meth:`joint_reactions` (``model._joint_body``)
        self.joint_names = list(model._joint_body)
        self._reaction_rows = np.array([model._joint_body[j] - 1 for j in self.joint_names],
                                       dtype=np.intp)
        self._reaction_raw = np.zeros((model._sys.n_bodies - 1, 6))

    @property
    def time(self) -> float:
        return self._c.time

    def step(self) -> StepStatus:
        """One step; returns its :class:`StepStatus` (the state is left at the last good
        step when it is not OK)."""
        st = self._c.step(self.state.time)
        self.state.time = self._c.time
        self.status_message = self._c.message if st else ""
        return _STATUS[st]

    def step_n(self, n: int) -> StepStatus:
        """``n`` steps with constant inputs (stops at the first non-OK step)."""
        st = self._c.step_n(int(n), self.state.time)
        self.state.time = self._c.time
        self.status_message = self._c.message if st else ""
        return _STATUS[st]

    def refresh(self) -> None:
        """Re-evaluate the outputs for the state as it is now (the integrator does this by
        itself before a step when it sees q/u changed)."""
        self._c.refresh(self.state.time)

    def joint_reactions(self, out: Optional[np.ndarray] = None) -> np.ndarray:
        """Joint reaction loads at the current state, ``(len(joint_names), 6)`` rows
        ``[moment(3), force(3)]``: the load each joint's parent applies to its child body
        at the origin of the joint's child frame, expressed in ground (OpenSim's
        ``Joint.calcReactionOnChildExpressedInGround``), in N·m and N.

        The accelerations and loads are those of every force the next :meth:`step` applies
        from this state: gravity, ``muscle_tension`` along the paths, contacts, coordinate
        limit forces, actuators (``actuator_control``), ``generalized_force``, and the
        constraint forces of locks and couplers.  Mobility forces act inside their joints,
        so they are part of that joint's load.  Inside :func:`stsbio.simulation.simulate`,
        after a step, ``muscle_tension`` still holds the tensions of the step just taken.

        Costs about one step's dynamics (it realizes accelerations); ``step()`` is not
        slowed by it.  Rows are NaN when the state or an input is not finite.
        ``out``: an optional C-contiguous float64 array of that shape to write into.
        """
        self._c.joint_reactions(self.state.time, self._reaction_raw)
        shape = (len(self.joint_names), 6)
        if out is None:
            return self._reaction_raw[self._reaction_rows]
        if not (isinstance(out, np.ndarray) and out.shape == shape and out.dtype == np.float64):
            raise ValueError(f"joint_reactions: out must be a float64 array of shape {shape}")
        np.take(self._reaction_raw, self._reaction_rows, axis=0, out=out)
        return out

    def __repr__(self) -> str:
        return (f"<stsbio Integrator dt={self.dt:g} t={self.time:g} of '{self.model.name}': "
                f"{self.model.n_muscles} muscles, {len(self.model.actuator_names)} actuators, "
                f"{len(self.model.contact_names)} contacts>")
