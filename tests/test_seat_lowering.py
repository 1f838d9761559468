"""stsbio.scenario.seat_lowering: the seat schedule of a search whose seat is lowered as it
stands, its 'stands' test, its objective that reads the seat off the end of each candidate,
the [seat_lowering] section and the loop (the simulation replaced by a stub)."""
from __future__ import annotations

import pickle
import types

import numpy as np
import pytest

from repo_modules import REPO, load


@pytest.fixture()
def tool():
    from stsbio.scenario import seat_lowering
    return seat_lowering


def test_a_generation_that_meets_the_quorum_lowers_the_seat_and_grows_the_step(tool):
    s = tool.SeatSchedule(seat=0.445, target=0.444, step=0.0005)
    assert not s.after(0, n_standing=0, quorum=2, patience=3)
    assert s.seat == 0.445 and s.last_standing is None and s.fails == 1
    assert s.after(1, n_standing=2, quorum=2, patience=3)
    assert s.last_standing == 0.445 and s.fails == 0
    assert s.step == pytest.approx(0.0005 * tool.GROW)
    assert s.seat == pytest.approx(0.445 - 0.0005 * tool.GROW)
    assert not s.at_target
    assert s.after(2, n_standing=5, quorum=2, patience=3)
    assert s.seat == 0.444, "never below the target"
    assert s.after(3, n_standing=2, quorum=2, patience=3) and s.at_target
    assert [h["generation"] for h in s.history] == [0, 1, 2, 3]
    assert [h["standing"] for h in s.history] == [0, 2, 5, 2]


def test_the_step_grows_to_at_most_max_step(tool):
    s = tool.SeatSchedule(seat=0.45, target=0.40, step=tool.MAX_STEP * 0.9)
    s.after(0, 1, 1, 3)
    assert s.step == tool.MAX_STEP and s.seat == pytest.approx(0.45 - tool.MAX_STEP)


def test_patience_spent_halves_the_step_and_goes_back_towards_the_last_seat_that_stood(tool):
    s = tool.SeatSchedule(seat=0.445, target=0.40, step=0.001)
    s.after(0, 1, 1, patience=2)                      # stood on 0.445: next 0.44375
    below = s.seat
    assert not s.after(1, 0, 1, patience=2) and s.seat == below
    assert not s.after(2, 0, 1, patience=2)           # patience spent
    assert s.step == pytest.approx(0.000625) and s.seat == pytest.approx(0.445 - 0.000625)
    assert s.fails == 0 and s.last_standing == 0.445
    for g in range(3, 6):                             # halved to MIN_STEP, never below
        s.after(g, 0, 1, patience=1)
    assert s.step == tool.MIN_STEP and s.seat == pytest.approx(0.445 - tool.MIN_STEP)
    for g in range(6, 9):                             # ... then back on the seat that stood
        s.after(g, 0, 1, patience=1)
        assert s.seat == 0.445 and s.step == tool.MIN_STEP
    assert s.after(9, 1, 1, patience=1)
    assert s.seat == pytest.approx(0.445 - tool.MIN_STEP * tool.GROW)


def test_without_a_seat_that_stood_the_schedule_stays_on_its_first(tool):
    s = tool.SeatSchedule(seat=0.445, target=0.40, step=0.001)
    for g in range(5):
        s.after(g, 0, 1, patience=2)
    assert s.seat == 0.445 and s.step == 0.001 and s.last_standing is None


def test_the_schedule_survives_a_restart(tool, tmp_path):
    s = tool.SeatSchedule(seat=0.445, target=0.40, step=0.001)
    s.after(0, 3, 1, 2)
    s.save(tmp_path / "seat.json")
    assert tool.SeatSchedule.load(tmp_path / "seat.json") == s


def _m(survival=0.0, shortfall=0.0):
    return {"Survival": survival, "stands_through": shortfall, "Wang2012": 1.0}


def test_standing_needs_no_fall_and_the_pelvis_high_enough_from_1_5_s(tool):
    floor = 0.895
    assert tool.standing(_m(shortfall=floor - 0.85), 0.85, floor)
    assert not tool.standing(_m(shortfall=floor - 0.85 + 0.001), 0.85, floor)
    assert tool.standing(_m(shortfall=floor - 0.85 + 0.001), 0.80, floor)
    assert not tool.standing(_m(survival=0.12), 0.80, floor)
    with pytest.raises(ValueError, match="stands_through"):
        tool.standing({"Survival": 0.0}, 0.85, floor)


