"""A ReflexController wired to a compiled model: the ``controls`` callable of ``simulate``.

``ReflexControls(model, controller)(t, view)`` reads the sensors at ``t`` (muscle L, V, F
from :mod:`.muscle_sensors`; coordinate values and speeds of ``layout.dof_names``), runs
``controller.update`` and returns the muscle excitations in ``model.muscle_names`` order;
the motor torques go to the model's CoordinateActuators on ``layout.motor_dofs`` (control =
torque / optimal_force, clipped to the actuator's control range).

The controller's muscles must be the model's muscles (any order); its dofs must be model
coordinates; every motor dof needs one CoordinateActuator.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from ..model import Model
from ..spec import CoordinateActuatorSpec
from .muscle_sensors import muscle_sensors
from .reflex_controller import ReflexController

__all__ = ["ReflexControls", "motor_actuators"]


def motor_actuators(model: Model, motor_dofs) -> list[CoordinateActuatorSpec]:
    """The CoordinateActuator of each motor dof (in ``motor_dofs`` order)."""
    by_coord = {}
    for f in model.spec.forces:
        if isinstance(f, CoordinateActuatorSpec) and f.applies_force:
            by_coord.setdefault(f.coordinate, f)
    missing = [d for d in motor_dofs if d not in by_coord]
    if missing:
        raise ValueError(f"model '{model.name}' has no CoordinateActuator on {missing} "
                         "(the controller's motor dofs)")
    return [by_coord[d] for d in motor_dofs]


class ReflexControls:
    """Callable ``(t, view) -> excitations`` driving ``model`` with ``controller``."""

    def __init__(self, model: Model, controller: ReflexController):
        lay = controller.layout
        names = list(model.muscle_names)
        unknown = [m for m in lay.muscles if m not in names]
        if unknown or len(lay.muscles) != len(names):
            raise ValueError(f"controller muscles {unknown or list(lay.muscles)} do not match "
                             f"model '{model.name}' muscles {names}")
        self.controller = controller
        self._to_layout = np.array([names.index(m) for m in lay.muscles], dtype=np.intp)
        self._to_model = np.argsort(self._to_layout)
        self._identity = bool(np.array_equal(self._to_model, np.arange(len(names))))
        coords = list(model.coordinate_names)
        bad = [d for d in lay.dof_names if d not in coords]
        if bad:
            raise ValueError(f"controller dofs {bad} are not coordinates of '{model.name}'")
        self._dof = np.array([coords.index(d) for d in lay.dof_names], dtype=np.intp)
        acts = motor_actuators(model, lay.motor_dofs)
        self._act_index = np.array([list(model.actuator_names).index(a.name) for a in acts],
                                   dtype=int)
        self._act_scale = np.array([1.0 / a.optimal_force for a in acts])
        self._act_lo = np.array([a.min_control for a in acts])
        self._act_hi = np.array([a.max_control for a in acts])
        self._sens = np.empty((3, model.n_muscles))
        self._P: Optional[np.ndarray] = None
        self._motors = None
        self.motor_torque = np.zeros(len(acts))

    def reset(self) -> None:
        self.controller.reset()
        self._P = None
        self._motors = None

    def __call__(self, t: float, view) -> np.ndarray:
        if self._P is None:
            from ..simulation.kernels import pack_parameters
            self._P = pack_parameters(view.params)
        s = muscle_sensors(self._P, view.muscle_state, view.path_length,
                           view.lengthening_speed, self._sens)
        motors = self._motors
        if motors is None or motors[4] is not view.actuator_control:
            motors = self._motors = (self._act_index, self._act_scale, self._act_lo,
                                     self._act_hi, view.actuator_control)
        e, tau = self.controller.update_gathered(t, s, self._to_layout, view.q, view.u,
                                                 self._dof, motors)
        if tau.size:
            self.motor_torque = tau
        return e if self._identity else e[self._to_model]

