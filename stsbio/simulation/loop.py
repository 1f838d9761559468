"""The fixed-step forward simulation loop: muscles in Python, everything else in the shim.

Each step, at time t (state q, u; muscle states a, F̃_T)::

    e = controls(t, view)                         # excitations (n_muscles,)
    kernel: a (ignore_activation_dynamics: a = e) -> DeGrooteFregly2016 MTU force from
            (a, path_length, lengthening_speed[, F̃_T]) -> integ.muscle_tension;
            the row of t is recorded; a, F̃_T advance by explicit Euler
    integ.step()                                  # contact, limits, dynamics: t -> t + dt
    terminate(t + dt, view)

The kernel is one compiled call per step (:mod:`stsbio.simulation.kernels`; numba when
installed, else numpy).  Activation follows OpenSim's DeGrooteFregly2016 first-order form;
compliant tendons integrate the normalized tendon force (OpenSim's explicit
form, by linearly implicit Euler so that stiff tendons stay stable at 1 ms; see
:mod:`stsbio.simulation.kernels`), starting from muscle-tendon equilibrium as OpenSim's
``equilibrateMuscles``.
Muscle activations start at the excitation of t0 unless ``initial_activation`` says
otherwise (what :func:`tests.opensim_oracle.simulate` does on the OpenSim side).

A step that ends in NaN or a blow-up (:class:`~stsbio.integrator.StepStatus`), or a muscle
force that is not finite, stops the loop: the result's ``status`` says which, its
``message`` says where, and its trajectory holds every recorded row up to the last good
state.  The loop never runs past ``duration``.
"""
from __future__ import annotations

import enum
import math
import sys
import time as _time
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, Optional, Union

import numpy as np

from ..model import Model, State, check_state
from . import kernels
from .trajectory import Trajectory, channel_names, rows_needed

__all__ = ["simulate", "SimulationResult", "SimulationStatus", "SimulationView",
           "MUSCLE_MODELS"]

MUSCLE_MODELS = ("DeGrooteFregly2016", "DeGrooteFregly2016RigidTendon")


class SimulationStatus(str, enum.Enum):
    """How a simulation ended."""

    COMPLETED = "completed"    # reached the requested duration
    TERMINATED = "terminated"  # the terminate callback asked to stop
    NAN = "nan"                # a NaN in the state or in a muscle force
    BLOWUP = "blowup"          # the integrator saw the state run away

    def __str__(self) -> str:
        return self.value


#: the statuses of a run that ended as asked (not by a numerical failure)
ENDED_ON_PURPOSE = (SimulationStatus.COMPLETED, SimulationStatus.TERMINATED)


@dataclass
class SimulationResult:
    """What :func:`simulate` returns."""

    trajectory: Trajectory
    status: SimulationStatus
    message: str
    wall_time: float  # s, the whole call (setup, loop, finishing)
    steps: int = 0  # steps taken
    loop_time: float = 0.0  # s, the step loop alone
    final_activation: np.ndarray = field(default_factory=lambda: np.zeros(0))
    final_norm_tendon_force: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def ok(self) -> bool:
        """True when the run completed or was terminated on purpose."""
        return self.status in ENDED_ON_PURPOSE


class SimulationView:
    """What ``controls`` and ``terminate`` callbacks see: live views, not copies.

    ``q``, ``u`` (the state), ``path_length``, ``lengthening_speed`` (per muscle, for the
    current state), ``activation``, ``norm_tendon_force`` (muscle states; both rows of the
    ``(2, n_muscles)`` array ``muscle_state``), ``excitation``
    (the last one applied), ``muscle_tension`` (last step's), ``contact_force``,
    ``contact_point``; ``actuator_control`` and ``generalized_force`` are the integrator's
    input buffers, which a controller may write.  ``time`` is the current time, ``model``,
    ``state``, ``params`` (:class:`~stsbio.muscles.MuscleParameters`) and ``integrator``
    are there too.  Do not keep references to it beyond the call: the arrays change.
    """

    __slots__ = ("model", "state", "integrator", "params", "time", "q", "u", "path_length",
                 "lengthening_speed", "activation", "norm_tendon_force", "muscle_state",
                 "excitation", "muscle_tension", "contact_force", "contact_point", "actuator_control",
                 "generalized_force")

    def fiber_length(self) -> np.ndarray:
        """Fiber lengths (m) of the current state (computed on call)."""
        from ..muscles import calc_muscle_dynamics
        return calc_muscle_dynamics(self.params, self.activation, self.path_length,
                                    self.lengthening_speed,
                                    self.norm_tendon_force).fiber_length


