"""tools/run_seat_ladder.py: the ladder's steps, its 'stands on every seat' test and its
chunked runs that stop once the best stands (the optimizer replaced by a stub)."""
from __future__ import annotations

import json
import sys
import types

import pytest

from repo_modules import REPO, load


@pytest.fixture()
def tool():
    return load("tools/run_seat_ladder.py")


def _measures(status="completed", **seats):
    """A best_measures.json dict: seats = {"0.43": (survival score, stands_through value)}."""
    m = {}
    for seat, (survival, shortfall) in seats.items():
        seat = seat.replace("_", ".")
        m[f"{seat}:Survival"] = {"value": 0.0, "score": survival}
        m[f"{seat}:stands_through"] = {"value": shortfall, "score": 1500 * shortfall}
        m[f"{seat}:Wang2012"] = {"value": 1500.0, "score": 1.5}
    return {"fitness": 1.0, "status": status, "generation": 3, "measures": m}


def test_steps_run_from_first_to_last_in_ladder_order(tool):
    assert tool.steps("TP", 4312, 4238) == ["TP_low_r4312", "TP_low_r4275", "TP_low_r4238"]
    assert tool.steps("AP", 4140, 4140) == ["AP_low_r4140"]
    assert tool.steps("TP", 4200) == ["TP_low_r4200", "TP_low_r4170", "TP_low_r4140"]
    for strategy, first in (("TP", 4312), ("AP", 4825), ("AS", 4825), ("AC", 4825)):
        names = tool.steps(strategy, first, 4140)
        assert names[0] == f"{strategy}_low_r{first}" and names[-1] == f"{strategy}_low_r4140"
        for name in names:
            assert (REPO / "studies/sts3d/stages" / f"{name}.toml").is_file()
            assert (REPO / "studies/sts3d/stages" / f"{name}_stand.toml").is_file()
    with pytest.raises(SystemExit, match="no ladder step r4300"):
        tool.steps("TP", 4300, 4140)
    with pytest.raises(SystemExit, match="no seat ladder for 'XY'"):
        tool.steps("XY", 4312, 4140)


def test_stands_needs_every_seat_up_and_no_fall(tool):
    assert tool.stands(_measures(**{"0_43125": (0.0, 0.02), "0_435": (0.0, 0.0)}))
    # one seat's pelvis 0.05 m short of 0.895 m: below 0.85 m
    assert not tool.stands(_measures(**{"0_43125": (0.0, 0.05), "0_435": (0.0, 0.0)}))
    assert tool.stands(_measures(**{"0_43125": (0.0, 0.015)}), height=0.88)
    assert not tool.stands(_measures(**{"0_43125": (0.0, 0.022)}), height=0.88)
    # fell on one seat (Survival scored), or the simulation did not complete
    assert not tool.stands(_measures(**{"0_43125": (12.0, 0.0), "0_435": (0.0, 0.0)}))
    assert not tool.stands(_measures("terminated", **{"0_43125": (0.0, 0.0)}))
    single = {"status": "completed", "measures": {
        "Survival": {"value": 0.0, "score": 0.0}, "stands_through": {"value": 0.0, "score": 0}}}
    assert tool.stands(single)


def _stub_optimizer(monkeypatch, tool, stand_at):
    """optimize_scenario stub: 'runs' to max_generations, its best standing from stand_at."""
    calls = []

    def optimize_scenario(scenario, folder, seeds, *, workers, resume, max_generations,
                          progress):
        assert resume and seeds == [1] and not progress
        calls.append(max_generations)
        folder.mkdir(parents=True, exist_ok=True)
        up = stand_at is not None and max_generations >= stand_at
        best = _measures(**{"0_43": (0.0, 0.0 if up else 0.895)})
        best["generation"] = stand_at if up else max_generations - 1
        (folder / "best_measures.json").write_text(json.dumps(best))
    monkeypatch.setitem(sys.modules, "stsbio.scenario",
                        types.SimpleNamespace(optimize_scenario=optimize_scenario))
    return calls


