"""stsbio.study.horizon: the replay run past its optimized duration (informational)."""
from __future__ import annotations

import math

from stsbio.study import load_study
from stsbio.study.acceptance import Check, solution_checks
from stsbio.study.analysis import analyze
from stsbio.study.horizon import PAST_WINDOW, PastWindow, past_window
from stsbio.study.replay import find_solution, replay


def test_describe_says_where_it_fell_or_how_low_it_sank():
    fell = PastWindow(3.0, 4.0, 3.875, True, 0.749)
    assert fell.describe() == "falls at 3.88 s (lowest pelvis 0.75 m after 3 s)"
    held = PastWindow(3.0, 4.0, 4.0, False, 0.912)
    assert held.describe() == "runs to 4 s, lowest pelvis 0.91 m after 3 s"
    assert PastWindow(3.0, 4.0, 3.0, True, math.nan).describe() == "falls at 3.00 s"


def test_an_informational_check_is_never_judged():
    c = Check("x", "not asked", None, "falls", informational=True)
    assert c.label == "info" and c.passed is None
    assert Check("x", "r", None, "v").label == "n/a"


def test_tp_normal_falls_within_a_second_after_its_window():
    """TP_normal's solution stands from 1.5 to 3 s (its checks) and falls before 4 s:
    the optimization owes nothing to the time after 3 s.  This measures that; a solution
    re-optimized to stand longer will change it."""
    study = load_study("sts3d")
    cond = next(c for c in study.conditions if c.key == "TP_normal")
    rp = replay(cond, find_solution(cond.solution))
    p = past_window(rp)
    assert p.duration == 3.0 and p.until == 3.0 + PAST_WINDOW
    assert p.fell and 3.0 < p.end_time < 4.0
    assert p.lowest_pelvis < 0.8
    # the replay itself is untouched: 3 s, standing
    assert rp.evaluation.end_time == 3.0 and not rp.evaluation.terminated_early
    checks = {c.name: c for c in solution_checks(analyze(rp))}
    info = checks["keeps standing past the window"]
    assert info.informational and info.label == "info"
    assert info.value == p.describe() and info.value.startswith("falls at 3.")
    assert checks["stands"].passed is True
    assert "keeps standing past the window" not in {
        c.name for c in solution_checks(analyze(rp), past=False)}