def _excitation_source(controls, model: Model):
    """(callable or None, constant array or None)."""
    m = model.n_muscles
    if controls is None:
        return None, np.zeros(m)
    if callable(controls):
        return controls, None
    if isinstance(controls, Mapping):
        unknown = set(controls) - set(model.muscle_names)
        if unknown:
            raise ValueError(f"controls name muscles the model does not have: "
                             f"{sorted(unknown)}")
        return None, np.array([float(controls.get(n, 0.0)) for n in model.muscle_names])
    e = np.asarray(controls, dtype=float)
    if e.ndim == 0:
        e = np.full(m, float(e))
    if e.shape != (m,):
        raise ValueError(f"controls: expected a callable, a number or {m} excitations "
                         f"(model.muscle_names order), got shape {e.shape}")
    if not np.isfinite(e).all():
        raise ValueError("controls: excitations must be finite")
    return None, np.ascontiguousarray(e)


def _check_excitation(e, m: int, t: float) -> np.ndarray:
    e = np.ascontiguousarray(e, dtype=float)
    if e.shape != (m,):
        raise ValueError(f"controls(t={t:g}) returned shape {e.shape}, expected ({m},) "
                         "(model.muscle_names order)")
    return e


def _muscle_parameters(model: Model, muscle_model: str):
    from ..muscles import MuscleParameters
    if muscle_model not in MUSCLE_MODELS:
        raise ValueError(f"muscle_model {muscle_model!r}: expected one of {MUSCLE_MODELS}")
    muscles = model.spec.muscles()
    params = MuscleParameters.from_muscles(muscles)
    if muscle_model == "DeGrooteFregly2016RigidTendon" and not params.all_rigid:
        import copy
        rigid = [copy.copy(m) for m in muscles]
        for mm in rigid:
            mm.ignore_tendon_compliance = True
        params = MuscleParameters.from_muscles(rigid)
    applies = np.array([bool(m.applies_force) for m in muscles], dtype=float)
    return params, kernels.pack_parameters(params, applies)


def _initial_activation(initial_activation, e0: np.ndarray, model: Model) -> np.ndarray:
    if initial_activation is None:
        return e0.copy()
    if isinstance(initial_activation, Mapping):
        out = e0.copy()
        for k, v in initial_activation.items():
            out[model.muscle_names.index(k)] = float(v)
        return out
    a = np.asarray(initial_activation, dtype=float)
    a = np.full(model.n_muscles, float(a)) if a.ndim == 0 else a.copy()
    if a.shape != (model.n_muscles,):
        raise ValueError(f"initial_activation: expected {model.n_muscles} values, "
                         f"got shape {a.shape}")
    return a


class _Progress:
    """A one-line stderr progress bar, shown once a run has taken more than a second."""

    def __init__(self, t0: float, t1: float, stream=None):
        self.t0, self.t1 = t0, t1
        self.stream = stream or sys.stderr
        self.start = _time.perf_counter()
        self.shown = False
        self.last = 0.0

    def __call__(self, t: float, done: bool = False) -> None:
        now = _time.perf_counter()
        el = now - self.start
        if not done and (el < 1.0 or now - self.last < 0.25):
            return
        if done and not self.shown:
            return
        self.last = now
        frac = 1.0 if self.t1 <= self.t0 else min(1.0, (t - self.t0) / (self.t1 - self.t0))
        bar = "#" * int(30 * frac)
        self.stream.write(f"\rsimulate [{bar:<30}] {100 * frac:5.1f}%  t={t:.3f}/"
                          f"{self.t1:.3f} s  {el:.1f} s" + ("\n" if done else ""))
        self.stream.flush()
        self.shown = True