def test_until_standing_stops_extra_generations_after_it_stands(tool, tmp_path, monkeypatch):
    calls = _stub_optimizer(monkeypatch, tool, stand_at=12)
    sc = types.SimpleNamespace(name="X")
    assert tool.until_standing(sc, tmp_path / "x", 40, 2, log=lambda s: None)
    # chunks of 5 until 15, where the best (generation 12) stands; then 4 more
    assert calls == [5, 10, 15, 15 + tool.EXTRA]


def test_until_standing_gives_up_at_the_limit(tool, tmp_path, monkeypatch):
    calls = _stub_optimizer(monkeypatch, tool, stand_at=None)
    lines = []
    assert not tool.until_standing(types.SimpleNamespace(name="X"), tmp_path / "x", 12, 2,
                                   log=lines.append)
    assert calls == [5, 10, 12]
    assert all("falls" in s for s in lines)


def test_a_step_searches_stand_then_rise_and_stand_then_everything_then_stand(
        tool, tmp_path, monkeypatch):
    import shutil
    stages = tmp_path / "stages"
    stages.mkdir()
    for suffix in ("", "_stand", "_risestand", "_restand"):
        shutil.copy(REPO / "studies/sts3d/stages" / f"TP_low_r4275{suffix}.toml", stages)
    monkeypatch.setattr(tool, "STUDY", tmp_path)
    starts, runs = [], []

    class Start:
        def write_par(self, path):
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text("")

    def state_search_init(stage, best, states, stds):
        starts.append((stage.name, states))
        return Start()

    def until_standing(scenario, folder, max_generations, workers, log):
        runs.append((scenario.name, folder.name, scenario["optimizer"]["sigma"]))
        return folder.name == stands_in

    monkeypatch.setattr(tool, "state_search_init", state_search_init)
    monkeypatch.setattr(tool, "until_standing", until_standing)
    monkeypatch.setattr("stsbio.control.ParameterSet.read_par", staticmethod(lambda p: None))
    stands_in = "TP_low_r4275_risestand"
    assert tool.run_step("TP_low_r4275", tmp_path / "prev.par", 40, 2) == \
        tmp_path / "results" / "TP_low_r4275_risestand" / "best.par"
    assert starts == [("TP_low_r4275_stand", ("P3",)), ("TP_low_r4275_risestand", ("P2", "P3"))]
    assert [r[1] for r in runs] == ["TP_low_r4275_stand", "TP_low_r4275_risestand"]
    assert all(r[2] == tool.STAND_SIGMA for r in runs)
    assert (tmp_path / "init" / "TP_low_r4275_risestand.par").is_file()
    # the whole step, from the rise-and-stand stage's best, then the stand state again
    starts.clear(), runs.clear()
    stands_in = "TP_low_r4275_restand"
    assert tool.run_step("TP_low_r4275", tmp_path / "prev.par", 40, 2) == \
        tmp_path / "results" / "TP_low_r4275_restand" / "best.par"
    assert [r[1] for r in runs] == ["TP_low_r4275_stand", "TP_low_r4275_risestand",
                                    "TP_low_r4275", "TP_low_r4275_restand"]
    assert runs[2][2] == 0.3 and runs[3][2] == tool.STAND_SIGMA
    assert starts[-1] == ("TP_low_r4275_restand", ("P3",))
    # nothing stands: stop
    starts.clear(), runs.clear()
    stands_in = None
    with pytest.raises(SystemExit, match="TP_low_r4275: no candidate stands"):
        tool.run_step("TP_low_r4275", tmp_path / "prev.par", 40, 2)
    assert len(runs) == 4
    # the whole step first (--whole-first): from the step's start, the state stage after
    starts.clear(), runs.clear()
    stands_in = "TP_low_r4275"
    assert tool.run_step("TP_low_r4275", tmp_path / "prev.par", 40, 2, before=()) == \
        tmp_path / "results" / "TP_low_r4275" / "best.par"
    assert [r[1] for r in runs] == ["TP_low_r4275"] and starts == []
    # again: the whole step once more from its best, then the stand state from that one's best
    inits = []
    real_until = until_standing

    def until_standing(scenario, folder, max_generations, workers, log):
        inits.append(scenario["controller"]["init"])
        return real_until(scenario, folder, max_generations, workers, log)
    monkeypatch.setattr(tool, "until_standing", until_standing)
    runs.clear()
    stands_in = "TP_low_r4275_again"
    assert tool.run_step("TP_low_r4275", tmp_path / "prev.par", 40, 2, before=(),
                         again=True) == tmp_path / "results" / "TP_low_r4275_again" / "best.par"
    assert [r[:2] for r in runs] == [("TP_low_r4275", "TP_low_r4275"),
                                     ("TP_low_r4275_again", "TP_low_r4275_again")]
    assert runs[1][2] == 0.3 and inits[1] == str(tmp_path / "results/TP_low_r4275/best.par")
    starts.clear(), runs.clear(), inits.clear()
    stands_in = "TP_low_r4275_restand"
    tool.run_step("TP_low_r4275", tmp_path / "prev.par", 40, 2, before=(), again=True)
    assert [r[1] for r in runs] == ["TP_low_r4275", "TP_low_r4275_again", "TP_low_r4275_restand"]
    assert starts == [("TP_low_r4275_restand", ("P3",))]


