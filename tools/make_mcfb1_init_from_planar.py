"""The 3-D study's initial guess from the planar study's solution (warm start across models).

    python tools/make_mcfb1_init_from_planar.py studies/planar/results/H1120_normal/best.par \
        studies/sts3d/init/MCFB1_from_planar.par

The planar H1120 solution stands in stsbio; MCFB1's legs, pelvis and trunk are H1120's, so
with the same controller layout (H1120 gains KL, KV, KF; symmetric: 749 parameters) every
leg and trunk parameter has the planar value.  The muscles the planar model lacks start
quiet (the 28 arm muscles: C0 = 0.05, every gain 0) or, for the hip abductors/adductors
that the planar model does not need, as a stiff lateral hold (GMED, AMAG: C0 0.1, KL 1.0,
KV 0.2 on their own sensors; without it the pelvis lists 30 deg and the model tips over
sideways; with it 3 deg).  Warm-started so, the 3-D model rises to a pelvis height of about
0.8 m before it falls (the thesis-3.3 guess,
``MCFB1_init.par`` with the thesis's 1033-parameter layout, blows up within 1 s and CMA-ES
did not get it to survive in 800 generations).
"""
from __future__ import annotations

import sys
from pathlib import Path

from stsbio.control import ParameterSet
from stsbio.scenario import from_dict
from stsbio.scenario.setup import build

PLANAR_GROUPS = ("ILIAC", "PSOAS", "GMAX", "HAM", "BFSH", "RF", "VAS", "GAS", "SOL", "TA")
QUIET_C0 = 0.05
LATERAL = {"C0": 0.1, "KL": 1.0, "KV": 0.2}   # GMED, AMAG monosynaptic (see module doc)
SCENARIO = {"name": "init", "model": {"file": "MCFB1"},
            "controller": {"gains": "H1120", "symmetric": True, "motor_feedback": "body"},
            "measures": [{"type": "Survival"}]}


def main(src: str, dst: str) -> None:
    planar = ParameterSet.read_par(src)
    t = build(from_dict(SCENARIO)).template
    for i, n in enumerate(t.names):
        if n in planar:
            t.value[i] = t.mean[i] = planar[n]
            continue
        group = n.split(".")[1].split("-")[0]
        if group in PLANAR_GROUPS:
            raise SystemExit(f"{src}: no value for {n}")
        gain = n.rsplit(".", 1)[1]
        if group in ("GMED", "AMAG") and "-" not in n.split(".")[1] and gain in LATERAL:
            t.value[i] = t.mean[i] = LATERAL[gain]
        else:
            t.value[i] = t.mean[i] = QUIET_C0 if gain == "C0" else 0.0
    Path(dst).parent.mkdir(parents=True, exist_ok=True)
    t.write_par(dst)
    print(f"{dst}: {len(t)} parameters")


if __name__ == "__main__":
    main(*sys.argv[1:3])
