"""Write a warm-start .par whose arm-muscle parameters get a wider search std than the rest.

    python tools/make_arm_search_init.py SCENARIO.toml BEST.par OUT.par [--arm-std 0.1] [--quiet-arms]

The 3-D study's arm strategies (AS, AP) start from rises whose arm reflexes came from other
strategies; holding the hands on the armrests (AP) or swinging the arms forward (AS) needs
arm pre-activations and gains 0.1-0.3 away from those, while the scenario's search stds are
0.01-0.02 per parameter, so at sigma 0.1 CMA-ES moves them about 0.002 per generation.
OUT.par has BEST.par's values as best and mean, the scenario template's std for every
parameter, and ``--arm-std`` for the arm muscles' (shoulder and elbow muscles of the
thesis's Table A3) own, antagonist and trunk-feedback parameters.  A scenario reads those
stds with ``[controller] use_init_std = true`` (the ``*_arms`` stage scenarios that
tools/make_sts3d_scenarios.py writes).  ``--quiet-arms`` first turns the arm muscles'
antagonist and trunk feedback off and sets their pre-activations to 0.02, keeping their own
reflexes (AP's start from TP_normal: its inherited arm reflexes pulled the hands off the
armrests).
"""
from __future__ import annotations

import argparse

from stsbio.control import ParameterSet
from stsbio.control.search_space import ARM_PARAMETER, quiet_arms
from stsbio.scenario import load_scenario
from stsbio.scenario.setup import build

#: the arm-muscle parameters and the quiet start are stsbio.control.search_space's: a
#: scenario's ``[search] arm_std`` and ``quiet_arms`` do what this tool writes out


def arm_search_init(scenario, best: ParameterSet, arm_std: float) -> ParameterSet:
    template = build(scenario).template
    template.apply_init(best, use_std=False, use_best_as_mean=True)
    for i, name in enumerate(template.names):
        if ARM_PARAMETER.match(name):
            template.std[i] = arm_std
    return template


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenario")
    ap.add_argument("best")
    ap.add_argument("out")
    ap.add_argument("--arm-std", type=float, default=0.1)
    ap.add_argument("--quiet-arms", action="store_true",
                    help="start with the arm muscles' antagonist and trunk feedback off and "
                         "their pre-activations 0.02")
    a = ap.parse_args(argv)
    best = ParameterSet.read_par(a.best)
    par = arm_search_init(load_scenario(a.scenario), quiet_arms(best) if a.quiet_arms else best,
                          a.arm_std)
    par.write_par(a.out)
    n = sum(1 for name in par.names if ARM_PARAMETER.match(name))
    print(f"{a.out}: {len(par.names)} parameters, {n} arm parameters at std {a.arm_std}")


if __name__ == "__main__":
    main()