def test_ac_lows_chain_starts_from_its_ladders_last_standing_step(tool):
    """AC_low's solution came down AC's ladder to 0.445 m (AC_low_r4450, a ladder step) and
    on from there by runs that lowered the seat under one search: study.toml runs that
    chain (tools/make_sts3d_chains.py), whose root is that step's best, and whose first run
    read it."""
    import tomllib
    chains = load("tools/make_sts3d_chains.py")
    study = tomllib.loads((REPO / "studies/sts3d/study.toml").read_text())
    cond = next(c for c in study["conditions"]
                if (c["strategy"], c["condition"]) == ("AC", "low"))
    root, steps = chains.CHAINS["AC_low"]
    assert "AC_low_r4450" in tool.steps("AC", 4825) and root == "init/AC_low_r4450_best.par"
    first = tomllib.loads((REPO / "studies/sts3d" / steps[0].run / "scenario.toml").read_text())
    assert first["controller"]["init"] == "../../../" + root
    assert first["seat_lowering"]["to"] == 0.414
    assert cond["final"] == "stages/chains/AC_low.toml"
    assert cond["stages"] == [f"stages/chains/AC_low_chain{k}.toml"
                              for k in range(1, len(steps))]


def test_a_step_short_of_standing_runs_its_shift_stage_from_the_whole_steps_best(
        tool, tmp_path, monkeypatch):
    """AC_low_r4600: the whole step stood 11 mm short; its _vas stage (the rise's constant
    VAS excitation + 0.2, LADDER_SHIFT) from that best stood, and the ladder goes on from it."""
    import shutil
    import tomllib
    stages = tmp_path / "stages"
    stages.mkdir()
    for suffix in ("", "_vas", "_restand"):
        shutil.copy(REPO / "studies/sts3d/stages" / f"AC_low_r4600{suffix}.toml", stages)
    vas = tomllib.loads((stages / "AC_low_r4600_vas.toml").read_text())
    assert vas["search"]["shift"] == {r"^P2\.VAS\.C0$": 0.2} and vas["search"]["hold_arms"]
    nxt = tomllib.loads((REPO / "studies/sts3d/stages/AC_low_r4525.toml").read_text())
    assert nxt["controller"]["init"] == "../results/AC_low_r4600_vas/best.par"
    monkeypatch.setattr(tool, "STUDY", tmp_path)
    runs = []

    def until_standing(scenario, folder, max_generations, workers, log):
        runs.append((folder.name, scenario["controller"]["init"]))
        return folder.name == "AC_low_r4600_vas"

    monkeypatch.setattr(tool, "until_standing", until_standing)
    assert tool.run_step("AC_low_r4600", tmp_path / "prev.par", 40, 2, before=()) == \
        tmp_path / "results" / "AC_low_r4600_vas" / "best.par"
    assert runs == [("AC_low_r4600", str((tmp_path / "prev.par").resolve())),
                    ("AC_low_r4600_vas", str(tmp_path / "results/AC_low_r4600/best.par"))]


