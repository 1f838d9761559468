"""ReflexController: the seed thesis's two-state reflex controller (section 3.2), SCONE style.

Per state and per target muscle ``m`` (all sensors delayed, no motor delay)::

    u_m = C0 + sum over s in {m} ∪ antagonists(m) of
               KL·[L_s − L0] + KV·[V_s] + KF·[F_s]          (read at t − δ)
             + KP·(P0 − θ) + KV·(−θ̇)                       (pelvis tilt, at t − δ_v)
    excitation_m = clip(u_m, 0.01, 1)

with L = fiber length / l_opt, V = fiber velocity in l_opt/s, F = force / F_max and
L0 = 1.  ``[x]`` clips at 0 for the sensors listed in ``ControllerLayout.nonnegative``
(SCONE's default: V only; L and F may be negative).  Delays are Table 1's (see
:mod:`.pathways`).  Each motor DOF (lumbar, thoracic) gets a PD torque
``τ = clip(KP·(P0 − q) − KV·q̇, ±max_motor_torque)`` on its own joint angle, delayed
35 ms (lumbar) / 30 ms (thoracic); the thesis says "the current angle and angular
velocity of the corresponding joint" (the H1120 files instead use SCONE's
BodyOrientationReflex on the global body orientation).  States follow each other as in SCONE's
SequentialController (:mod:`.phases`): ``P1`` for ``P1.duration`` seconds, then ``P2``.

Parameter names (SCONE's ``<state>.<target>[-<source>].<gain>``)::

    P1.VAS_r.C0  P1.VAS_r.KL  P1.VAS_r.KF          monosynaptic
    P1.VAS_r-HAM_r.KL  P1.VAS_r-HAM_r.KF            antagonistic (ipsilateral)
    P1.VAS_r-pelvis_tilt.KP  P1.VAS_r-pelvis_tilt.KV    vestibular
    P1.pelvis_tilt_r.P0                             pelvis target, one per side and state
    P1.lumbar_extension.KP / .KV / .P0              torso motors
    P1.duration                                     P1 -> P2 switch time

In symmetric mode left and right share parameters and names drop the side suffix
(``P1.VAS.KF``, ``P1.VAS-HAM.KL``, ``P1.pelvis_tilt.P0``).  Which gains exist is set by
:class:`ReflexGains`.  The default, :data:`THESIS_GAINS`, is the only uniform gain count
with PD vestibular feedback that gives the thesis's 1033 free parameters (52 muscles,
per-side): per state and side 26·(C0+KL+KF) + 62 antagonist pathways·(KL+KF) +
26·(KP+KV) + 1 pelvis P0 = 255; ×2 sides + 6 motor (KP, KV, P0 ×2) = 516; ×2 states
+ P1.duration = 1033.  255 is odd while 26 groups and 62 pathways are even, so one
parameter per side and state must be shared (here the pelvis target angle); which
two of KL, KV, KF the monosynaptic loop has is not fixed by the count (KL, KF chosen,
as for the antagonists).  :data:`H1120_GAINS` reproduces
the H1120 sit-to-walk setup: with its muscle names it yields exactly the RF1/RF2
muscle parameter names of the study's .par files.

Cost: the layout is compiled once into index arrays (and cached per layout: building the
wiring of the 3-D layout takes ~15 ms); ``update`` is one compiled call
(:mod:`.reflex_kernel`: buffer push, tap read, clips, a CSR matrix–vector product of the
active state's gains, output clip).
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from .delay_buffer import DelayBuffer
from .layout import (_KINDS, _SENSOR_OF_GAIN, DEFAULT_PRIORS, H1120_GAINS, P0_MODES,  # noqa: F401
                     THESIS_GAINS, ControllerLayout, ReflexGains, _Wiring, _wiring)
from .parameters import ParameterSet
from .phases import PhaseSchedule
from .reflex_kernel import reflex_tick, to_csr


class ReflexController:
    """Delayed muscle reflexes, vestibular pelvis-tilt PD and torso PD motors in
    sequential states.

    ``update`` is meant to be called once per control step.  Control ticks lie on the
    grid ``t_first + k·control_step`` (``t_first``: the first call after ``reset``).
    A call before the next tick returns the previous outputs unchanged (sample and
    hold, as SCONE's controllers between control steps); a call that skips ticks
    fills them with the previous sensor sample, so delays stay exact in time."""

    def __init__(self, layout: ControllerLayout, params: Mapping[str, float]):
        self.layout = layout
        self._w = w = _wiring(layout)
        self.buffer = DelayBuffer(w.n_signals, w.tap_delay, layout.control_step,
                                  w.tap_signal)
        n = len(layout.muscles)
        # x = [delayed taps..., 1]: the trailing 1 multiplies the constant column of G
        self._x = np.ones(w.n_taps + 1)
        self._taps = self._x[:-1]
        self._out = np.zeros(w.n_out)
        self._n = n
        lo, hi = layout.excitation_bounds
        tmax = layout.max_motor_torque
        self._lower = np.concatenate([np.full(n, lo), np.full(w.n_out - n, -tmax)])
        self._upper = np.concatenate([np.full(n, hi), np.full(w.n_out - n, tmax)])
        self._clip = np.array([[w.slices[k].start, w.slices[k].stop]
                               for k in layout.nonnegative if k in w.slices],
                              dtype=np.intp).reshape(-1, 2)
        sl = w.slices.get("L", slice(0, 0))
        self._l_range = (int(sl.start), int(sl.stop))
        nd = len(layout.dof_names)
        self._sens3 = np.zeros((3, n))
        self._all_muscles = np.arange(n, dtype=np.intp)
        self._all_dofs = np.arange(nd, dtype=np.intp)
        self._no_motors = (np.zeros(0, dtype=np.intp), np.zeros(0), np.zeros(0),
                           np.zeros(0), np.zeros(0))
        self._dt = layout.control_step
        self.set_parameters(params)
        self.reset()

    # ------------------------------------------------------------------ parameters
    @staticmethod
    def parameter_template(layout: ControllerLayout) -> ParameterSet:
        """Every parameter name in order, with its default prior (mean/std/bounds)."""
        return _Wiring(layout).template()

    @staticmethod
    def parameter_breakdown(layout: ControllerLayout) -> dict[str, int]:
        """Number of parameters per category (C0, monosynaptic, antagonistic, ...)."""
        out: dict[str, int] = {}
        for c in _Wiring(layout).categories.values():
            out[c] = out.get(c, 0) + 1
        return out

    @property
    def parameter_names(self) -> list[str]:
        return list(self._w.names)

    def set_parameters(self, params: Mapping[str, float]) -> None:
        """(Re)load parameter values; the wiring is kept (cheap per CMA-ES candidate)."""
        w, lay = self._w, self.layout
        p = np.empty(len(w.names))
        for i, name in enumerate(w.names):
            try:
                p[i] = params[name]
            except KeyError:
                raise KeyError(f"missing controller parameter {name!r} "
                               f"({len(w.names)} expected; see "
                               "ReflexController.parameter_template)") from None
        if not np.all(np.isfinite(p)):
            bad = [w.names[i] for i in np.flatnonzero(~np.isfinite(p))[:5]]
            raise ValueError(f"non-finite controller parameter(s): {bad}")
        S, R, T = len(lay.states), w.n_out, w.n_taps
        gains = np.zeros(S * R * T)
        np.add.at(gains, w.lin_flat, w.lin_sign * p[w.lin_param])
        const = np.zeros(S * R)
        np.add.at(const, w.const_flat, p[w.const_param])
        np.add.at(const, w.prod_flat, p[w.prod_a] * p[w.prod_b])
        gains, const = gains.reshape(S, R, T), const.reshape(S, R)
        if "L" in w.slices and "L" not in lay.nonnegative:   # fold −KL·L0 into C
            const -= lay.length_offset * gains[:, :, w.slices["L"]].sum(axis=2)
            self._l_offset = 0.0
        else:
            self._l_offset = lay.length_offset
        # one (n_out, n_taps + 1) matrix per state, constants in the last column
        self._gains = [np.ascontiguousarray(np.column_stack([gains[s], const[s]]))
                       for s in range(S)]
        self._csr = [to_csr(G) for G in self._gains]   # what update multiplies by
        self.schedule = PhaseSchedule(lay.states, p[w.duration_idx])
        self._switch = self.schedule.starts[1] if S == 2 else None

    # ---------------------------------------------------------------------- running
    def reset(self) -> None:
        """Forget all history (call before each simulation)."""
        self.buffer.reset()
        self._t0: Optional[float] = None
        self._tick = -1
        self._excitation = np.full(len(self.layout.muscles), self.layout.excitation_bounds[0])
        self._torque = np.zeros(len(self.layout.motor_dofs))
        self.state_index = 0

    def update(self, t: float, fiber_length_norm, fiber_velocity_norm, force_norm,
               dof_pos, dof_vel):
        """Sensors now (``(n_muscles,)`` x3, ``(n_dofs,)`` x2) -> ``(excitation (n_muscles,),
        motor_torque (n_motors,))``.  Returned arrays are not reused by later updates."""
        ticks = self._ticks(t)
        if ticks == 0:
            return self._excitation, self._torque
        S = self._sens3
        S[0] = fiber_length_norm
        S[1] = fiber_velocity_norm
        S[2] = force_norm
        q = np.ascontiguousarray(dof_pos, dtype=float)
        u = np.ascontiguousarray(dof_vel, dtype=float)
        return self._run_tick(t, ticks, S, self._all_muscles, q, u, self._all_dofs)

    def update_gathered(self, t: float, sensors: np.ndarray, muscle_index: np.ndarray,
                        q: np.ndarray, u: np.ndarray, dof_index: np.ndarray,
                        motor_actuators=None):
        """As :meth:`update`, from a ``(3, m)`` L/V/F array whose column
        ``muscle_index[i]`` is layout muscle ``i`` and the model's full ``q``, ``u`` with
        ``dof_index[j]`` the entry of layout dof ``j`` (float64 / intp, contiguous): the
        gather happens inside the compiled tick (what :class:`ReflexControls` calls).
        ``motor_actuators``: ``(index, scale, lo, hi, controls)``: on a tick, motor ``k``'s
        torque is written as ``controls[index[k]] = clip(torque*scale[k], lo[k], hi[k])``."""
        ticks = self._ticks(t)
        if ticks == 0:
            return self._excitation, self._torque
        return self._run_tick(t, ticks, sensors, muscle_index, q, u, dof_index,
                              motor_actuators or self._no_motors)

    def _ticks(self, t: float) -> int:
        """Control ticks due at ``t`` (0: hold the previous outputs)."""
        if self._t0 is None:
            self._t0 = t
            self._tick = 0
            return 1
        k = math.floor((t - self._t0) / self._dt + 1e-6)
        if k <= self._tick:
            if k < self._tick:
                raise ValueError(f"ReflexController.update: time went back to t={t}; "
                                 "call reset() before a new simulation")
            return 0
        ticks, self._tick = k - self._tick, k
        return ticks

    def _run_tick(self, t, ticks, sensors, muscle_index, q, u, dof_index,
                  motors=None):
        buf = self.buffer
        if ticks > 1:                  # control ticks without a call: hold the last sample
            buf.repeat(ticks - 1)
        head, first = buf.advance()
        if self._switch is not None:
            s = 0 if t < self._switch else 1
        else:
            s = self.schedule.index(t)
        self.state_index = s
        indptr, indices, data = self._csr[s]
        res = np.empty(self._w.n_out)
        lo, hi = self._l_range
        reflex_tick(buf._buf, head, first, sensors, muscle_index, q, u, dof_index,
                    buf._idx_new, buf._w_new, buf._idx_old, buf._w_old, buf.exact,
                    self._x, lo, hi, float(self._l_offset), self._clip, indptr, indices,
                    data, self._lower, self._upper, res, *(motors or self._no_motors))
        n = self._n
        self._excitation, self._torque = res[:n], res[n:]
        return self._excitation, self._torque

    @property
    def state(self) -> str:
        """Name of the state used by the last update."""
        return self.layout.states[self.state_index]

    def describe(self) -> list[tuple[str, str, float]]:
        """``(parameter, sensor, delay s)`` of every gain: what reads what, how late."""
        w = self._w
        kinds = {t: kd for kd, sl in w.slices.items() for t in range(sl.start, sl.stop)}
        out = []
        for flat, pi in zip(w.lin_flat, w.lin_param):
            tp = int(flat % w.n_taps)
            out.append((w.names[pi], kinds[tp], float(w.tap_delay[tp])))
        return out
