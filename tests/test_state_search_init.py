"""tools/make_state_search_init.py: a warm start that searches some states and holds the rest."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from stsbio.control import ParameterSet
from stsbio.control.search_space import ARM_PARAMETER
from stsbio.scenario import load_scenario
from stsbio.scenario.setup import build

from repo_modules import load

ROOT = Path(__file__).resolve().parents[1]
STAGE = ROOT / "studies" / "sts3d" / "stages" / "AP_unloaded_stand.toml"
BEST = ROOT / "studies" / "sts3d" / "init" / "AP_unloaded_run4_best.par"


def _tool():
    return load("tools/make_state_search_init.py")


@pytest.fixture(scope="module")
def template():
    sc = load_scenario(STAGE)
    return build(sc.with_changes(controller={"init": None})).template


def test_only_the_searched_state_is_free_and_every_value_is_the_best(tmp_path, template):
    tool = _tool()
    out = tmp_path / "stand.par"
    tool.main([str(STAGE), str(BEST), str(out), "--state", "P3",
               "--std", "P3.lumbar_extension.P0=0.05"])
    par, best = ParameterSet.read_par(out), ParameterSet.read_par(BEST)
    assert list(par.names) == list(template.names)
    p3 = np.array([n.startswith("P3.") for n in par.names])
    assert 300 < p3.sum() < len(par.names) - 600
    assert np.all(par.std[~p3] == 0.0)                  # held: constant for CMA-ES
    i = par.names.index("P3.lumbar_extension.P0")
    assert par.std[i] == 0.05
    rest = p3.copy()
    rest[i] = False
    np.testing.assert_array_equal(par.std[rest], template.std[rest])
    for name in ("P1.VAS.C0", "P2.VAS.KL", "P3.GMAX.C0", "P1.duration", "P2.duration"):
        assert par[name] == best[name] == par.mean[par.names.index(name)]
    assert par.std[par.names.index("P2.duration")] == 0.0   # a duration ends its state


def test_arm_states_search_only_their_arm_muscles_beside_whole_states(template):
    tool = _tool()
    sc = load_scenario(STAGE)
    best = ParameterSet.read_par(BEST)
    par = tool.state_search_init(sc, best, arm_states=["P1", "P2"])
    free = [n for n, s in zip(par.names, par.std) if s > 0]
    assert free and all(n.split(".")[0] in ("P1", "P2") for n in free)
    assert all(ARM_PARAMETER.match(n) for n in free)
    assert "P1.TRIL.KL" in free and "P1.VAS.KL" not in free and "P3.TRIL.KL" not in free
    both = tool.state_search_init(sc, best, states=["P3"], arm_states=["P1", "P2"])
    free_both = {n for n, s in zip(both.names, both.std) if s > 0}
    assert free_both == set(free) | {n for n in both.names
                                     if n.startswith("P3.") and not n.endswith(".duration")}


def test_an_unknown_state_or_a_held_std_is_refused():
    tool = _tool()
    sc, best = load_scenario(STAGE), ParameterSet.read_par(BEST)
    with pytest.raises(SystemExit, match="no controller state 'P4'"):
        tool.state_search_init(sc, best, "P4")
    with pytest.raises(SystemExit, match="name a state"):
        tool.state_search_init(sc, best)
    with pytest.raises(SystemExit, match="P2.VAS.C0: not a searched parameter"):
        tool.state_search_init(sc, best, "P3", stds={"P2.VAS.C0": 1.0})
