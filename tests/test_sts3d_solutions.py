"""The 3-D study's shipped solutions (issue 7) still replay as optimized and pass their
acceptance checks: a change to the engine, muscles, controller or measures that moves a
shipped rise shows here, not only in the report."""
from __future__ import annotations

import pytest

from stsbio.study import load_study
from stsbio.study.acceptance import solution_checks
from stsbio.study.analysis import analyze
from stsbio.study.replay import find_solution, replay

#: the conditions whose solution is committed under studies/sts3d/results/ (add each as it lands)
SHIPPED = ("TP_normal", "AS_normal", "TP_unloaded", "AS_unloaded", "AP_normal", "AP_unloaded",
           "TP_low", "AP_low", "AS_low", "AC_normal", "AC_low",
           "AC_unloaded")
#: checks a shipped solution is known to fail, and why (the report says so too): exactly these
#: must fail, so a fix shows here as much as a new failure does
KNOWN_FAILURES: dict = {
    # none since session 39: AC_low's energy from the initial position, 2140 J from session
    # 34 on, is 1985 J to the level its rise makes at 90 % of its height (note 5)
}


@pytest.mark.parametrize("key", SHIPPED)
def test_shipped_solution_replays_and_passes(key):
    study = load_study("sts3d")
    cond = next(c for c in study.conditions if c.key == key)
    sol = find_solution(cond.solution)
    assert sol is not None, f"{cond.solution}: no solution"
    checks = solution_checks(analyze(replay(cond, sol)))
    names = {c.name for c in checks}
    assert {"stands", "no fall", "replay reproduces the optimization",
            "peak vertical GRF"} <= names
    failed = [(c.name, c.value) for c in checks if c.passed is False]
    assert {name for name, _ in failed} == KNOWN_FAILURES.get(key, set()), failed


def test_ap_uses_the_hands_only_on_the_armrests():
    """AP stage 1's best (curriculum) stands with its hands off the armrests from 0.1 s on
    and its forearms on the thighs: push-off on the legs, none on the armrests.  AP's
    "uses the hands" reads the armrests alone, so it fails."""
    from pathlib import Path
    from stsbio.study.replay import Solution
    here = Path(__file__).resolve().parents[1] / "studies" / "sts3d"
    run = here / "curriculum" / "runs" / "AP_normal_stage1"
    study = load_study("sts3d")
    cond = next(c for c in study.conditions if c.key == "AP_normal")
    a = analyze(replay(cond, Solution(run, run / "scenario.toml",
                                      here / "init" / "AP_normal_stage1_best.par")))
    m = a.metrics
    assert min(m["peak_push_off_r_bw"], m["peak_push_off_l_bw"]) >= 0.05
    assert max(m["peak_armrest_r_bw"], m["peak_armrest_l_bw"]) < 0.05
    hands = next(c for c in solution_checks(a) if c.name == "uses the hands")
    assert hands.passed is False and "armrests" in hands.requirement
    # its forearms on the thighs are TP's support, which AP's own check names
    legs = next(c for c in solution_checks(a) if c.name == "keeps the arms off the legs")
    assert legs.passed is False
    assert max(m["peak_arm_on_legs_r_bw"], m["peak_arm_on_legs_l_bw"]) >= 0.05
    assert m["peak_armrest_bw"] == pytest.approx(
        m["peak_armrest_r_bw"] + m["peak_armrest_l_bw"], abs=0.05)
