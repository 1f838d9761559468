"""tools/search_on.py: a search on from a shipped solution, set up without hand edits."""
from __future__ import annotations

import argparse
import shlex
from pathlib import Path

import pytest

from stsbio.scenario import load_scenario
from stsbio.scenario.spec import DEFAULTS

from repo_modules import load

ROOT = Path(__file__).resolve().parents[1]
#: a results folder whose scenario searches part of its parameters ([search]): session 32's
#: AS_low, shipped until session 38
RESULTS = ROOT / "studies" / "sts3d" / "curriculum" / "runs" / "AS_low_arms_run1"


def _tool():
    return load("tools/search_on.py")


def test_the_stage_keeps_every_term_and_adds_one(tmp_path):
    src = load_scenario(RESULTS / "scenario.toml")
    assert src["search"] != DEFAULTS["search"], "the example needs a [search] section to drop"
    out = tmp_path / "stage"
    assert _tool().main([str(RESULTS), str(out), "--name", "AS_low_chatter",
                         "--measure", "ActivationChatter:chatter:10000",
                         "--max-generations", "7"]) == 0
    sc = load_scenario(out / "scenario.toml")
    assert sc.name == "AS_low_chatter"
    assert sc["search"] == DEFAULTS["search"]
    assert sc.path(sc["controller"]["init"]) == out / "start.par"
    assert (out / "start.par").read_bytes() == (RESULTS / "best.par").read_bytes()
    assert (sc["optimizer"]["popsize"], sc["optimizer"]["sigma"],
            sc["optimizer"]["max_generations"]) == (32, 0.01, 7)
    assert sc.measures[:-1] == src.measures          # every weight as it was
    assert sc.measures[-1] == {"type": "ActivationChatter", "name": "chatter", "weight": 10000.0}
    for sec in ("model", "chair", "pose", "simulation", "robust"):
        assert sc[sec] == src[sec], sec
    command = shlex.split((out / "command.txt").read_text().splitlines()[-1])
    assert command[:5] == ["python", "-m", "stsbio", "optimize", "scenario.toml"]
    assert command[command.index("--max-generations") + 1] == "7"


def test_a_name_taken_or_a_bad_term_is_refused(tmp_path):
    tool = _tool()
    taken = next(m["name"] for m in load_scenario(RESULTS / "scenario.toml").measures
                 if "name" in m)
    with pytest.raises(SystemExit, match="already has a measure named"):
        tool.main([str(RESULTS), str(tmp_path / "a"), "--measure", f"Wang2012:{taken}:1"])
    with pytest.raises(SystemExit):
        tool.main([str(RESULTS), str(tmp_path / "b"), "--measure", "ActivationChatter:10000"])
    with pytest.raises(SystemExit, match="no such file"):
        tool.main([str(tmp_path), str(tmp_path / "c")])
    assert not (tmp_path / "a").exists()


def test_the_objective_after_a_stage_starts_from_the_stage_best(tmp_path):
    stage_best = tmp_path / "stage_best.par"
    stage_best.write_text((ROOT / "studies" / "sts3d" / "init" / "AS_low_prefinal_best.par")
                          .read_text())
    out = tmp_path / "after"
    _tool().main([str(RESULTS), str(out), "--start", str(stage_best)])
    sc = load_scenario(out / "scenario.toml")
    assert sc.name == f"{RESULTS.name}_searched_on"
    assert sc.measures == load_scenario(RESULTS / "scenario.toml").measures
    assert (out / "start.par").read_bytes() == stage_best.read_bytes()
    assert str(stage_best) in (out / "command.txt").read_text()


def test_a_term_takes_the_measure_s_own_options(tmp_path):
    tool = _tool()
    spec = tool.measure_spec("PelvisHeight:rise_through:1000:min_height=0.925,start_time=1.55,"
                             "aggregate=max")
    assert spec == {"type": "PelvisHeight", "name": "rise_through", "weight": 1000.0,
                    "min_height": 0.925, "start_time": 1.55, "aggregate": "max"}
    assert tool.measure_spec("Wang2012:e:1:include_basal=false")["include_basal"] is False
    for bad in ("PelvisHeight:h:1:min_height", "PelvisHeight:h:1:weight=2",
                "PelvisHeight:h:1:no_such_key=1", "NoSuchMeasure:h:1"):
        with pytest.raises(argparse.ArgumentTypeError):
            tool.measure_spec(bad)
    out = tmp_path / "stage"
    tool.main([str(RESULTS), str(out), "--measure",
               "PelvisHeight:rise_through:1000:min_height=0.925,start_time=1.55"])
    assert load_scenario(out / "scenario.toml").measures[-1] == {
        "type": "PelvisHeight", "name": "rise_through", "weight": 1000.0,
        "min_height": 0.925, "start_time": 1.55}


def test_a_search_on_searches_every_parameter_whatever_the_start_held(tmp_path):
    # TP_low's best.par holds 980 of its 1124 parameters at std 0 (its rise state alone was
    # searched since session 32); the search on must not inherit that
    from stsbio.scenario.setup import build
    results = ROOT / "studies" / "sts3d" / "results" / "TP_low"
    assert _tool().main([str(results), str(tmp_path / "on")]) == 0
    sc = load_scenario(tmp_path / "on" / "scenario.toml")
    assert sc["controller"]["use_init_std"] is False
    setup = build(sc)
    assert setup.notes == () and setup.template.n_free == len(setup.template) == 1124
