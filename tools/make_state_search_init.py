"""Write a warm-start .par that searches some controller states and holds the others.

    python tools/make_state_search_init.py SCENARIO.toml BEST.par OUT.par [--state P3 ...] \
        [--arm-state P1 ...] [--std-factor 1] [--std NAME=STD ...]

A rise that is right up to seat-off can still end badly standing (AP_unloaded's run 4:
knee load set in the rise state, trunk ending 36 deg forward in the stand state).  Searching
every parameter again trades the one against the other.  OUT.par has BEST.par's values as
best and mean; the parameters of each ``--state`` (``P3.*``) and the arm muscles' parameters
of each ``--arm-state`` (as tools/make_arm_search_init.py names them) get the scenario
template's std × ``--std-factor``, every other parameter std 0, which a scenario with
``[controller] use_init_std = true`` reads as constant (the ``*_stand`` stage scenarios
that tools/make_sts3d_scenarios.py writes).  The state durations (``P1.duration``) are
held too: they belong to the states they end.  ``--std NAME=STD`` sets one free
parameter's std (AP_unloaded_stand: the trunk motors' targets ``P3.lumbar_extension.P0``,
whose template std of 0.001 rad would never move the end posture).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from make_arm_search_init import ARM_PARAMETER  # noqa: E402

from stsbio.control import ParameterSet
from stsbio.scenario import load_scenario
from stsbio.scenario.setup import build


def state_search_init(scenario, best: ParameterSet, states=(), std_factor: float = 1.0,
                      stds: dict | None = None, arm_states=()) -> ParameterSet:
    # the template alone: the stage's own init is the file this writes
    template = build(scenario.with_changes(controller={"init": None})).template
    known = tuple(scenario["controller"]["states"])
    states = (states,) if isinstance(states, str) else tuple(states)
    arm_states = (arm_states,) if isinstance(arm_states, str) else tuple(arm_states)
    if not states and not arm_states:
        raise SystemExit("name a state to search (--state or --arm-state)")
    for state in states + arm_states:
        if state not in known:
            raise SystemExit(f"{scenario.name}: no controller state {state!r} "
                             f"(states: {', '.join(known)})")
    template.apply_init(best, use_std=False, use_best_as_mean=True)
    whole = tuple(f"{s}." for s in states)
    arms_of = tuple(f"{s}." for s in arm_states)

    def searched(name: str) -> bool:
        if name.endswith(".duration"):
            return False
        return name.startswith(whole) or (name.startswith(arms_of)
                                          and bool(ARM_PARAMETER.match(name)))
    for i, name in enumerate(template.names):
        template.std[i] = template.std[i] * std_factor if searched(name) else 0.0
    for name, std in (stds or {}).items():
        if name not in template.names or not searched(name):
            raise SystemExit(f"--std {name}: not a searched parameter")
        template.std[template.names.index(name)] = std
    return template


def name_value(text: str) -> tuple[str, float]:
    name, _, value = text.partition("=")
    try:
        return name, float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected NAME=STD, got {text!r}") from None


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scenario")
    ap.add_argument("best")
    ap.add_argument("out")
    ap.add_argument("--state", action="append", default=[],
                    help="a state to search whole, e.g. P3 (repeat for more)")
    ap.add_argument("--arm-state", action="append", default=[],
                    help="a state whose arm muscles' parameters to search (repeat for more)")
    ap.add_argument("--std-factor", type=float, default=1.0)
    ap.add_argument("--std", type=name_value, action="append", default=[],
                    metavar="NAME=STD", help="one free parameter's std")
    a = ap.parse_args(argv)
    par = state_search_init(load_scenario(a.scenario), ParameterSet.read_par(a.best),
                            a.state, a.std_factor, dict(a.std), a.arm_state)
    par.write_par(a.out)
    what = a.state + [f"{s} (arms)" for s in a.arm_state]
    print(f"{a.out}: {par.n_free} parameters of {', '.join(what)} free")


if __name__ == "__main__":
    main()
