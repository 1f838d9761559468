"""Write the 3-D study's initial guess, as thesis section 3.3 describes it.

    python tools/make_mcfb1_init.py ../shared/models/scone_h1120_sit_to_walk/data/init_files/NormalSeat.par \
        studies/sts3d/init/MCFB1_init.par

"Initial values for the controller variables were taken from Van der Kruk and Geijtenbeek
(2024)" — the H1120 sit-to-walk study's optimized .par, renamed to stsbio's names
(:mod:`stsbio.control.scone_par`); the MCFB1 controller (thesis gains: KL and KF per
pathway, one pelvis target per side and state) takes the values whose names it shares.
Its pelvis targets (``P1.pelvis_tilt_r.P0``) are the mean of the H1120 reflexes' own
targets of that side and state.  Then the thesis's adjustments: "the monosynaptic feedback
gains and pre-activation levels for the GMAX muscles were halved. For the VAS muscles,
feedback gains and pre-activation were minimized to 0.01. For the upper limb muscles,
feedback gains and pre-activations were uniformly set to 0.2."  Parameters with no source
(GMED, AMAG) keep their priors.  The std column is the template's prior std.
"""
from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np

from stsbio.control import ParameterSet
from stsbio.control.pathways import UPPER_LIMB_GROUPS
from stsbio.control.scone_par import rename_scone_parameters
from stsbio.scenario import from_dict
from stsbio.scenario.setup import build

ARM = UPPER_LIMB_GROUPS
SCENARIO = {"name": "init", "model": {"file": "MCFB1"},
            "controller": {"gains": "thesis", "symmetric": False, "motor_feedback": "body"},
            "measures": [{"type": "Survival"}]}


def target(name: str) -> str:
    return name.split(".")[1].split("-")[0]


def group(muscle: str) -> str:
    return re.sub(r"_[rl]$", "", muscle)


def main(src: str, dst: str) -> None:
    h1120 = rename_scone_parameters(ParameterSet.read_par(src))
    t = build(from_dict(SCENARIO)).template
    t.apply_init(h1120, use_std=False)
    for state in ("P1", "P2"):
        for side in "rl":
            own = [h1120[n] for n in h1120 if n.startswith(f"{state}.")
                   and n.endswith("-pelvis_tilt.P0") and target(n).endswith("_" + side)]
            name = f"{state}.pelvis_tilt_{side}.P0"
            if own and name in t:
                t.value[t.index(name)] = t.mean[t.index(name)] = float(np.mean(own))
    for i, n in enumerate(t.names):
        parts = n.split(".")
        if len(parts) != 3 or parts[0] not in ("P1", "P2"):
            continue
        g, gain, mono = group(target(n)), parts[2], "-" not in parts[1]
        new = None
        if g == "GMAX" and mono and gain in ("C0", "KL", "KV", "KF"):
            new = 0.5 * t.value[i]
        elif g == "VAS" and gain in ("C0", "KL", "KV", "KF", "KP"):
            new = 0.01
        elif g in ARM and gain in ("C0", "KL", "KV", "KF", "KP"):
            new = 0.2
        if new is not None:
            new = float(np.clip(new, t.min[i], t.max[i]))
            t.value[i] = t.mean[i] = new
    Path(dst).parent.mkdir(parents=True, exist_ok=True)
    t.write_par(dst)
    print(f"{dst}: {len(t)} parameters")


if __name__ == "__main__":
    main(*sys.argv[1:3])
