"""Write the run chains that made the 3-D study's shipped solutions as stage scenarios.

    python tools/make_sts3d_chains.py

Each shipped solution came from a chain of runs, each warm-started from the one before's
best, some after a change made by hand (VAS gains scaled, only one controller state
searched, the arms quieted; curriculum/runs/README.md).  The runs' scenarios as they ran
are kept (curriculum/runs/<run>/scenario.toml, results/<solution>/scenario.toml), each
naming the start file it read (init/*.par).  This writes each chain as stage scenarios,
studies/sts3d/stages/chains/<solution>_<k>.toml: the run's scenario, started from the
chain step before's ``results/<step>/best.par`` (the first from its root), with the hand
change declared in ``[search]`` (stsbio.control.search_space) and ``max_generations`` the
generations it ran.  study.toml lists them as each condition's ``stages`` and ``final``, so
``stsbio study --optimize`` reruns the chains rather than only the condition scenarios.
tests/test_sts3d_chains.py checks that every step, started from the best the historical run
before it found (``committed``), starts exactly where that run started.

Not bit-identical reruns: some runs were resumed with a changed scenario (a measure added
mid-run) or stopped by hand, and the roots came from curricula that are not declared here
(curriculum/runs/README.md): TP_normal's and AS_normal's starts from the AC and AS
curricula, TP_low's from the seat-robust ladder (TP_normal's solution lowered to 0.414 m
step by step, sessions 10-11); AP_low's root is TP_low's ground2 run's best
(init/TP_low_r4140_ground2_best.par, the TP_low it started from), AS_low's a step of
AP_low's chain, AC_normal's TP_unloaded's solution (with the AC curriculum's arms),
AC_low's AC_normal's lowered down AC's seat ladder to 0.445 m.  TP_normal, AS_normal and
AP_normal were searched on in session 25: AP_normal's root is TP_normal's first run's best
(init/TP_normal_run1_best.par), AS_unloaded's AS_normal's and
AP_unloaded's AP_normal's (init/<S>_normal_run1_best.par), the starts they had, so a rerun
starts them there, not from the rerun normal-seat solution.  AC's and TP's normal-seat and
unloaded solutions share their chains up to session 27, whose searches alternated between
the two conditions (each from the other's newest best; the report's cross-scores).  AC_low's feet5 and feet6
started from the search mean of the run before (tools/mean_par.py) where a rerun starts
from that run's best.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from make_sts3d_scenarios import TRUNK_STDS as TRUNK  # noqa: E402
from make_sts3d_scenarios import vas_scale as _vas  # noqa: E402

from stsbio.scenario import load_scenario  # noqa: E402

STUDY = Path(__file__).resolve().parent.parent / "studies" / "sts3d"
OUT = STUDY / "stages" / "chains"


@dataclass(frozen=True)
class Step:
    run: str                  # the run's scenario as it ran: curriculum/runs/<run> or results/<run>
    generations: int          # how many it ran (status.json)
    committed: str            # its best, as committed (what the next run started from)
    search: dict = field(default_factory=dict)   # the hand change before it ([search])
    template_std: bool = False  # its start file had the template's stds (a tool wrote it)


def _wide_search(solution: str, searched_on: bool = False) -> Step:
    """Sessions 30-32's step of five chains: the lean's and the rise's parameters and both
    state durations searched wider (population 96, sigma 0.15, 80 generations, the arms held;
    the ``[search]`` section is in the run's own scenario.toml).  The chain's last step in
    ``results/<S>``; once that solution was searched on, the run moved to
    ``curriculum/runs/<S>_wide96_run1`` with its best kept as ``init/<S>_wide96_best.par``."""
    if searched_on:
        return Step(f"curriculum/runs/{solution}_wide96_run1", 80,
                    f"init/{solution}_wide96_best.par")
    return Step(f"results/{solution}", 80, f"results/{solution}/best.par")


def _shaping_stage(solution: str, generations: int, own_generations: int,
                   term: str = "chatter", searched_on: bool = False, run: int = 1) -> tuple:
    """Sessions 36-39's two steps of a chain: the solution's objective plus a shaping term
    (``chatter``: an ``ActivationChatter`` term; ``seat_off``: SeatOffTime charged more;
    ``stand_through``: a second PelvisHeight term, the stand state searched at sigma 0.2;
    curriculum/runs/<S>_<term>_run<N>, its best kept as ``init/<S>_<term>_run<N>_best.par``;
    N counts the stages of one term on one solution), then its own objective from that best,
    the shipped ``results/<S>`` (tools/search_on.py writes both runs).  Once that solution
    was searched on again, its run moved to ``curriculum/runs/<S>_after_<term>_run<N>``
    with its best kept as ``init/<S>_after_<term>_run<N>_best.par``."""
    name = f"{solution}_{term}_run{run}"
    after = f"{solution}_after_{term}_run{run}"
    own = (Step(f"curriculum/runs/{after}", own_generations, f"init/{after}_best.par")
           if searched_on else
           Step(f"results/{solution}", own_generations, f"results/{solution}/best.par"))
    return (Step(f"curriculum/runs/{name}", generations, f"init/{name}_best.par"), own)


#: TP's runs before session 27's last two: TP_normal's first run, the knee penalty's runs to
#: session 26's TP_unloaded, and TP_normal searched on from it
_TP_S27 = (
    Step("curriculum/runs/TP_normal_run1", 100, "init/TP_normal_run1_best.par"),
    Step("curriculum/runs/TP_unloaded_run1", 75, "init/TP_unloaded_run1_best.par"),
    Step("curriculum/runs/TP_unloaded_run3", 70, "init/TP_unloaded_run3_best.par",
         {"scale": _vas(0.5)}),
    Step("curriculum/runs/TP_unloaded_run4", 76, "init/TP_unloaded_run4_best.par"),
    # searched on (session 26): run 5 on run 4's scenario, then today's from the best of its
    # trail there (generation 31), run 6 rerun to its generation 26
    Step("curriculum/runs/TP_unloaded_run5", 60, "init/TP_unloaded_run5_gen31_best.par"),
    Step("curriculum/runs/TP_unloaded_run6_gen26", 27, "init/TP_unloaded_run6_gen26_best.par"),
    # session 27's cross-scores: TP_normal searched on from it (its third run)
    Step("curriculum/runs/TP_normal_run3", 60, "init/TP_normal_run3_best.par"))

#: session 27's TP_unloaded (run 7), from which TP_normal was searched on
_TP_UNLOADED_RUN7 = Step("curriculum/runs/TP_unloaded_run7", 60,
                         "init/TP_unloaded_run7_best.par")

#: AC's runs to session 15's AC_unloaded: TP_unloaded's rise with the AC curriculum's arms,
#: then the knee penalty, then the rise's VAS x 0.8
_AC_UNLOADED_S15 = (
    Step("curriculum/runs/AC_normal_from_TP_unloaded_run1", 150,
         "init/AC_normal_from_TP_unloaded_run1_best.par",
         {"arms_from": "../../init/AC_normal_stand_best.par"}),
    Step("curriculum/runs/AC_unloaded_from_TP_unloaded_run1", 100,
         "init/AC_unloaded_from_TP_unloaded_run1_best.par"),
    Step("curriculum/runs/AC_unloaded_from_TP_unloaded_vas", 100,
         "init/AC_unloaded_from_TP_unloaded_vas_best.par", {"scale": _vas(0.8)}))
#: session 27's cross-scores: AC_normal (every parameter) and AC_unloaded searched in turn
_AC_S27 = (
    *_AC_UNLOADED_S15,
    Step("curriculum/runs/AC_normal_all_run2", 60, "init/AC_normal_all_run2_best.par"),
    Step("curriculum/runs/AC_unloaded_from_AC_normal_run2", 60,
         "init/AC_unloaded_from_AC_normal_run2_best.par"))

#: TP_unloaded's chain to its session-37 solution, from which TP_normal was searched too
_TP_UNLOADED_S37 = (
    *_TP_S27, _TP_UNLOADED_RUN7,
    # session 28: a shaping stage (the mass centre over the feet), then the objective
    Step("curriculum/runs/TP_unloaded_lean_over_feet_run2", 40,
         "init/TP_unloaded_lean2_best.par"),
    Step("curriculum/runs/TP_unloaded_run8", 100, "init/TP_unloaded_run8_best.par"),
    _wide_search("TP_unloaded", searched_on=True),   # session 30
    # session 37: the reflex chatter charged, then searched on
    *_shaping_stage("TP_unloaded", 60, 60, searched_on=True))

#: solution -> (root start, the steps in order; the last is the solution's own run)
CHAINS = {
    # TP_normal and TP_unloaded (session 27): the normal-seat and unloaded searches
    # alternated from the other's newest best until each scored best on its own objective
    # (TP_normal's run 2, session 25's, is curriculum/runs/TP_normal_run2)
    # session 37: TP_normal searched from TP_unloaded's newest best (session 36's TP_normal,
    # curriculum/runs/TP_normal_run5, came from session 27's TP_unloaded run 7 by way of
    # curriculum/runs/TP_normal_run4 and TP_normal_chatter_run1)
    "TP_normal": ("init/AS_normal_stage2_best.par", (
        *_TP_UNLOADED_S37,
        Step("results/TP_normal", 60, "results/TP_normal/best.par"))),
    "AS_normal": ("init/AS_normal_stage6_best.par", (
        Step("curriculum/runs/AS_normal_run1", 76, "init/AS_normal_run1_best.par",
             {"arm_std": 0.1}, True),
        # searched on (session 25); run 3 started from run 2's generation-199 best, the
        # best of its trail on today's AS_normal.toml (run 2's own best fell short of 0.88 m)
        Step("curriculum/runs/AS_normal_run2", 254, "init/AS_normal_run2_gen199_best.par"),
        Step("curriculum/runs/AS_normal_run3", 111, "init/AS_normal_run3_best.par"),
        _wide_search("AS_normal", searched_on=True),   # session 31
        # session 36: the reflex chatter charged, then searched on
        *_shaping_stage("AS_normal", 60, 60, searched_on=True),
        # session 40: the stand state and the rise's duration searched wider, asked to
        # rise through its level (the run's [search] section), then searched on
        *_shaping_stage("AS_normal", 60, 40, term="stand_through"))),
    "AP_normal": ("init/TP_normal_run1_best.par", (
        Step("curriculum/runs/AP_normal_quiet_run1", 65, "init/AP_normal_quiet_run1_best.par",
             {"quiet_arms": True, "arm_std": 0.1}, True),
        Step("curriculum/runs/AP_normal_run1", 63, "init/AP_normal_run1_best.par"),
        Step("curriculum/runs/AP_normal_run2", 299, "init/AP_normal_run2_best.par"),  # searched on
        _wide_search("AP_normal", searched_on=True),   # session 31
        # session 34: searched on, every parameter (150 generations)
        Step("curriculum/runs/AP_normal_run3", 150, "init/AP_normal_run3_best.par"),
        # session 37: the reflex chatter charged, then searched on
        *_shaping_stage("AP_normal", 70, 60, searched_on=True),
        # session 38: the seat-off time charged more, then searched on
        *_shaping_stage("AP_normal", 40, 40, term="seat_off", searched_on=True),
        # session 39: the stand state and the rise's duration searched wider, asked to
        # rise through its pause (the run's [search] section), then searched on
        *_shaping_stage("AP_normal", 100, 40, term="stand_through", searched_on=True),
        # the same again from that solution, the pelvis asked 1 cm higher from 1.6 s
        *_shaping_stage("AP_normal", 60, 40, term="stand_through", run=2))),
    "TP_unloaded": ("init/AS_normal_stage2_best.par", (
        *_TP_UNLOADED_S37,
        *_shaping_stage("TP_unloaded", 40, 40, term="seat_off"))),   # session 39
    "AS_unloaded": ("init/AS_normal_run1_best.par", (
        Step("curriculum/runs/AS_unloaded_run1", 198, "init/AS_unloaded_run1_best.par"),
        Step("curriculum/runs/AS_unloaded_run2", 44, "init/AS_unloaded_run2_best.par",
             {"scale": _vas(0.5)}),
        Step("curriculum/runs/AS_unloaded_run3", 41, "init/AS_unloaded_run3_best.par"),
        _wide_search("AS_unloaded", searched_on=True),   # session 32
        # session 35: searched on, every parameter (100 generations)
        Step("results/AS_unloaded", 100, "results/AS_unloaded/best.par"))),
    "AP_unloaded": ("init/AP_normal_run1_best.par", (
        Step("curriculum/runs/AP_unloaded_run1", 28, "init/AP_unloaded_run1_best.par"),
        Step("curriculum/runs/AP_unloaded_run2", 113, "init/AP_unloaded_run2_best.par",
             {"scale": _vas(0.65)}),
        Step("curriculum/runs/AP_unloaded_run3", 101, "init/AP_unloaded_run3_best.par",
             {"scale": _vas(0.6)}),
        Step("curriculum/runs/AP_unloaded_run4", 229, "init/AP_unloaded_run4_best.par"),
        Step("curriculum/runs/AP_unloaded_stand_run1", 17, "init/AP_unloaded_stand_best.par",
             {"states": ["P3"], "std": TRUNK}, True),
        Step("curriculum/runs/AP_unloaded_rise_run2_gen14", 26,
             "init/AP_unloaded_rise_run2_gen14_best.par",
             {"scale": {r"^P2\.RF[.-]": 0.5}, "states": ["P2"]}, True),
        _wide_search("AP_unloaded", searched_on=True),   # session 31
        # session 35: searched on, every parameter (80 generations)
        Step("curriculum/runs/AP_unloaded_run8", 80, "init/AP_unloaded_run8_best.par"),
        # session 37: the reflex chatter charged, then searched on
        *_shaping_stage("AP_unloaded", 60, 60, searched_on=True),
        # session 40: every parameter (use_init_std = false)
        Step("results/AP_unloaded", 60, "results/AP_unloaded/best.par"))),
    "TP_low": ("init/TP_low_r4140_restand_best.par", (
        Step("curriculum/runs/TP_low_r4140_balance3_run1", 28,
             "init/TP_low_r4140_balance3_best.par", {"states": ["P3"], "std": TRUNK}, True),
        Step("curriculum/runs/TP_low_r4140_risecapture_run1", 120,
             "init/TP_low_r4140_risecapture_gen118_best.par",
             {"states": ["P2", "P3"], "std": TRUNK}, True),
        Step("curriculum/runs/TP_low_r4140_noflight_run1", 58,
             "init/TP_low_r4140_noflight_best.par", {"states": ["P2", "P3"], "std": TRUNK}, True),
        Step("curriculum/runs/TP_low_r4140_ground_run1", 172, "init/TP_low_r4140_ground_best.par",
             {"states": ["P2", "P3"], "std": TRUNK}, True),
        Step("curriculum/runs/TP_low_r4140_ground2_run1", 100,
             "init/TP_low_r4140_ground2_best.par"),   # ground2
        # session 32: the lean and rise searched wider (population 48, the arms held)
        Step("curriculum/runs/TP_low_wide48_run1", 50, "init/TP_low_wide48_best.par"),
        # session 34: searched on, every parameter (100 generations)
        Step("curriculum/runs/TP_low_searched_on_run1", 100,
             "init/TP_low_searched_on_run1_best.par"),
        # session 38: the reflex chatter charged, then searched on
        *_shaping_stage("TP_low", 60, 60))),
    # AP from TP_low's rise (the strategy transfer, tools/make_sts3d_scenarios.py
    # TRANSFER_STAGES); run 1 (the forearms on the thighs) was a dead end, run 2 restarted
    "AP_low": ("init/TP_low_r4140_ground2_best.par", (
        Step("curriculum/runs/AP_low_from_TP_run2", 85, "init/AP_low_from_TP_run2_best.par"),
        Step("curriculum/runs/AP_low_from_TP_run3", 47, "init/AP_low_from_TP_run3_best.par"),
        Step("curriculum/runs/AP_low_from_TP_run4", 30, "init/AP_low_from_TP_run4_best.par"),
        Step("curriculum/runs/AP_low_from_TP_run5", 101, "init/AP_low_from_TP_run5_best.par"),
        Step("curriculum/runs/AP_low_from_TP_push_run1", 35,
             "init/AP_low_from_TP_push_best.par"),
        Step("curriculum/runs/AP_low_from_TP_peak_run1", 80,
             "init/AP_low_from_TP_peak_best.par"),   # peak
        # session 32: the lean and rise searched wider (population 48, the arms held)
        Step("curriculum/runs/AP_low_wide48_run1", 50, "init/AP_low_wide48_run1_best.par"),
        # session 37: the reflex chatter charged, then searched on
        *_shaping_stage("AP_low", 60, 40))),
    # AC_normal and AC_unloaded (session 27): from session 15's AC_unloaded, the normal-seat
    # and unloaded searches alternated from the other's newest best until each scored best
    # on its own objective (session 26's AC_normal is curriculum/runs/AC_normal_all_run1)
    "AC_normal": ("init/TP_unloaded_run4_best.par", (
        *_AC_S27,
        Step("curriculum/runs/AC_normal_all_run3", 60, "init/AC_normal_all_run3_best.par"),
        # session 36: the reflex chatter charged, then searched on
        *_shaping_stage("AC_normal", 80, 60, searched_on=True),
        # session 38: the seat-off time charged more, then searched on
        *_shaping_stage("AC_normal", 40, 40, term="seat_off"))),
    "AC_unloaded": ("init/TP_unloaded_run4_best.par", (
        *_AC_S27,
        Step("curriculum/runs/AC_normal_all_run3", 60, "init/AC_normal_all_run3_best.par"),
        Step("curriculum/runs/AC_unloaded_from_AC_normal_run3", 60,
             "init/AC_unloaded_from_AC_normal_run3_best.par"),
        # session 29: the lean (P1) and both durations searched too
        Step("curriculum/runs/AC_unloaded_lean_run1", 400, "init/AC_unloaded_lean_run1_best.par"),
        # session 37: the reflex chatter charged, then searched on
        *_shaping_stage("AC_unloaded", 60, 60, searched_on=True),
        # session 38: the seat-off time charged more, then searched on
        *_shaping_stage("AC_unloaded", 40, 40, term="seat_off"))),
    # AS from AP_low's run 4 (a low-seat rise with no arm support; run 1 resumed twice)
    "AS_low": ("init/AP_low_from_TP_run4_best.par", (
        Step("curriculum/runs/AS_low_from_AP_run1", 247, "init/AS_low_from_AP_run1_best.par"),
        Step("curriculum/runs/AS_low_from_AP_stand_run1", 33,
             "init/AS_low_from_AP_stand_best.par"),
        Step("curriculum/runs/AS_low_from_AP_lift_run1", 60, "init/AS_low_from_AP_lift_best.par"),
        Step("curriculum/runs/AS_low_from_AP_upright_run1", 30,
             "init/AS_low_from_AP_upright_best.par"),   # upright
        # session 32: every state's arm parameters searched, the rest held ([search] in
        # the run's scenario.toml)
        Step("curriculum/runs/AS_low_arms_run1", 120, "init/AS_low_arms_run1_best.par"),
        # sessions 37-38: the reflex chatter charged, then searched on
        *_shaping_stage("AS_low", 50, 40))),
    # AC_normal's solution down AC's seat ladder to 0.445 m (its root), then the seat lowered
    # under one search to 0.4368 m, the feet drawn back under the seat (feet, feet3, feet4:
    # down to the study's 0.414 m), restarts there from the search's mean (feet5, feet6)
    # until one candidate finished, and the final stage from it, the trunk targets shifted
    "AC_low": ("init/AC_low_r4450_best.par", (
        Step("curriculum/runs/AC_low_lower_run4", 596, "init/AC_low_lower_run4_best.par"),
        Step("curriculum/runs/AC_low_feet_run1", 585, "init/AC_low_feet_run1_gen565_best.par"),
        Step("curriculum/runs/AC_low_feet3_run1", 349, "init/AC_low_feet3_run1_best.par"),
        Step("curriculum/runs/AC_low_feet4_run1", 213, "init/AC_low_feet4_run1_mean.par"),
        Step("curriculum/runs/AC_low_feet5_run1", 188, "init/AC_low_feet5_run1_mean.par"),
        Step("curriculum/runs/AC_low_feet6_run1", 295, "init/AC_low_feet6_run1_best.par"),
        Step("curriculum/runs/AC_low_feet6_final_run1", 60, "init/AC_low_feet6_final_best.par"),
        # session 34: searched on, every parameter but the arms' (150 generations, resumed
        # to 300)
        Step("curriculum/runs/AC_low_searched_on_run1", 300, "init/AC_low_searched_on_best.par"),
        # session 35: the energy charged 25x, the arms searched too (150 generations), then
        # AC_low's own objective searched on from its best (100 generations)
        Step("curriculum/runs/AC_low_energy_run1", 150, "init/AC_low_energy_best.par"),
        Step("curriculum/runs/AC_low_searched_on_run2", 100,
             "init/AC_low_searched_on_run2_best.par"),
        # session 39: the stand state and the rise's duration searched wider, asked to
        # rise on from 1.6 s (the run's [search] section), then searched on; and again, the
        # pelvis asked 1 cm higher from 1.65 s
        *_shaping_stage("AC_low", 50, 40, term="stand_through", searched_on=True),
        *_shaping_stage("AC_low", 50, 40, term="stand_through", run=2, searched_on=True),
        # and a third time, the pelvis asked at least 0.93 m from 1.7 s
        *_shaping_stage("AC_low", 50, 40, term="stand_through", run=3))),
}


def step_name(solution: str, k: int, steps) -> str:
    """The chain step's scenario name (its results folder); the last is the solution's."""
    return solution if k == len(steps) else f"{solution}_chain{k}"


def chain_scenarios(solution: str) -> list:
    """The chain's steps as scenarios (in stages/chains/, not yet written)."""
    root, steps = CHAINS[solution]
    out, start = [], f"../../{root}"
    for k, st in enumerate(steps, start=1):
        ran = load_scenario(STUDY / st.run / "scenario.toml")
        name = step_name(solution, k, steps)
        sc = ran.with_changes(name=name, controller={
            "init": start, **({"use_init_std": False} if st.template_std else {})},
            search=st.search, optimizer={"max_generations": st.generations})
        out.append(sc)
        start = f"../../results/{name}/best.par"
    return out


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    head = ("# {}: written by tools/make_sts3d_chains.py from {} (the run as it ran); "
            "edit that tool, not this file.\n")
    for solution, (_, steps) in CHAINS.items():
        for st, sc in zip(steps, chain_scenarios(solution)):
            path = OUT / f"{sc.name}.toml"
            path.write_text(head.format(sc.name, st.run) + sc.to_toml())
            print(path)


if __name__ == "__main__":
    main()
