"""tools/make_arm_search_init.py: a warm start whose arm parameters search wider."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from stsbio.control import ParameterSet
from stsbio.control.search_space import ARM_PARAMETER
from stsbio.scenario import load_scenario
from stsbio.scenario.setup import build

from repo_modules import load

ROOT = Path(__file__).resolve().parents[1]


def _tool():
    return load("tools/make_arm_search_init.py")


def test_arm_parameters_get_the_wide_std_and_the_rest_keep_the_template(tmp_path):
    tool = _tool()
    scenario = load_scenario(ROOT / "studies" / "sts3d" / "stages" / "AP_normal_arms.toml")
    best_par = ROOT / "studies" / "sts3d" / "init" / "AP_normal_stage1_best.par"
    best = ParameterSet.read_par(best_par)
    out = tmp_path / "arms.par"
    tool.main([str(scenario.source), str(best_par), str(out), "--arm-std", "0.2"])
    par = ParameterSet.read_par(out)
    arm = np.array([bool(ARM_PARAMETER.match(n)) for n in par.names])
    assert 600 < arm.sum() < len(par.names) - 300          # 14 arm muscles of 26 per side
    assert np.all(par.std[arm] == 0.2)
    template = build(scenario).template
    assert list(template.names) == list(par.names)
    np.testing.assert_array_equal(par.std[~arm], template.std[~arm])
    for name in ("P1.VAS.C0", "P2.DEL1.C0", "P1.LATD-pelvis_tilt.KP"):
        assert par[name] == best[name]
        assert par.mean[par.names.index(name)] == best[name]
    assert ARM_PARAMETER.match("P2.TRIL.KL") and not ARM_PARAMETER.match("P2.VAS-HAM.KL")


def test_quiet_arms_sets_arm_gains_and_leaves_the_source_alone():
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
    from stsbio.control.search_space import QUIET_C0, quiet_arms
    from stsbio.control import ParameterSet
    names = ["P1.LATD.C0", "P1.LATD.KL", "P2.PECM2-DEL1.KF", "P1.TRIL-pelvis_tilt.KP",
             "P1.TRIL-pelvis_tilt.P0", "P1.VAS.KL"]
    src = ParameterSet(names, [0.5] * 6, [0.01] * 6, [-9] * 6, [9] * 6, [0.4] * 6)
    q = quiet_arms(src)
    # own reflexes (LATD.KL) and the trunk target (P0) kept; antagonist and trunk gains off
    assert [q[n] for n in names] == [QUIET_C0, 0.4, 0.0, 0.0, 0.4, 0.4]
    assert list(q.mean[:4]) == [QUIET_C0, 0.5, 0.0, 0.0]
    assert list(src.mean) == [0.5] * 6 and list(src.value) == [0.4] * 6   # a copy
