"""The reflex controller's layout and its wiring: what is connected to what, how late.

:class:`ControllerLayout` names the muscles, dofs and motors a
:class:`~stsbio.control.reflex_controller.ReflexController` is wired to, and
:class:`ReflexGains` which gains each pathway has (:data:`THESIS_GAINS`, :data:`H1120_GAINS`).
``_Wiring`` compiles a layout, once, into index arrays: parameter names and priors, the
delayed sensor taps and where each parameter multiplies which tap.  It does not depend on
parameter values, so one wiring serves every CMA-ES candidate (cached per layout).
See :mod:`.reflex_controller` for the control law and the parameter count.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping, Optional, Sequence

import numpy as np

from .parameters import ParameterSet, parse_spec
from .pathways import PathwayTable, split_side, symmetric_name
from .phases import DEFAULT_DURATION_SPEC, PhaseSchedule

__all__ = ["ControllerLayout", "ReflexGains", "THESIS_GAINS", "H1120_GAINS", "DEFAULT_PRIORS",
           "P0_MODES"]

_SENSOR_OF_GAIN: Mapping[str, str] = MappingProxyType({"KL": "L", "KV": "V", "KF": "F"})
_KINDS = ("L", "V", "F", "Q", "QD")        # tap order: one contiguous block per kind
P0_MODES = ("reflex", "side", "state", "none")

DEFAULT_PRIORS: Mapping[str, str] = MappingProxyType({
    "C0": "~0.1<-1,1>",
    "mono.KL": "~0.2<-10,10>", "mono.KV": "~0.2<-10,10>", "mono.KF": "~0.2<-10,10>",
    "antagonist.KL": "~-0.1<-10,10>", "antagonist.KV": "~0.2<-10,10>",
    "antagonist.KF": "~0.2<-10,10>",
    "vestibular.KP": "~0.05<-10,10>", "vestibular.KV": "~0.05<-10,10>",
    "vestibular.P0": "~0.05<-1,1>",
    "motor.KP": "~100<0,500>", "motor.KV": "~20<0,50>", "motor.P0": "-0.105~0.001<-0.5,0.5>",
    "duration": DEFAULT_DURATION_SPEC,
})


@dataclass(frozen=True)
class ReflexGains:
    """Which gains each pathway has.  ``p0``: where the vestibular target angle lives:
    ``"reflex"`` (one per vestibular reflex, as in the H1120 files), ``"side"`` (one per
    side and state), ``"state"`` (one per state) or ``"none"`` (P0 = 0, not optimized)."""

    mono: tuple[str, ...] = ("KL", "KF")
    antagonist: tuple[str, ...] = ("KL", "KF")
    vestibular: tuple[str, ...] = ("KP", "KV")
    pre_activation: bool = True
    p0: str = "side"

    def __post_init__(self):
        for what, gains, allowed in (("mono", self.mono, _SENSOR_OF_GAIN),
                                     ("antagonist", self.antagonist, _SENSOR_OF_GAIN),
                                     ("vestibular", self.vestibular, ("KP", "KV"))):
            bad = [g for g in gains if g not in allowed]
            if bad or len(set(gains)) != len(gains):
                raise ValueError(f"ReflexGains.{what}={gains}: each of {tuple(allowed)} "
                                 "at most once")
        if self.p0 not in P0_MODES:
            raise ValueError(f"ReflexGains.p0={self.p0!r}: expected one of {P0_MODES}")


# The thesis count (1033 in per-side mode): C0+KL+KF, antagonists KL+KF, vestibular PD.
THESIS_GAINS = ReflexGains()
# The H1120 sit-to-walk files (RF1/RF2): every pathway KL, KV, KF; P0 per reflex.
H1120_GAINS = ReflexGains(mono=("KL", "KV", "KF"), antagonist=("KL", "KV", "KF"),
                          p0="reflex")


@dataclass(frozen=True)
class ControllerLayout:
    """What the controller is wired to.  Sensor arrays passed to ``update`` follow
    ``muscles`` and ``dof_names``; torques follow ``motor_dofs``."""

    muscles: Sequence[str]
    dof_names: Sequence[str]
    motor_dofs: Sequence[str] = ()
    symmetric: bool = True
    #: Table 1 limbs ("upper", "lower") whose muscles keep per-side parameters in
    #: symmetric mode: the arms of an asymmetric posture (AC's crossed arms, one forearm
    #: over the other, need different holding activity on the two sides)
    per_side_limbs: Sequence[str] = ()
    control_step: float = 0.001
    gains: ReflexGains = THESIS_GAINS
    states: Sequence[str] = ("P1", "P2")
    vestibular_dof: str = "pelvis_tilt"
    nonnegative: Sequence[str] = ("V",)     # sensors whose [x] clips at 0 (SCONE default)
    length_offset: float = 1.0              # L0, in l_opt
    max_motor_torque: float = 1000.0        # N·m
    excitation_bounds: tuple[float, float] = (0.01, 1.0)
    motor_delays: Optional[Mapping[str, float]] = None   # s, overrides Table 1
    #: motor dof -> the dofs whose sum is the angle its PD acts on (default: its own).
    #: ``{"lumbar_extension": ("pelvis_tilt", "lumbar_extension")}`` makes the lumbar
    #: motor act on the lumbar body's global orientation in a planar model (SCONE's
    #: BodyOrientationReflex, as the H1120 files use it).
    motor_chains: Optional[Mapping[str, Sequence[str]]] = None
    priors: Optional[Mapping[str, str]] = None           # overrides DEFAULT_PRIORS
    pathways: PathwayTable = field(default_factory=PathwayTable, compare=False)

    def __post_init__(self):
        for name in ("muscles", "dof_names", "motor_dofs", "states", "nonnegative",
                     "per_side_limbs"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        for what in ("muscles", "dof_names", "motor_dofs"):
            seq = getattr(self, what)
            if len(set(seq)) != len(seq):
                raise ValueError(f"ControllerLayout.{what} has duplicate names: {seq}")
        missing = [d for d in self.motor_dofs if d not in self.dof_names]
        chains = dict(self.motor_chains or {})
        missing += [c for d, ch in chains.items() for c in ch if c not in self.dof_names]
        extra = [d for d in chains if d not in self.motor_dofs]
        if extra:
            raise ValueError(f"ControllerLayout.motor_chains: {extra} are not motor dofs")
        if self.gains.vestibular and self.vestibular_dof not in self.dof_names:
            missing.append(self.vestibular_dof)
        if missing:
            raise ValueError(f"ControllerLayout: dof(s) {missing} not in dof_names")
        bad = [k for k in self.nonnegative if k not in ("L", "V", "F")]
        if bad:
            raise ValueError(f"ControllerLayout.nonnegative: {bad} not in ('L', 'V', 'F')")
        if not self.control_step > 0:
            raise ValueError("ControllerLayout.control_step must be > 0")
        bad = [k for k in self.per_side_limbs if k not in ("upper", "lower")]
        if bad:
            raise ValueError(f"ControllerLayout.per_side_limbs: {bad} not in ('upper', 'lower')")
        if self.per_side_limbs and not self.symmetric:
            raise ValueError("ControllerLayout.per_side_limbs needs symmetric = true (without "
                             "it every parameter is per side already)")
        for m in self.muscles:
            self.pathways.group_of(m)          # raises for unknown muscle groups
        unknown = set(self.priors or ()) - set(DEFAULT_PRIORS)
        if unknown:
            raise ValueError(f"ControllerLayout.priors: unknown keys {sorted(unknown)}; "
                             f"known: {sorted(DEFAULT_PRIORS)}")


class _Wiring:
    """The layout compiled to index arrays (independent of parameter values)."""

    def __init__(self, layout: ControllerLayout):
        self.layout = lay = layout
        n, nd, nm = len(lay.muscles), len(lay.dof_names), len(lay.motor_dofs)
        self.n_out = n + nm
        base = {"L": 0, "V": n, "F": 2 * n, "Q": 3 * n, "QD": 3 * n + nd}
        self.n_signals = 3 * n + 2 * nd
        priors = dict(DEFAULT_PRIORS, **(lay.priors or {}))
        self.specs: dict[str, str] = {}      # parameter name -> prior (template order)
        self.categories: dict[str, str] = {}
        taps: dict[tuple, int] = {}          # (kind, signal, delay_ns) -> provisional id
        lin, const, prod = [], [], []        # (state, row, tap_key, name, sign) ...
        dof = lay.dof_names.index
        shared = symmetric_name if lay.symmetric else (lambda x: x)
        per_side = {m for m in lay.muscles
                    if lay.pathways.for_muscle(m).limb in lay.per_side_limbs}

        def sname(m):
            return m if m in per_side else shared(m)

        def par(name, prior_key, category):
            self.specs.setdefault(name, priors[prior_key])
            self.categories.setdefault(name, category)
            return name

        def tap(kind, index, delay):
            key = (kind, base[kind] + index, int(round(delay * 1e9)))
            taps.setdefault(key, len(taps))
            return key

        vd, g = lay.vestibular_dof, lay.gains
        for si, st in enumerate(lay.states):
            for i, m in enumerate(lay.muscles):
                pw, tn = lay.pathways.for_muscle(m), sname(m)
                if g.pre_activation:
                    const.append((si, i, par(f"{st}.{tn}.C0", "C0", "C0")))
                for k in g.mono:
                    lin.append((si, i, tap(_SENSOR_OF_GAIN[k], i, pw.mono_delay),
                                par(f"{st}.{tn}.{k}", f"mono.{k}", "monosynaptic"), 1.0))
                for src in lay.pathways.antagonist_sources(m, lay.muscles):
                    j = lay.muscles.index(src)
                    for k in g.antagonist:
                        lin.append((si, i, tap(_SENSOR_OF_GAIN[k], j, pw.antagonist_delay),
                                    par(f"{st}.{tn}-{sname(src)}.{k}", f"antagonist.{k}",
                                        "antagonistic"), 1.0))
                for k, kind in (("KP", "Q"), ("KV", "QD")):
                    if k in g.vestibular:
                        lin.append((si, i, tap(kind, dof(vd), pw.vestibular_delay),
                                    par(f"{st}.{tn}-{vd}.{k}", f"vestibular.{k}",
                                        "vestibular"), -1.0))
                if "KP" in g.vestibular and g.p0 != "none":
                    side = split_side(m)[1]
                    p0 = {"reflex": f"{st}.{tn}-{vd}.P0", "state": f"{st}.{vd}.P0",
                          "side": f"{st}.{vd}_{side}.P0" if side and not lay.symmetric
                          else f"{st}.{vd}.P0"}[g.p0]
                    prod.append((si, i, f"{st}.{tn}-{vd}.KP",
                                 par(p0, "vestibular.P0", "pelvis target P0")))
            for k_m, d in enumerate(lay.motor_dofs):
                delay = (lay.motor_delays or {}).get(d)
                delay = lay.pathways.motor_delay(d) if delay is None else delay
                row, dn = n + k_m, sname(d)
                kp = par(f"{st}.{dn}.KP", "motor.KP", "motor")
                kv = par(f"{st}.{dn}.KV", "motor.KV", "motor")
                for c in (lay.motor_chains or {}).get(d, (d,)):
                    lin.append((si, row, tap("Q", dof(c), delay), kp, -1.0))
                    lin.append((si, row, tap("QD", dof(c), delay), kv, -1.0))
                prod.append((si, row, kp, par(f"{st}.{dn}.P0", "motor.P0", "motor")))
        self.duration_names = PhaseSchedule.parameter_names(lay.states)
        for nmd in self.duration_names:
            par(nmd, "duration", "state duration")

        # taps sorted into one contiguous block per sensor kind
        order = sorted(taps, key=lambda k: (_KINDS.index(k[0]), k[1], k[2]))
        tap_id = {k: t for t, k in enumerate(order)}
        self.n_taps = len(order)
        self.tap_signal = np.array([k[1] for k in order], dtype=np.intp)
        self.tap_delay = np.array([k[2] * 1e-9 for k in order])
        kinds = [k[0] for k in order]
        self.slices = {kd: slice(kinds.index(kd), len(kinds) - kinds[::-1].index(kd))
                       for kd in _KINDS if kd in kinds}

        self.names = list(self.specs)
        pidx = {nm_: i for i, nm_ in enumerate(self.names)}
        S, R, T = len(lay.states), self.n_out, self.n_taps
        self.lin_flat = np.array([(s * R + r) * T + tap_id[k] for s, r, k, _, _ in lin],
                                 dtype=np.intp)
        self.lin_param = np.array([pidx[p] for _, _, _, p, _ in lin], dtype=np.intp)
        self.lin_sign = np.array([sg for *_, sg in lin])
        self.const_flat = np.array([s * R + r for s, r, _ in const], dtype=np.intp)
        self.const_param = np.array([pidx[p] for _, _, p in const], dtype=np.intp)
        self.prod_flat = np.array([s * R + r for s, r, _, _ in prod], dtype=np.intp)
        self.prod_a = np.array([pidx[a] for _, _, a, _ in prod], dtype=np.intp)
        self.prod_b = np.array([pidx[b] for _, _, _, b in prod], dtype=np.intp)
        self.duration_idx = np.array([pidx[d] for d in self.duration_names], dtype=np.intp)

    def template(self) -> ParameterSet:
        return ParameterSet.from_specs({k: parse_spec(v, k) for k, v in self.specs.items()})


_WIRINGS: dict = {}      # id(layout) -> (layout, _Wiring): the wiring is parameter-free


def _wiring(layout: ControllerLayout) -> _Wiring:
    """The layout's (read-only) wiring, built once per layout object."""
    hit = _WIRINGS.get(id(layout))
    if hit is not None and hit[0] is layout:
        return hit[1]
    w = _Wiring(layout)
    if len(_WIRINGS) >= 16:
        _WIRINGS.clear()
    _WIRINGS[id(layout)] = (layout, w)
    return w
