"""Adaptation checks across conditions judge solutions only."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from stsbio.study.acceptance import study_checks


def _a(energy, knee):
    return SimpleNamespace(metrics={"metabolic_energy_J": energy, "peak_knee_load_bw": knee})


def test_a_replayed_run_that_fails_a_check_is_not_judged():
    analyses = {"TP_normal": _a(1400.0, 8.2), "TP_unloaded": _a(1420.0, 6.5),
                "TP_low": _a(1700.0, 8.0), "AS_normal": _a(1440.0, 8.2),
                "AS_unloaded": _a(1400.0, 7.3)}
    failed = {"AS_unloaded": ["stands upright"], "TP_low": []}
    got = {c.name: c for c in study_checks(analyses, ("AS", "TP"), failed)}
    assert got["TP: unloading lowers the knee load"].passed is True
    assert got["TP: low seat costs more"].passed is True
    assert "+21.4 %" in got["TP: low seat costs more"].value
    as_knee = got["AS: unloading lowers the knee load"]
    assert as_knee.passed is None and "AS_unloaded fails stands upright" in as_knee.value
    assert got["AS: low seat costs more"].passed is None
    # without the failures it would have been judged, and failed (-11 %)
    plain = {c.name: c for c in study_checks(analyses, ("AS", "TP"))}
    assert plain["AS: unloading lowers the knee load"].passed is False


def test_the_low_seat_check_says_which_motion_windows_it_compared():
    # the energy runs from the motion's start (the initial position), not the detected onset
    def a(energy, start, end):
        return SimpleNamespace(metrics={"metabolic_energy_J": energy, "peak_knee_load_bw": 6.0,
                                        "motion_start_s": 0.0, "rise_start_s": start,
                                        "rise_end_s": end})
    got = study_checks({"TP_normal": a(1603.0, 0.24, 1.83), "TP_low": a(1454.0, 0.28, 1.35)},
                       ("TP",))
    low = {c.name: c for c in got}["TP: low seat costs more"]
    assert low.passed is False
    assert low.value == "1603 -> 1454 J (-9.3 %; over 0.00-1.83 s and 0.00-1.35 s)"


def test_a_run_failing_any_check_is_not_a_solution_in_table3():
    from stsbio.study.report import REPLAYED, solution_state
    assert solution_state([]) == REPLAYED
    # a rise that stands but overshoots the GRF range is no solution, in Table 3 as in the
    # adaptation checks (study_checks drops any condition with failed checks)
    state = solution_state(["peak vertical GRF"])
    assert state.startswith(f"{REPLAYED}, not a solution")
    assert "peak vertical GRF" in state


def test_force_filter_removes_contact_chatter_not_a_push():
    import numpy as np
    from stsbio.study.analysis import force_filter
    t = np.arange(0, 3, 0.0005)
    push = 0.3 * np.exp(-((t - 1.2) / 0.15) ** 2)            # a 0.3 BW push over ~0.3 s
    spike = np.where(np.abs(t - 0.5) < 0.002, 1.8, 0.0)       # a 4 ms 1.8 BW impact
    chatter = 0.1 * np.sin(2 * np.pi * 300 * t)               # 300 Hz contact chatter
    f = force_filter(t, push + spike + chatter)
    assert abs(f.max() - 0.3) < 0.03                          # the push survives
    assert f[np.abs(t - 0.5) < 0.05].max() < 0.3              # the spike does not
    assert np.allclose(force_filter(t[:5], push[:5]), push[:5])   # too short: unchanged
    step = np.where((t > 1.0) & (t < 1.5), 0.2, 0.0)          # a contact that lets go
    assert force_filter(t, step).min() >= 0.0


def test_curves_of_a_run_that_is_no_solution_say_so():
    from stsbio.study.figures import _style
    assert _style("low", True)[0] == "low"
    label, style = _style("low", False)
    assert label == "low (not a solution)" and style["alpha"] < 1


def test_longest_flight_is_the_longest_stretch_without_ground_force():
    from types import SimpleNamespace as NS
    from stsbio.study.acceptance import FLIGHT_MIN, _longest_flight
    t = np.arange(0.0, 1.0, 0.001)
    grf = np.zeros((t.size, 3))
    grf[:, 1] = 700.0
    grf[100:103, 1] = 0.0                    # 3 ms of chatter
    grf[500:543, 1] = 1.0                    # a 43 ms hop (below 0.01 BW)
    rec = NS(t=t, grf=grf, body_weight=700.0)
    assert _longest_flight(rec) == pytest.approx(0.043)
    grf[500:543, 1] = 700.0
    assert _longest_flight(rec) == pytest.approx(0.003) and _longest_flight(rec) < FLIGHT_MIN
    grf[-5:, 1] = 0.0                        # ending in the air counts to the end
    assert _longest_flight(rec) == pytest.approx(0.005)


def test_tp_low_session12_candidate_hops_and_is_not_a_solution():
    """TP_low's session-12 candidate (risecapture's generation-118 best, then
    results/TP_low) passes every other check at 0.414 m but leaves the ground for 43 ms at
    the end of its rise: a hop, not a sit-to-stand.  TP_low's solution came from it in
    three more runs that shortened the flight (FlightTime)."""
    from pathlib import Path
    from stsbio.study import load_study
    from stsbio.study.acceptance import solution_checks
    from stsbio.study.analysis import analyze
    from stsbio.study.replay import Solution, replay
    here = Path(__file__).resolve().parents[1] / "studies" / "sts3d"
    run = here / "curriculum" / "runs" / "TP_low_r4140_risecapture_run1"
    cond = load_study("sts3d").condition("TP", "low")
    rp = replay(cond, Solution(run, run / "scenario.toml",
                               here / "init" / "TP_low_r4140_risecapture_gen118_best.par"))
    checks = solution_checks(analyze(rp), past=False)
    failed = [c.name for c in checks if c.passed is False]
    assert failed == ["feet stay on the ground"]
    fly = next(c for c in checks if c.name == "feet stay on the ground")
    assert 40.0 <= float(fly.value.split()[1]) <= 47.0
    # the scenarios' FlightTime measure reads the same record the same way
    from stsbio.measures import make_measure
    flight = make_measure({"type": "FlightTime", "start_time": 0.5, "weight": 5000.0})
    assert flight.value(rp.evaluation.record) * 1000 == pytest.approx(
        float(fly.value.split()[1]), abs=0.05)
