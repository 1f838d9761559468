"""stsbio.study.fitness_terms: a solution's fitness split into effort and the rest."""
from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from stsbio.measures import CubedMuscleActivation, PelvisHeight, Wang2012
from stsbio.study import load_study
from stsbio.study.fitness_terms import fitness_terms
from stsbio.study.replay import find_solution, replay


def _replay(scores, measures):
    fitness = sum(scores.values())
    return SimpleNamespace(setup=SimpleNamespace(measures=measures),
                           evaluation=SimpleNamespace(fitness=fitness, scores=scores))


def test_effort_is_the_effort_measures_share_summed_over_seats():
    measures = [Wang2012(weight=0.002), CubedMuscleActivation(weight=10.0),
                PelvisHeight(min_height=0.9, name="stands_through")]
    scores = {"0.417:Wang2012": 2.0, "0.414:Wang2012": 3.0, "0.417:CubedMuscleActivation": 1.0,
              "0.417:stands_through": 30.0, "0.414:stands_through": 60.0, "0.414:x": 0.0}
    t = fitness_terms(_replay(scores, measures))
    assert t.fitness == 96.0 and t.effort == 6.0
    assert t.effort_share == pytest.approx(6.0 / 96.0)
    assert t.largest == (("stands_through", 90.0), ("Wang2012", 5.0),
                         ("CubedMuscleActivation", 1.0))          # zero terms left out
    assert t.describe(2) == ("fitness 96, of which effort 6 (6.2 %); largest: "
                             "stands_through 90, Wang2012 5")


def test_a_zero_fitness_has_no_share():
    t = fitness_terms(_replay({"Wang2012": 0.0}, [Wang2012()]))
    assert t.effort == 0.0 and math.isnan(t.effort_share)


def test_tp_normals_fitness_is_mostly_its_seat_off_penalty_not_effort():
    """Measured on the shipped TP_normal: the effort measures make about 12 % of its
    fitness; its largest term is the seat-off time penalty (23.3 of 42.4)."""
    study = load_study("sts3d")
    c = next(c for c in study.conditions if c.key == "TP_normal")
    t = fitness_terms(replay(c, find_solution(c.solution)))
    assert t.effort == pytest.approx(sum(v for k, v in t.largest if k in (
        "Wang2012", "CubedMuscleActivation", "MotorTorque")))
    assert sum(v for _, v in t.largest) == pytest.approx(t.fitness, rel=1e-9)
    assert t.effort_share < 0.15 and t.largest[0][0] == "SeatOffTime"