def test_ac_ladder_weighs_the_fall_and_charges_a_fall_in_progress_below_its_thresholds():
    """The committed stage files of AC's ladder carry the generator's LADDER_SURVIVAL,
    LADDER_CAPTURE, LADDER_HOLD_ARMS and LADDER_SIGMA: Survival 6000 below 0.48 m,
    capture_late (extrapolated mass centre over the feet from 2 s), the arms held and a
    smaller sigma below 0.465 m, and none of them above."""
    import tomllib
    gen = load("tools/make_sts3d_scenarios.py")
    below_survival, weight = gen.LADDER_SURVIVAL["AC"]
    low = tomllib.loads((REPO / "studies/sts3d/AC_low.toml").read_text())
    base_weight = next(m["weight"] for m in low["measures"] if m["type"] == "Survival")
    assert base_weight != weight
    assert gen.LADDER_SIGMA["AC"][1] < gen.ROBUST_LADDER_OPTIMIZER["sigma"]
    for h in gen.ROBUST_LADDERS["AC"][0][1:]:
        name = f"AC_low_r{round(h * 10000)}"
        sc = tomllib.loads((REPO / "studies/sts3d/stages" / f"{name}.toml").read_text())
        by_name = {m.get("name", m["type"]): m for m in sc["measures"]}
        assert by_name["Survival"]["weight"] == (weight if h < below_survival else base_weight), name
        capture = by_name.get("capture_late")
        if h < gen.LADDER_CAPTURE["AC"]:
            assert capture is not None and capture["extrapolated"] is True, name
            assert capture["start_time"] == 2.0 and capture["type"] == "BalanceOverFeet"
        else:
            assert capture is None, name
        held = sc.get("search", {}).get("hold_arms", False)
        assert held == (h < gen.LADDER_HOLD_ARMS["AC"]), name
        below_sigma, sigma = gen.LADDER_SIGMA["AC"]
        want = sigma if h < below_sigma else gen.ROBUST_LADDER_OPTIMIZER["sigma"]
        assert sc["optimizer"]["sigma"] == want, name
        for stage in ("stand", "risestand", "restand"):   # its state stages hold them too
            st = tomllib.loads((REPO / "studies/sts3d/stages" / f"{name}_{stage}.toml").read_text())
            assert st.get("search", {}).get("hold_arms", False) == held, (name, stage)


def test_before_names_the_state_stages_searched_before_the_whole_step(tool, monkeypatch):
    """``--before risestand``: AC_low_r4525 stood from its rise-and-stand stage alone;
    an unknown stage, or one with --whole-first, is refused before anything runs."""
    seen = []

    def run_step(name, init, max_generations, workers, log=print, before=(), again=False):
        seen.append((name, before))
        return init
    monkeypatch.setattr(tool, "run_step", run_step)
    args = ["AC", "--from", "4450", "--to", "4450", "--init", "x.par"]
    tool.main(args + ["--before", "risestand"])
    tool.main(args + ["--whole-first"])
    tool.main(args)
    assert seen == [("AC_low_r4450", ("risestand",)), ("AC_low_r4450", ()),
                    ("AC_low_r4450", ("stand", "risestand"))]
    for bad in (["--before", "sit"], ["--before", "stand", "--whole-first"]):
        with pytest.raises(SystemExit):
            tool.main(args + bad)
    assert len(seen) == 3
