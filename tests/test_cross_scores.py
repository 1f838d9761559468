"""Cross-scores (stsbio.study.cross_scores): every shipped normal-seat and unloaded solution
is the best of its strategy's solutions on its own objective, so the unloading comparison
of Table 3 compares the conditions, not two searches of different luck."""
from __future__ import annotations

import pytest

from stsbio.study import load_study
from stsbio.study.cross_scores import CrossScore, cross_checks, cross_scores
from stsbio.study.replay import find_solution, replay


def test_cross_checks_flag_a_sibling_that_scores_better():
    scores = [CrossScore("TP", "normal", "unloaded", 95.8, 71.4, "completed"),
              CrossScore("TP", "unloaded", "normal", 311.9, 629.2, "completed")]
    checks = {c.name: c for c in cross_checks(scores)}
    normal = checks["TP_normal: best of its strategy's solutions on its objective"]
    unloaded = checks["TP_unloaded: best of its strategy's solutions on its objective"]
    assert normal.passed is False and "71.4" in normal.value and "95.8" in normal.value
    assert unloaded.passed is True
    # a sibling with another controller layout is not scored: the check says so, n/a
    nan = CrossScore("AC", "normal", "unloaded", 43.0, float("nan"),
                     "lacks 12 of the objective's parameters")
    (na,) = cross_checks([nan])
    assert na.passed is None and "lacks 12" in na.value


def test_a_solution_scores_its_own_fitness_and_low_seat_is_not_compared():
    """Scored on its own objective a solution gives its own fitness (the cross-score is the
    replay's evaluation, nothing else), and the lower seat, another chair and pose, is not
    cross-scored."""
    study = load_study("sts3d")
    conds = {c.key: c for c in study.conditions if c.strategy == "TP"}
    rps = {k: replay(c, find_solution(c.solution)) for k, c in conds.items()
           if k in ("TP_normal", "TP_low")}
    # the low seat's chair differs: nothing to score
    assert cross_scores(rps, ["TP"]) == []
    # a copy of TP_normal under another key: scores exactly its fitness on TP_normal's objective
    got = cross_scores({"TP_normal": rps["TP_normal"], "TP_twin": rps["TP_normal"]}, ["TP"])
    assert len(got) == 2
    for x in got:
        assert x.fitness == pytest.approx(x.own_fitness, rel=1e-9)
        assert not x.beats_own


@pytest.mark.parametrize("strategy", ["AC", "AS", "AP", "TP"])
def test_shipped_solutions_are_each_the_best_on_their_own_objective(strategy):
    study = load_study("sts3d")
    rps = {c.key: replay(c, find_solution(c.solution)) for c in study.conditions
           if c.strategy == strategy and c.condition in ("normal", "unloaded")}
    scores = cross_scores(rps, [strategy])
    assert {(x.objective, x.solution) for x in scores} == {("normal", "unloaded"),
                                                           ("unloaded", "normal")}
    beaten = [x for x in scores if x.beats_own]
    assert not beaten, beaten
