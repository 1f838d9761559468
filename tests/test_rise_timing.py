"""tools/rise_timing.py: when a shipped solution rises, and its pelvis when the stand window
opens, against what the study's replay reports for the same solution."""
from __future__ import annotations

import json

import pytest

from repo_modules import REPO, load

STUDY = REPO / "studies" / "sts3d"


def test_ac_normal_rises_before_the_window_and_its_lowest_is_the_replays():
    tool = load("tools/rise_timing.py")
    from stsbio.control import ParameterSet
    from stsbio.scenario import load_scenario
    sc = load_scenario(STUDY / "AC_normal.toml")
    par = ParameterSet.read_par(STUDY / "results" / "AC_normal" / "best.par")
    r = tool.rise_timing(sc, {n: par[n] for n in par.names})
    assert 0.9 < r["rise"] < 1.5 and r["end"] == pytest.approx(3.0)
    assert r["at"] >= r["lowest_after"] >= 0.88           # the study's "stands"
    # the optimizer's own record of the same solution: stands_through's value is how far
    # the lowest pelvis after 1.5 s is below its min_height (0 when it never is)
    best = json.loads((STUDY / "results" / "AC_normal" / "best_measures.json").read_text())
    m = best["measures"]["stands_through"]
    floor = next(x["min_height"] for x in sc.measures if x.get("name") == "stands_through")
    assert m["value"] == pytest.approx(max(0.0, floor - r["lowest_after"]), abs=2e-3)