def simulate(model: Model, state: State, duration: float, *, dt: float = 1e-3,
             controls: Union[None, float, np.ndarray, Mapping, Callable] = None,
             muscle_model: str = "DeGrooteFregly2016",
             terminate: Optional[Callable[[float, SimulationView], Any]] = None,
             record_every: int = 1, progress: Union[bool, Callable] = False,
             initial_activation=None, name: Optional[str] = None,
             integrator_options: Optional[Mapping[str, Any]] = None) -> SimulationResult:
    """Simulate ``model`` from ``state`` for ``duration`` seconds with a fixed step ``dt``.

    ``state`` is advanced in place.  ``controls``: ``None`` (all excitations 0), a number
    or an ``(n_muscles,)`` array of constant excitations, a dict muscle -> excitation
    (others 0), or a callable ``controls(t, view) -> (n_muscles,) excitations`` called
    once per step (``view``: :class:`SimulationView`; it may also write
    ``view.actuator_control`` / ``view.generalized_force``).  ``muscle_model``:
    ``"DeGrooteFregly2016"`` (each muscle's tendon as its file says) or
    ``"DeGrooteFregly2016RigidTendon"`` (every tendon rigid); any OpenSim muscle class is
    simulated with the DeGrooteFregly2016 curves and its own properties.
    ``terminate(t, view)`` is called after every step; a true value stops the run
    (status ``terminated``; a string becomes the message).  Every ``record_every``-th
    step is recorded, and the last state always is.  ``progress``: True for a stderr
    progress line on runs longer than a second, or a callable ``progress(t, t_end)``.
    ``initial_activation``: number, array or dict (default: the excitations at t0).
    ``integrator_options`` go to :class:`~stsbio.integrator.Integrator` (``max_speed``,
    ``max_penetration``, ... : the blow-up bounds).
    """
    from ..integrator import Integrator, StepStatus

    wall0 = _time.perf_counter()
    check_state(model, state)
    dt = float(dt)
    duration = float(duration)
    if not (math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive number of seconds, got {dt}")
    if not (math.isfinite(duration) and duration >= 0):
        raise ValueError(f"duration must be >= 0 s, got {duration}")
    record_every = int(record_every)
    if record_every < 1:
        raise ValueError(f"record_every must be >= 1, got {record_every}")
    n_steps = int(math.floor(duration / dt + 1e-9))
    m, n = model.n_muscles, model.n_coordinates

    control_fn, e_const = _excitation_source(controls, model)
    params, P = _muscle_parameters(model, muscle_model)

    integ = Integrator(model, state, dt=dt, **dict(integrator_options or {}))
    L, V, T = integ.path_length, integ.lengthening_speed, integ.muscle_tension
    q, u = state.q, state.u
    t0 = float(state.time)

    S = np.zeros((2, m))
    view = SimulationView()
    view.model, view.state, view.integrator, view.params = model, state, integ, params
    view.time, view.q, view.u = t0, q, u
    view.path_length, view.lengthening_speed = L, V
    view.activation, view.norm_tendon_force = S[kernels.ACT], S[kernels.FT]
    view.muscle_state = S
    view.muscle_tension = T
    view.contact_force, view.contact_point = integ.contact_force, integ.contact_point
    view.actuator_control, view.generalized_force = (integ.actuator_control,
                                                     integ.generalized_force)

    # muscle states at t0: activation = initial_activation, else the excitation at t0;
    # compliant tendons in equilibrium.  A controls callback called at t0 sees
    # initial_activation, or (when the excitation is not known yet) the muscles'
    # default_activation, with tendons in equilibrium at it.
    default_a = np.array([float(mm.default_activation) for mm in model.spec.muscles()])
    S[kernels.ACT] = _initial_activation(initial_activation, e_const if e_const is not None
                                         else default_a, model)
    _equilibrate(params, S, L, V)
    e = _check_excitation(control_fn(t0, view), m, t0) if control_fn else e_const
    view.excitation = e
    if initial_activation is None and control_fn is not None:
        S[kernels.ACT] = e
        _equilibrate(params, S, L, V)

    groups = channel_names(model)
    labels = [c for g in groups.values() for c in g]
    traj = Trajectory(labels, capacity=rows_needed(n_steps, record_every),
                      derived=_derived_channels(model), name=name or model.name,
                      rotational=[c for c, mt in zip(model.coordinate_names,
                                                     model.motion_types)
                                  if mt != "translational"]
                      + [c + ".speed" for c, mt in zip(model.coordinate_names,
                                                       model.motion_types)
                         if mt != "translational"],
                      groups=groups)
    rec = traj.buffer
    extra0 = 1 + 2 * n + 5 * m  # first column after the kernel's: controls, contacts
    n_ctrl = integ.actuator_control.shape[0]
    cf, cp = integ.contact_force, integ.contact_point
    has_extra = bool(n_ctrl or cf.size)

    def record_extra(row: int) -> None:
        o = extra0
        rec[row, o:o + n_ctrl] = integ.actuator_control
        o += n_ctrl
        rec[row, o:o + cf.size] = cf.reshape(-1)
        o += cf.size
        rec[row, o:o + cp.size] = cp.reshape(-1)

    report = None
    if progress is True:
        report = _Progress(t0, t0 + n_steps * dt)
    elif callable(progress):
        report = progress

    kernels.jit_seconds()  # compile or load the kernel now, not inside the timed loop
    kernel = kernels.muscle_step
    step = integ.step
    OK = StepStatus.OK
    status, message = SimulationStatus.COMPLETED, ""
    row = 0
    k = 0
    t = t0
    loop0 = _time.perf_counter()
    for k in range(n_steps):
        t = t0 + k * dt
        if control_fn is not None and k:
            view.time = t
            e = control_fn(t, view)
            if e.__class__ is not np.ndarray or e.shape != (m,) or e.dtype != np.float64:
                e = _check_excitation(e, m, t)
            view.excitation = e
        rec_row = row if k % record_every == 0 else -1
        bad = kernel(P, S, e, L, V, T, dt, rec, rec_row, t, q, u)
        if bad:
            status = SimulationStatus.NAN
            message = (f"muscle '{model.muscle_names[bad - 1]}': force is not finite at "
                       f"t={t:.6g} s (step {k})")
            if rec_row >= 0:
                if has_extra:
                    record_extra(rec_row)
                row += 1
            break
        if rec_row >= 0:
            if has_extra:
                record_extra(rec_row)
            row += 1
        st = step()
        if st != OK:
            status = (SimulationStatus.NAN if st == StepStatus.NAN
                      else SimulationStatus.BLOWUP)
            message = (f"{integ.status_message or st.name} in the step from "
                       f"t={t:.6g} s (step {k}); the trajectory stops at the last "
                       "good state")
            break
        if terminate is not None or report is not None:
            view.time = t + dt
            if report is not None and (k & 255) == 0:
                report(t + dt, t0 + n_steps * dt)
            if terminate is not None:
                why = terminate(t + dt, view)
                if why:
                    status = SimulationStatus.TERMINATED
                    message = why if isinstance(why, str) else \
                        f"terminate() asked to stop at t={t + dt:.6g} s"
                    k += 1
                    break
    else:
        k = n_steps
    loop_time = _time.perf_counter() - loop0

    if status in (SimulationStatus.COMPLETED, SimulationStatus.TERMINATED):
        # the final state's row: its inputs are those the next step would apply
        t = t0 + k * dt
        if control_fn is not None and k:
            view.time = t
            e = _check_excitation(control_fn(t, view), m, t)
            view.excitation = e
        S_end = S.copy()
        T_end = np.zeros(m)
        kernel(P, S_end, e, L, V, T_end, 0.0, rec, row, t, q, u)
        if has_extra:
            record_extra(row)
        row += 1
    traj._set_rows(row)
    if report is not None and isinstance(report, _Progress):
        report(t, done=True)
    return SimulationResult(traj, status, message, _time.perf_counter() - wall0,
                            steps=k, loop_time=loop_time,
                            final_activation=S[kernels.ACT].copy(),
                            final_norm_tendon_force=S[kernels.FT].copy())


def _equilibrate(params, S: np.ndarray, L: np.ndarray, V: np.ndarray) -> None:
    if params.n_muscles and not params.all_rigid:
        from ..muscles import equilibrium_norm_tendon_force
        S[kernels.FT] = equilibrium_norm_tendon_force(params, S[kernels.ACT], L, V,
                                                      strict=False)


def _derived_channels(model: Model) -> dict:
    def com(axis: int):
        def f(traj: Trajectory) -> np.ndarray:
            return _com_over_time(model, traj)[:, axis]
        return f
    return {"com.x": com(0), "com.y": com(1), "com.z": com(2)}


def _com_over_time(model: Model, traj: Trajectory) -> np.ndarray:
    cache = traj.__dict__.setdefault("_com_cache", {})
    if cache.get("rows") != len(traj):
        Q = traj.get(model.coordinate_names)
        out = np.full((len(traj), 3), np.nan)
        c = np.empty(3)
        for i in range(len(traj)):
            if np.isfinite(Q[i]).all():
                model._sys.center_of_mass(np.ascontiguousarray(Q[i]), c)
                out[i] = c
        cache.update(rows=len(traj), com=out)
    return cache["com"]
