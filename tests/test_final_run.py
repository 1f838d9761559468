"""Final runs (thesis 3.4, stsbio.scenario.final_run): effort alone, every other measure
held at the score the start has on it."""
from __future__ import annotations

import math
import pickle

import pytest

from scenario_cases import write_short_scenario
from stsbio.scenario import ScenarioError, SimulationObjective, load_scenario
from stsbio.scenario.final_run import held_scores

EFFORT = ("CubedMuscleActivation", "Wang2012")


def test_held_scores_keep_effort_and_charge_only_the_excess_over_start_and_margin():
    start = {"Wang2012": 5.0, "GRF_peak": 2.0, "0.44:SeatOffTime": 1.0}
    now = {"Wang2012": 4.0, "GRF_peak": 2.7, "0.44:SeatOffTime": 0.5}
    out = held_scores(now, start, {"Wang2012", "SeatOffTime"}, factor=10.0, margin=0.5)
    assert held_scores(now, start, (), 10.0, margin=0.5, tolerance=0.1)["GRF_peak"] == \
        pytest.approx(0.0)                                     # 2.7 <= 2.0 + 0.5 + 0.2
    assert out == {"Wang2012": 4.0, "GRF_peak": pytest.approx(2.0),   # 10 x (2.7-2.0-0.5)
                   "0.44:SeatOffTime": 0.5}                        # a seat's effort key
    better = held_scores({"Wang2012": 4.0, "GRF_peak": 1.0, "0.44:SeatOffTime": 0.5}, start,
                         {"Wang2012", "SeatOffTime"}, factor=10.0)
    assert better["GRF_peak"] == 0.0                                  # no reward below start
    assert held_scores({"GRF_peak": math.inf}, start, (), 10.0)["GRF_peak"] == math.inf
    with pytest.raises(KeyError, match="'knee_load' has no score at the start"):
        held_scores({"knee_load": 1.0}, start, (), 10.0)


@pytest.fixture()
def short(tmp_path):
    return load_scenario(write_short_scenario(tmp_path))


def test_a_final_run_starts_at_its_effort_and_charges_a_worsened_penalty(short):
    plain = SimulationObjective(short)
    held = SimulationObjective(short.with_changes(final={"hold": True, "hold_margin": 0.0,
                                                            "hold_tolerance": 0.0}))
    start = plain.evaluate()
    ev = held.evaluate()
    assert start.scores["PelvisHeight"] > 0                      # a penalty to hold
    assert ev.fitness == pytest.approx(sum(start.scores[k] for k in EFFORT), rel=1e-12)
    assert ev.raw_scores == start.scores and ev.scores["PelvisHeight"] == 0.0
    out = ev.to_json()["measures"]["PelvisHeight"]
    assert out["score"] == 0.0 and out["raw_score"] == start.scores["PelvisHeight"]
    assert "raw_score" not in start.to_json()["measures"]["PelvisHeight"]

    t = plain.template
    worse = None
    for shift in (0.3, -0.3):
        x = {n: t[n] for n in t.names}
        x["P1.VAS.C0"] += shift
        moved = plain.evaluate(x)
        if moved.scores["PelvisHeight"] > start.scores["PelvisHeight"]:
            worse = x, moved
            break
    assert worse is not None, "neither shift worsened the pelvis-height penalty"
    x, moved = worse
    ev = held.evaluate(x)
    excess = moved.scores["PelvisHeight"] - start.scores["PelvisHeight"]
    assert ev.scores["PelvisHeight"] == pytest.approx(10.0 * excess, rel=1e-12)
    assert ev.fitness == pytest.approx(10.0 * excess + sum(moved.scores[k] for k in EFFORT),
                                       rel=1e-12)
    for room in ({"hold_margin": 2 * excess, "hold_tolerance": 0.0},
                 {"hold_margin": 0.0, "hold_tolerance": 2 * excess / start.scores["PelvisHeight"]}):
        roomy = SimulationObjective(short.with_changes(final={"hold": True, **room}))
        assert roomy.evaluate(x).scores["PelvisHeight"] == 0.0   # within the margin

    again = pickle.loads(pickle.dumps(held))                      # what a process pool gets
    assert again(x)[0] == pytest.approx(ev.fitness, rel=1e-12)


def test_a_final_run_on_several_seats_holds_each_seats_scores(short):
    sc = short.with_changes(chair={"seat_heights": [0.514, 0.49]}, final={"hold": True})
    ev = SimulationObjective(sc).evaluate()
    assert set(ev.scores) == set(ev.raw_scores) and "0.49:PelvisHeight" in ev.scores
    assert ev.fitness == pytest.approx(sum(v for k, v in ev.raw_scores.items()
                                           if k.endswith(EFFORT)), rel=1e-12)


def test_the_final_section_is_written_only_when_set_and_checked(short, tmp_path):
    assert "[final]" not in short.to_toml()
    text = short.with_changes(final={"hold": True}).to_toml()
    assert ("[final]\nhold = true\nhold_factor = 10.0\nhold_margin = 0.5\n"
            "hold_tolerance = 0.02\n") in text
    p = tmp_path / "bad.toml"
    p.write_text(short.to_toml() + "\n[final]\nhold = true\nhold_factor = 0\n")
    with pytest.raises(ScenarioError, match=r"bad\.toml: \[final\] hold_factor = 0.0"):
        load_scenario(p)
    p.write_text(short.to_toml() + "\n[final]\nhold = 1\n")
    with pytest.raises(ScenarioError, match=r"bad\.toml: \[final\] hold = 1: expected bool"):
        load_scenario(p)


def test_the_studys_final_run_scenarios_are_the_tools_and_start_from_the_shipped_solutions():
    """studies/sts3d/stages/final/<S>.toml (tools/make_sts3d_final.py): the shipped
    solution's own scenario, held, started from a copy of its best."""
    from repo_modules import REPO, load
    tool = load("tools/make_sts3d_final.py")
    for solution in tool.SOLUTIONS:
        path = tool.HERE / "stages" / "final" / f"{solution}.toml"
        assert path.read_text() == tool.final_scenario(solution), path
        sc = load_scenario(path)
        assert sc["final"]["hold"] and sc["search"]["states"] == []
        start = sc.path(sc["controller"]["init"])
        shipped = REPO / "studies" / "sts3d" / "results" / solution
        assert start.read_bytes() == (shipped / "best.par").read_bytes(), solution
        assert sc.measures == load_scenario(shipped / "scenario.toml").measures