def test_a_hop_the_report_would_fail_does_not_stand(tool):
    from stsbio.study.acceptance import FLIGHT_MIN
    ok = _m(shortfall=0.0)
    assert tool.standing(dict(ok, flight=FLIGHT_MIN * 0.5), 0.85, 0.895)
    assert not tool.standing(dict(ok, flight=FLIGHT_MIN), 0.85, 0.895)


def test_the_seat_lowering_stage_is_the_ladders_last_step_on_one_seat_with_the_flight_charged():
    import tomllib
    from stsbio.scenario import load_scenario
    gen = load("tools/make_sts3d_scenarios.py")
    stages = REPO / "studies/sts3d/stages"
    lower = tomllib.loads((stages / "AC_low_lower.toml").read_text())
    last = tomllib.loads((stages / "AC_low_r4140.toml").read_text())
    seat, init = gen.SEAT_LOWERING["AC"]
    assert lower["chair"]["seat_height"] == seat and "seat_heights" not in lower["chair"]
    assert lower["controller"]["init"] == init and (stages / init).is_file()
    flight = [m for m in lower["measures"] if m.get("name") == "flight"]
    assert flight == [dict(gen.FLIGHT, weight=20000.0)]
    assert [m for m in lower["measures"] if m.get("name") != "flight"] == last["measures"]
    assert lower["search"] == last["search"]
    assert lower["seat_lowering"] == gen.SEAT_LOWERING_SETTINGS
    assert load_scenario(stages / "AC_low_lower.toml")["seat_lowering"]["to"] == 0.414


def test_on_the_target_the_search_goes_on_until_one_finishes(tool):
    s = tool.SeatSchedule(seat=0.4141, target=0.414, step=0.0005)
    assert s.after(0, 2, 2, 3) and s.seat == 0.414 and not s.at_target
    assert s.after(1, 2, 2, 3) and s.at_target and not s.finished   # stood on the target
    for g in range(2, 10):                          # seat and step stay, whatever stands
        assert not s.after(g, 30, 2, 1, n_finished=0)
    assert s.seat == 0.414 and not s.finished and s.last_standing == 0.414
    assert s.after(10, 5, 2, 3, n_finished=1) and s.finished
    assert s.history[-1] == {"generation": 10, "seat": 0.414, "standing": 5, "finished": 1,
                             "step": s.step}


def test_the_objective_scores_each_candidate_on_the_seat_that_ends_it(tool, monkeypatch):
    from stsbio.scenario import load_scenario
    sc = load_scenario(REPO / "studies/sts3d/stages/AC_low_r4140.toml")
    one = tool.one_seat(sc, 0.4321)
    assert one["chair"]["seat_height"] == 0.4321 and not one["chair"].get("seat_heights")
    lowering = load_scenario(REPO / "studies/sts3d/stages/AC_low_lower.toml")
    assert tool.one_seat(lowering, 0.414)["seat_lowering"]["to"] is None   # a plain scenario
    obj = pickle.loads(pickle.dumps(tool.SeatObjective(sc)))
    seen = []

    class Fake:
        def __init__(self, h):
            self.h = h

        def evaluate(self, x, keep_trajectory):
            seen.append((self.h, list(x), keep_trajectory))
            return types.SimpleNamespace(values={"stands_through": 0.0, "Wang2012": 1.0},
                                         end_time=3.0, fitness=7.0)

    monkeypatch.setattr(obj, "objective", Fake)
    f, m = obj(np.array([1.0, 2.0, 0.43]))
    assert f == 7.0 and m == {"stands_through": 0.0, "Wang2012": 1.0, "end_time": 3.0,
                              "seat": 0.43}
    assert seen == [(0.43, [1.0, 2.0], False)]


def _scenario(tmp_path):
    from stsbio.scenario import load_scenario
    f = tmp_path / "s.toml"
    f.write_text((REPO / "studies/sts3d/stages/AC_low_lower.toml").read_text()
                 .replace('init = "../init/', f'init = "{REPO}/studies/sts3d/init/'))
    return load_scenario(f)


