"""``stsbio evaluate SCENARIO [--par BEST.par] [--out OUT.sto] [--json]``: one simulation.

Re-simulates one parameter set (the scenario's initial guess when ``--par`` is not given)
and prints its measure breakdown: each measure's raw value and its weighted contribution,
the total fitness, and whether the run stopped early.
"""
from __future__ import annotations

import json


def add_parser(sub) -> None:
    p = sub.add_parser("evaluate", help="simulate one parameter set and score it")
    p.add_argument("scenario", help="scenario .toml file")
    p.add_argument("--par", help=".par file with the parameter values (its 'best' column)")
    p.add_argument("--out", help="write the trajectory (.sto, angles in degrees)")
    p.add_argument("--json", action="store_true", help="print JSON")


def run(args) -> int:
    from ..control import ParameterSet
    from ..scenario import SimulationObjective, load_scenario
    obj = SimulationObjective(load_scenario(args.scenario))
    values = None
    if args.par:
        par = ParameterSet.read_par(args.par)
        missing = [n for n in obj.template.names if n not in par]
        if missing:
            raise SystemExit(f"stsbio evaluate: error: {args.par}: {len(missing)} controller "
                             f"parameters missing, first {missing[:3]}")
        values = {n: par[n] for n in obj.template.names}
    ev = obj.evaluate(values)
    if args.out:
        ev.trajectory.write_sto(args.out, in_degrees=True)
    if args.json:
        print(json.dumps(ev.to_json(), indent=2))
        return 0
    print(f"{'measure':<28}{'value':>14}{'score':>14}")
    for k in ev.values:
        print(f"{k:<28}{ev.values[k]:>14.6g}{ev.scores[k]:>14.6g}")
    print(f"{'fitness':<28}{'':>14}{ev.fitness:>14.6g}")
    early = f"stopped early at {ev.end_time:.3f} s: {ev.message}" if ev.terminated_early \
        else "ran to the end"
    print(f"simulation: {ev.status}, {early} ({ev.wall_time:.2f} s wall)")
    return 0
