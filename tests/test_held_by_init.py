"""A warm start whose .par holds parameters at std 0 says so before an optimization
(stsbio.scenario.setup: TP_low's later runs searched 144 of its 1124 parameters so)."""
from __future__ import annotations

from pathlib import Path

from stsbio.scenario import load_scenario
from stsbio.scenario.setup import build

RESULTS = Path(__file__).resolve().parents[1] / "studies" / "sts3d" / "results"


def test_an_init_with_zero_stds_is_named_and_use_init_std_false_searches_all():
    sc = load_scenario(RESULTS / "TP_low" / "scenario.toml")
    assert sc["controller"]["use_init_std"] is True
    held = build(sc)
    assert held.template.n_free == 144            # the rise state's (P2) legs and trunk
    (note,) = held.notes
    assert "std column is 0 for 980 of the 1124 parameters the scenario searches" in note
    assert "P1.GMED.C0" in note
    assert str(RESULTS / "TP_low" / "init.par") in note
    free = build(sc.with_changes(controller={"use_init_std": False}))
    assert free.notes == () and free.template.n_free == 1124


def test_an_init_that_searches_every_parameter_says_nothing():
    sc = load_scenario(RESULTS / "AC_normal" / "scenario.toml")
    assert build(sc).notes == ()
    assert build(sc.with_changes(controller={"use_init_std": True})).notes == ()  # its stds > 0
