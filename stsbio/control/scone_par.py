"""Read a SCONE ``.par`` of the H1120 sit-to-walk study as ReflexController parameters.

The study's files (van der Kruk & Geijtenbeek 2024) name states ``RF1``/``RF2`` (then a
gait controller ``GAIT2``), muscles by the H1120 names (``vasti_r``) and the torso
reflexes ``RF1.torso_joints.lumbar_extension-lumbar.KP``; the transition times are
``transition1``, ``transition2``.  :func:`rename_scone_parameters` maps them to this
package's names: ``P1.VAS_r.KF``, ``P1.VAS_r-HAM_r.KL``, ``P1.lumbar_extension.KP`` and
``P1.duration`` (= ``transition1``).  Gait-controller parameters and later transitions are
dropped (a sit-to-stand has no gait phase).

The torso gains keep their values, but their meaning differs: SCONE's
BodyOrientationReflex acts on the body's global orientation, stsbio's motor on the joint
angle (thesis 3.2); they are a starting point for the optimizer, not the same controller.
"""
from __future__ import annotations

import re
from typing import Mapping

from .parameters import ParameterSet
from .pathways import H1120_ALIASES

__all__ = ["rename_scone_parameters", "SCONE_STATES"]

SCONE_STATES: Mapping[str, str] = {"RF1": "P1", "RF2": "P2"}
_TORSO = re.compile(r"^torso_joints\.(?P<dof>\w+)-\w+\.(?P<gain>\w+)$")
_SIDE = re.compile(r"^(?P<base>[a-z_]+?)_(?P<side>[rl])$")


def _muscle(name: str, aliases: Mapping[str, str]) -> str:
    m = _SIDE.match(name)
    if m and m["base"] in aliases:
        return f"{aliases[m['base']]}_{m['side']}"
    return aliases.get(name, name)


def rename_scone_parameters(par: ParameterSet, aliases: Mapping[str, str] = H1120_ALIASES,
                            states: Mapping[str, str] = SCONE_STATES) -> ParameterSet:
    """A ParameterSet with the study's parameters under stsbio names (see module doc)."""
    names, keep = [], []
    for i, name in enumerate(par):
        if name == "transition1":
            new = "P1.duration"
        else:
            state, _, rest = name.partition(".")
            if state not in states:
                continue
            tm = _TORSO.match(rest)
            if tm:
                new = f"{states[state]}.{tm['dof']}.{tm['gain']}"
            else:
                target, _, gain = rest.rpartition(".")
                src = ""
                if "-" in target:
                    target, src = target.split("-", 1)
                    src = "-" + _muscle(src, aliases)
                new = f"{states[state]}.{_muscle(target, aliases)}{src}.{gain}"
        names.append(new)
        keep.append(i)
    return ParameterSet(names, mean=par.mean[keep], std=par.std[keep], min=par.min[keep],
                        max=par.max[keep], value=par.value[keep])