def test_the_section_is_checked_when_the_scenario_loads(tmp_path):
    from stsbio.scenario import ScenarioError, load_scenario
    sc = _scenario(tmp_path)
    assert sc["chair"]["seat_height"] == 0.445 and sc["seat_lowering"]["quorum"] == 0.05
    text = (tmp_path / "s.toml").read_text()
    for bad, worse in (("to = 0.414", "to = 0.46"), ("quorum = 0.05", "quorum = 0.0"),
                       ("patience = 6", "patience = 0")):
        (tmp_path / "b.toml").write_text(text.replace(bad, worse))
        with pytest.raises(ScenarioError, match=r"b\.toml: \[seat_lowering\]"):
            load_scenario(tmp_path / "b.toml")
    (tmp_path / "b.toml").write_text(text.replace('name = "stands_through"', 'name = "x"'))
    with pytest.raises(ScenarioError, match="stands_through"):
        load_scenario(tmp_path / "b.toml")
    (tmp_path / "b.toml").write_text(text.replace("seat_height = 0.445",
                                                  "seat_heights = [0.445, 0.45]"))
    with pytest.raises(ScenarioError, match="seat_height"):
        load_scenario(tmp_path / "b.toml")
    with pytest.raises(ScenarioError, match=r"does not take \[optimizer\] score_start"):
        sc.with_changes(optimizer={"score_start": True})


def test_a_lowering_that_starts_on_its_target_only_waits_for_a_finish(tool, tmp_path):
    """``to`` equal to the first seat is allowed: the seat never moves, a generation that
    meets the quorum puts the schedule at the target, and the first finisher ends it."""
    from stsbio.scenario import load_scenario
    _scenario(tmp_path)
    text = (tmp_path / "s.toml").read_text()
    (tmp_path / "t.toml").write_text(text.replace("to = 0.414", "to = 0.445"))
    assert load_scenario(tmp_path / "t.toml")["seat_lowering"]["to"] == 0.445
    sched = tool.SeatSchedule(seat=0.445, target=0.445, step=0.0005)
    assert not sched.after(0, 0, quorum=2, patience=1) and not sched.at_target
    assert sched.after(1, 2, quorum=2, patience=1) and sched.at_target and sched.seat == 0.445
    assert not sched.after(2, 30, quorum=2, patience=1) and not sched.finished
    assert sched.after(3, 30, quorum=2, patience=1, n_finished=1) and sched.finished


def test_the_loop_lowers_the_seat_finishes_on_the_target_and_resumes(tool, tmp_path,
                                                                    monkeypatch):
    """A stub stands on every seat above 0.4435 m (with the pelvis 0.86 m, the finish
    height, once x[0] < 0.5): the seat goes down to the target (0.444 m), the search
    finishes there, and status.json says finished; a rerun changes nothing."""
    import json
    from stsbio.scenario import objective, optimization, optimize_scenario
    sc = _scenario(tmp_path).with_changes(
        seat_lowering={"to": 0.444, "step": 0.0004, "quorum": 0.25, "stand_height": 0.80,
                       "finish_height": 0.85},
        optimizer={"popsize": 8, "sigma": 0.3, "evaluator": "serial"})
    template = types.SimpleNamespace(names=["a", "b"], free=np.array([True, True]),
                                     mean=np.array([1.0, 1.0]), std=np.array([0.5, 0.5]),
                                     min=np.array([-5.0, -5.0]), max=np.array([5.0, 5.0]))
    monkeypatch.setattr(objective, "SimulationObjective",
                        lambda scenario: types.SimpleNamespace(
                            template=template, free_names=lambda: ["a", "b"],
                            setup=types.SimpleNamespace(notes=())))
    monkeypatch.setattr(optimization, "prepare_folder", lambda scenario, folder: None)
    written = []

    def write_best(o, x, folder, g):
        written.append((folder.name, g))
        for n in ("best.par", "best.sto", "best_measures.json"):
            (folder / n).write_text(f"{g} {list(x)}")

    monkeypatch.setattr(optimization, "write_best", write_best)

    def call(self, x_seat):
        x, h = np.asarray(x_seat[:-1]), float(x_seat[-1])
        up = h > 0.4435
        low = 0.86 if x[0] < 0.5 else 0.82
        return float(np.sum(x ** 2)), {"Survival": 0.0 if up else 0.3, "seat": h,
                                       "stands_through": 0.895 - low if up else 0.895}

    monkeypatch.setattr(tool.SeatObjective, "__call__", call)
    out = tmp_path / "run"
    optimize_scenario(sc, out, progress=False)
    sched = tool.SeatSchedule.load(out / "seat.json")
    assert sched.finished and sched.at_target and sched.seat == 0.444
    seats = [h["seat"] for h in sched.history]
    assert seats[0] == 0.445 and seats == sorted(seats, reverse=True)
    assert written[0][0] == "standing" and written[-1][0] == "finished"
    assert (out / "best.par").read_text() == (out / "finished" / "best.par").read_text()
    assert json.loads((out / "status.json").read_text())["state"] == "finished"
    n = len(sched.history)
    optimize_scenario(sc, out, progress=False)
    assert len(tool.SeatSchedule.load(out / "seat.json").history) == n
