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
SHIPPED = ("TP_normal",)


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
    assert not failed, failed
