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

from stsbio.control import ParameterSet
from stsbio.control.search_space import SearchSpaceError, restrict
from stsbio.scenario import load_scenario
from stsbio.scenario.setup import build


def state_search_init(scenario, best: ParameterSet, states=(), std_factor: float = 1.0,
                      stds: dict | None = None, arm_states=()) -> ParameterSet:
    """What a scenario's ``[search] states/arm_states/std`` does (stsbio.control.search_space),
    written out as a start file."""
    # the template alone: the stage's own init is the file this writes
    template = build(scenario.with_changes(controller={"init": None})).template
    states = (states,) if isinstance(states, str) else tuple(states)
    arm_states = (arm_states,) if isinstance(arm_states, str) else tuple(arm_states)
    if not states and not arm_states:
        raise SystemExit("name a state to search (--state or --arm-state)")
    template.apply_init(best, use_std=False, use_best_as_mean=True)
    template.std[:] = template.std * std_factor
    try:
        return restrict(template, states, arm_states, stds,
                        known_states=tuple(scenario["controller"]["states"]))
    except SearchSpaceError as err:
        raise SystemExit(f"{scenario.name}: {err}") from None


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
