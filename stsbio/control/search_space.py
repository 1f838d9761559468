"""Which controller parameters an optimization searches, and from what start.

A scenario's ``[search]`` section (every key optional)::

    [search]
    states = ["P3"]            # search only these controller states' parameters; every other
                               # parameter, and every state's duration, is held at the start
    arm_states = ["P1", "P2"]  # ... and the arm muscles' parameters of these states
    parameters = ["P1.duration"]   # ... and these single parameters (durations too)
    arm_std = 0.1              # the arm muscles' parameters' search std (all states searched)
    std = { "P3.lumbar_extension.P0" = 0.05 }   # one searched parameter's std
    scale = { '^P2\\.VAS\\.(C0|KL|KV|KF)$' = 0.5 }   # start values x factor (regex search)
    shift = { '^P2\\.VAS\\.C0$' = 0.2 }    # start values + offset (regex search): a rise's
                               # constant VAS excitation raised (AC_low_r4600_vas)
    arms_from = "../init/AC_arms.par"   # the arm muscles' start values from this .par (its
                               # best column; relative to the scenario): another strategy's
                               # arm reflexes on this rise
    quiet_arms = false         # start with the arm muscles' antagonist and trunk feedback
                               # off and their pre-activations QUIET_C0
    hold_arms = false          # hold every arm-muscle parameter at the start (searched:
                               # every other parameter, or what the keys above name): AC's
                               # crossed arms are 1380 of its 1814 parameters

This is how the 3-D study's warm starts were made by hand (the thesis tuned its initial
VAS and GMAX gains by hand too, 3.4): a scenario that says it can be rerun from the best
of the run before (its ``[controller] init``), with no start file written in between, so
that ``stsbio study --optimize`` replays a whole chain of runs.

Order: ``arms_from``, ``scale``, ``shift``, then ``quiet_arms``, change the start (``init``) before the
template takes its values; ``states``/``arm_states`` then hold every other parameter (std 0),
``arm_std`` sets the searched arm parameters' std, and ``std`` single ones (each must be
searched); ``hold_arms`` last holds every arm parameter (it cannot go with ``arm_states``
or ``arm_std``, which search them).
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Mapping, Optional

from .parameters import ParameterSet
from .pathways import UPPER_LIMB_GROUPS

__all__ = ["SearchSpace", "SearchSpaceError", "ARM_PARAMETER", "quiet_arms", "scale",
           "shift", "take_arms", "restrict", "QUIET_C0"]

#: a parameter of an arm muscle (shoulder and elbow muscles, thesis Table A3 / Table 1's
#: upper-limb groups): its own reflexes, its antagonist and trunk feedback
ARM_PARAMETER = re.compile(rf"^P\d+\.({'|'.join(UPPER_LIMB_GROUPS)})(_[rl])?[.-]")
#: the arm muscles' feedback from other sources: antagonists (``P1.TRIL-BICL.KL``) and the
#: trunk (``P1.TRIL-pelvis_tilt.KP``); their own reflexes (``P1.TRIL.KL``) are not in it
ARM_GAIN = re.compile(rf"^P\d+\.({'|'.join(UPPER_LIMB_GROUPS)})(_[rl])?-.*\.(KL|KV|KF|KP)$")
ARM_C0 = re.compile(rf"^P\d+\.({'|'.join(UPPER_LIMB_GROUPS)})(_[rl])?\.C0$")
#: a quiet start's arm pre-activation (AP's start from TP_normal, whose inherited arm
#: reflexes pulled the hands off the armrests)
QUIET_C0 = 0.02


class SearchSpaceError(ValueError):
    """A ``[search]`` setting that names no parameter or state."""


def scale(par: ParameterSet, factors: Mapping[str, float]) -> ParameterSet:
    """``par`` with each parameter matching a pattern (``re.search``) multiplied by its
    factor, value and mean (a name matching several is scaled by each).  A pattern that
    matches nothing is an error: a typo would silently change nothing."""
    return _change(par, factors, "scale", lambda x, f: x * f)


def shift(par: ParameterSet, offsets: Mapping[str, float]) -> ParameterSet:
    """``par`` with ``offset`` added to each parameter matching a pattern, as :func:`scale`
    multiplies (a pre-activation ``C0`` raised by 0.2 whatever it was)."""
    return _change(par, offsets, "shift", lambda x, d: x + d)


def _change(par: ParameterSet, table: Mapping[str, float], key: str, op) -> ParameterSet:
    out = par.copy()
    for pattern, amount in table.items():
        rx = re.compile(pattern)
        hits = [i for i, n in enumerate(out.names) if rx.search(n)]
        if not hits:
            raise SearchSpaceError(f"{key} {pattern!r}: matches no parameter")
        for i in hits:
            out.value[i] = op(out.value[i], amount)
            out.mean[i] = op(out.mean[i], amount)
    return out


def take_arms(par: ParameterSet, donor: ParameterSet) -> ParameterSet:
    """``par`` with every arm-muscle parameter (:data:`ARM_PARAMETER`) set to ``donor``'s
    best value (value and mean).  Each of ``par``'s arm parameters must be in ``donor``:
    a donor of another controller layout would silently leave some as they were."""
    out = par.copy()
    arms = [i for i, n in enumerate(out.names) if ARM_PARAMETER.match(n)]
    missing = [out.names[i] for i in arms if out.names[i] not in donor]
    if not arms or missing:
        raise SearchSpaceError("arms_from: " + (f"no parameter {missing[0]!r} ({len(missing)} "
                                                "arm parameters missing)" if missing else
                                                "the start has no arm parameters"))
    for i in arms:
        out.value[i] = out.mean[i] = donor[out.names[i]]
    return out


def quiet_arms(par: ParameterSet) -> ParameterSet:
    """``par`` with the arm muscles' antagonist and trunk feedback gains 0 and their
    pre-activations :data:`QUIET_C0` (value and mean); their own reflexes kept."""
    out = par.copy()
    for i, name in enumerate(out.names):
        v = 0.0 if ARM_GAIN.match(name) else QUIET_C0 if ARM_C0.match(name) else None
        if v is not None:
            out.value[i] = out.mean[i] = v
    return out


def restrict(template: ParameterSet, states=(), arm_states=(), stds=None,
             arm_std: Optional[float] = None, known_states=None,
             parameters=(), hold_arms: bool = False) -> ParameterSet:
    """Hold (std 0) every parameter but the ``states``' (durations held too: they belong to
    the states they end), the ``arm_states``' arm-muscle ones and the named ``parameters``,
    when any is given; then the searched arm parameters get ``arm_std`` and single ones
    their ``stds``; ``hold_arms``: every arm-muscle parameter held as well.  Changes
    ``template`` in place and returns it."""
    if hold_arms and (arm_states or arm_std is not None):
        raise SearchSpaceError("hold_arms holds every arm parameter: it cannot go with "
                               "arm_states or arm_std")
    unknown = [n for n in parameters if n not in template.names]
    if unknown:
        raise SearchSpaceError(f"parameters: no parameter {unknown[0]!r}")
    for s in tuple(states) + tuple(arm_states):
        if known_states is not None and s not in known_states:
            raise SearchSpaceError(f"no controller state {s!r} (states: "
                                   f"{', '.join(known_states)})")
    whole = tuple(f"{s}." for s in states)
    arms_of = tuple(f"{s}." for s in arm_states)

    def searched(name: str) -> bool:
        if name in parameters:
            return True
        if name.endswith(".duration"):
            return False
        return name.startswith(whole) or (name.startswith(arms_of)
                                          and bool(ARM_PARAMETER.match(name)))
    if states or arm_states or parameters:
        for i, name in enumerate(template.names):
            if not searched(name):
                template.std[i] = 0.0
    if arm_std is not None:
        for i, name in enumerate(template.names):
            if template.std[i] > 0 and ARM_PARAMETER.match(name):
                template.std[i] = arm_std
    if hold_arms:
        for i, name in enumerate(template.names):
            if ARM_PARAMETER.match(name):
                template.std[i] = 0.0
    for name, std in (stds or {}).items():
        if name not in template.names or not template.std[template.names.index(name)] > 0:
            raise SearchSpaceError(f"std {name}: not a searched parameter")
        template.std[template.names.index(name)] = std
    return template


@dataclass(frozen=True)
class SearchSpace:
    """A scenario's ``[search]`` section (see the module docstring)."""

    states: tuple = ()
    arm_states: tuple = ()
    parameters: tuple = ()
    std: Mapping[str, float] = field(default_factory=dict)
    arm_std: Optional[float] = None
    scale: Mapping[str, float] = field(default_factory=dict)
    shift: Mapping[str, float] = field(default_factory=dict)
    quiet_arms: bool = False
    arms_from: Optional[str] = None
    hold_arms: bool = False

    @classmethod
    def from_section(cls, section: Mapping) -> "SearchSpace":
        return cls(tuple(section.get("states") or ()), tuple(section.get("arm_states") or ()),
                   tuple(section.get("parameters") or ()), dict(section.get("std") or {}),
                   section.get("arm_std"), dict(section.get("scale") or {}),
                   dict(section.get("shift") or {}),
                   bool(section.get("quiet_arms")), section.get("arms_from"),
                   bool(section.get("hold_arms")))

    @property
    def changes_start(self) -> bool:
        return (bool(self.scale) or bool(self.shift) or self.quiet_arms
                or self.arms_from is not None)

    def start(self, init: ParameterSet, arms: Optional[ParameterSet] = None) -> ParameterSet:
        """The start ``init`` after ``arms_from`` (``arms``: that file, read), ``scale``,
        ``shift`` and ``quiet_arms``."""
        if (arms is None) != (self.arms_from is None):
            raise SearchSpaceError("arms_from: give the file's parameters to start()")
        out = take_arms(init, arms) if arms is not None else init
        out = scale(out, self.scale) if self.scale else out
        out = shift(out, self.shift) if self.shift else out
        return quiet_arms(out) if self.quiet_arms else out

    def apply(self, template: ParameterSet, known_states=None) -> ParameterSet:
        """Hold and widen ``template``'s stds as the section says (in place)."""
        return restrict(template, self.states, self.arm_states, self.std, self.arm_std,
                        known_states, self.parameters, self.hold_arms)
