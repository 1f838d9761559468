"""A scenario's [search] section: the hand-made warm starts of the 3-D study, declared.

Oracles: the start files the tools wrote in earlier sessions (init/*.par, committed) must be
what a scenario that declares the same search builds, with no file written in between.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from stsbio.control import ParameterSet
from stsbio.control.search_space import (ARM_PARAMETER, SearchSpaceError, restrict, scale,
                                       shift, take_arms)
from stsbio.scenario import ScenarioError, load_scenario
from stsbio.scenario.setup import build

STUDY = Path(__file__).resolve().parents[1] / "studies" / "sts3d"


def _template(stage: str, **search):
    sc = load_scenario(STUDY / "stages" / f"{stage}.toml")
    return sc, build(sc.with_changes(**search)).template


def test_declared_state_search_is_the_tools_start_file():
    # AP_unloaded_stand's start: tools/make_state_search_init.py --state P3 with the trunk
    # motors' targets at std 0.05, from run 4's best (session 10)
    sc, written = _template("AP_unloaded_stand")
    trunk = {"P3.lumbar_extension.P0": 0.05, "P3.thorax_extension.P0": 0.05}
    _, declared = _template("AP_unloaded_stand", controller={
        "init": str(STUDY / "init" / "AP_unloaded_run4_best.par"), "use_init_std": False},
        search={"states": ["P3"], "std": trunk})
    assert declared.names == written.names
    np.testing.assert_allclose(declared.value, written.value, rtol=0, atol=1e-12)
    np.testing.assert_allclose(declared.std, written.std, rtol=1e-12, atol=0)
    free = [n for n, s in zip(declared.names, declared.std) if s > 0]
    assert free and all(n.startswith("P3.") and not n.endswith(".duration") for n in free)
    assert declared.std[declared.names.index("P3.lumbar_extension.P0")] == 0.05


def test_declared_quiet_arms_and_arm_std_are_the_tools_start_file():
    # AP_normal's quiet-arms start: tools/make_arm_search_init.py --quiet-arms from TP_normal
    _, written = _template("AP_normal_arms", controller={
        "init": str(STUDY / "init" / "AP_normal_quiet_arms.par")})
    _, declared = _template("AP_normal_arms", controller={
        "init": str(STUDY / "init" / "TP_normal_run1_best.par"), "use_init_std": False},
        search={"quiet_arms": True, "arm_std": 0.1})
    np.testing.assert_allclose(declared.value, written.value, rtol=0, atol=1e-12)
    np.testing.assert_allclose(declared.std, written.std, rtol=1e-12, atol=0)
    assert declared.value[declared.names.index("P1.TRIL.C0")] == 0.02


def test_declared_scale_is_the_hand_scaled_start():
    # TP_unloaded run 3's start: run 1's best with the rise state's VAS reflexes halved
    # (tools/scale_par.py, session 7)
    pattern = r"^P2\.VAS\.(C0|KL|KV|KF)$"
    sc = load_scenario(STUDY / "TP_unloaded.toml").with_changes(controller={
        "init": str(STUDY / "init" / "TP_unloaded_run1_best.par")}, search={
        "scale": {pattern: 0.5}})
    declared = build(sc).template
    hand = ParameterSet.read_par(STUDY / "init" / "TP_unloaded_vas_half.par")
    for n in ("P2.VAS.C0", "P2.VAS.KL", "P2.VAS.KV", "P2.VAS.KF", "P2.GMAX.KL", "P1.VAS.KL"):
        assert declared[n] == pytest.approx(hand[n], rel=1e-12), n
    src = ParameterSet.read_par(STUDY / "init" / "TP_unloaded_run1_best.par")
    assert declared["P2.VAS.KL"] == pytest.approx(0.5 * src["P2.VAS.KL"], rel=1e-12)
    assert declared["P2.GMAX.KL"] == pytest.approx(src["P2.GMAX.KL"], rel=1e-12)


def test_declared_shift_adds_to_the_start_and_nothing_else():
    # AC_low_r4600_vas: run 4's best with the rise state's constant VAS excitation + 0.2
    src = ParameterSet.read_par(STUDY / "init" / "AC_low_r4600_run4_best.par")
    sc = load_scenario(STUDY / "stages" / "AC_low_r4600.toml").with_changes(controller={
        "init": str(STUDY / "init" / "AC_low_r4600_run4_best.par")},
        search={"hold_arms": True, "shift": {r"^P2\.VAS\.C0$": 0.2}})
    got = build(sc).template
    assert got["P2.VAS.C0"] == pytest.approx(src["P2.VAS.C0"] + 0.2, abs=1e-12)
    changed = [n for n in got.names if got[n] != src[n]]
    assert changed == ["P2.VAS.C0"]
    assert 'shift = { "^P2\\\\.VAS\\\\.C0$" = 0.2 }' in sc.to_toml()


def test_bad_search_settings_name_the_file_and_the_key():
    base = load_scenario(STUDY / "stages" / "AP_unloaded_stand.toml")
    where = str(base.source)
    with pytest.raises(ScenarioError, match=r"\[search\] states: \['P4'\]"):
        base.with_changes(search={"states": ["P4"]})
    with pytest.raises(ScenarioError, match="not a regular expression"):
        base.with_changes(search={"scale": {"P2.(VAS": 0.5}})
    with pytest.raises(ScenarioError, match=r"expected a table of regex = factor"):
        base.with_changes(search={"scale": {"P2": "half"}})
    with pytest.raises(ScenarioError, match=r"shift 'P2.\(VAS': not a regular expression"):
        base.with_changes(search={"shift": {"P2.(VAS": 0.1}})
    with pytest.raises(ScenarioError, match=r"expected a table of regex = offset"):
        base.with_changes(search={"shift": {"P2": "more"}})
    for bad, msg in (({"scale": {"^P9\\.": 0.5}}, "matches no parameter"),
                     ({"states": ["P3"], "std": {"P2.VAS.KL": 0.1}}, "not a searched")):
        with pytest.raises(ScenarioError, match=msg) as err:
            build(base.with_changes(search=bad))
        assert where in str(err.value) and "[search]" in str(err.value)


def test_a_default_search_section_is_left_out_of_the_file():
    sc = load_scenario(STUDY / "stages" / "AP_unloaded_stand.toml")
    assert "[search]" not in sc.to_toml()
    assert "[search]\nstates = [\"P3\"]" in sc.with_changes(search={"states": ["P3"]}).to_toml()


def test_scale_and_restrict_on_a_small_set():
    p = ParameterSet(["P1.duration", "P1.VAS.KL", "P2.VAS.KL", "P2.TRIL.C0"],
                     mean=[0.5, 1.0, 2.0, 0.3], std=[0.1, 0.1, 0.1, 0.1],
                     min=[-np.inf] * 4, max=[np.inf] * 4)
    s = scale(p, {r"\.VAS\.": 0.5, r"^P2\.": 2.0})
    assert list(s.value) == [0.5, 0.5, 2.0, 0.6] and list(p.value) == [0.5, 1.0, 2.0, 0.3]
    d = shift(p, {r"\.VAS\.": 0.25, r"^P2\.": -1.0})
    assert list(d.value) == [0.5, 1.25, 1.25, -0.7] and list(d.mean) == list(d.value)
    with pytest.raises(SearchSpaceError, match=r"shift '\^P9': matches no parameter"):
        shift(p, {"^P9": 0.1})
    r = restrict(p.copy(), states=("P1",), arm_states=("P2",), arm_std=0.3)
    assert list(r.std) == [0.0, 0.1, 0.0, 0.3]             # P1's duration held
    t = restrict(p.copy(), parameters=("P1.duration",))
    assert list(t.std) == [0.1, 0.0, 0.0, 0.0]             # a named duration is searched
    with pytest.raises(SearchSpaceError, match="no parameter 'P9.x'"):
        restrict(p.copy(), parameters=("P9.x",))
    with pytest.raises(SearchSpaceError, match="no controller state"):
        restrict(p.copy(), states=("P3",), known_states=("P1", "P2"))


def test_arms_from_takes_every_arm_parameter_of_the_donor_and_nothing_else():
    p = ParameterSet(["P1.VAS.KL", "P1.TRIL.C0", "P2.TRIL-BICL.KL", "P2.DEL1.KV"],
                     mean=[1.0, 0.3, 0.2, 0.4], std=[0.1] * 4, min=[-np.inf] * 4,
                     max=[np.inf] * 4)
    donor = ParameterSet(["P1.VAS.KL", "P1.TRIL.C0", "P2.TRIL-BICL.KL", "P2.DEL1.KV"],
                         mean=[9.0, 0.05, 0.0, 0.7], std=[0.0] * 4, min=[-np.inf] * 4,
                         max=[np.inf] * 4)
    out = take_arms(p, donor)
    assert list(out.value) == [1.0, 0.05, 0.0, 0.7] and list(out.mean) == list(out.value)
    assert list(p.value) == [1.0, 0.3, 0.2, 0.4]            # the start itself unchanged
    short = ParameterSet(["P1.TRIL.C0"], mean=[0.1], std=[0.0], min=[-np.inf], max=[np.inf])
    with pytest.raises(SearchSpaceError, match="no parameter 'P2.TRIL-BICL.KL'"):
        take_arms(p, short)


def test_declared_arms_from_is_the_swapped_start():
    # AC_normal_from_AS: AS_normal's solution with the AC curriculum's arm reflexes, both
    # symmetric; AC's arms are per side, so each side starts from the shared values
    from stsbio.control.parameters import split_sides
    sc = load_scenario(STUDY / "stages" / "AC_normal_from_AS.toml")
    got = build(sc).template
    rise = ParameterSet.read_par(STUDY / "results" / "AS_normal" / "best.par")
    shared = ParameterSet.read_par(STUDY / "init" / "AC_normal_stand_best.par")
    arms = split_sides(shared, got.names)
    swapped = [n for n in got.names if ARM_PARAMETER.match(n)]
    assert len(swapped) > 1200 and "P1.CORB_r.C0" in swapped and "P1.CORB.C0" in shared
    for n in got.names:
        want = arms[n] if n in swapped else rise[n]
        assert got.value[got.names.index(n)] == want, n
    with pytest.raises(ScenarioError, match=r"\[search\] arms_from: .*nothing.par: no such"):
        build(sc.with_changes(search={"arms_from": "nothing.par"}))
    with pytest.raises(ScenarioError, match=r"\[search\] arms_from = 3: expected str"):
        sc.with_changes(search={"arms_from": 3})
    with pytest.raises(ScenarioError, match=r"arms_from = '': expected a .par"):
        sc.with_changes(search={"arms_from": ""})


def test_a_run_folder_carries_its_arms_from_file(tmp_path):
    from stsbio.scenario.optimization import prepare_folder
    sc = load_scenario(STUDY / "stages" / "AC_normal_from_AS.toml")
    prepare_folder(sc, tmp_path)
    assert (tmp_path / "arms_from.par").read_bytes() == (
        STUDY / "init" / "AC_normal_stand_best.par").read_bytes()
    ran = load_scenario(tmp_path / "scenario.toml")
    assert ran["search"]["arms_from"] == "arms_from.par"
    np.testing.assert_array_equal(build(ran).template.value, build(sc).template.value)


@pytest.mark.parametrize("name, arm", [
    ("P1.DEL1.C0", True), ("P1.DEL1_r.C0", True), ("P2.TRIL_l-BICL_l.KL", True),
    ("P3.PECM1-pelvis_tilt.KP", True), ("P1.VAS.C0", False), ("P1.VAS_r.C0", False),
    ("P1.GMAX_r-ILIAC_r.KL", False), ("P1.DEL1x.C0", False)])
def test_arm_parameters_are_found_with_or_without_a_side(name, arm):
    """Per-side arms (``per_side_limbs``) name their parameters ``P1.DEL1_r.C0``."""
    assert bool(ARM_PARAMETER.match(name)) is arm
    from stsbio.control.search_space import ARM_C0, ARM_GAIN
    assert bool(ARM_C0.match(name)) is (arm and name.endswith(".C0"))
    assert bool(ARM_GAIN.match(name)) is (arm and "-" in name)


def test_hold_arms_holds_every_arm_parameter_and_searches_the_rest():
    p = ParameterSet(["P1.duration", "P1.VAS.KL", "P1.TRIL_r.C0", "P2.TRIL_l-BICL_l.KL",
                      "P2.DEL1_r-pelvis_tilt.KP", "P2.GMAX.KF"],
                     mean=[0.5, 1.0, 0.3, 0.2, 0.1, 0.4], std=[0.05] + [0.1] * 5,
                     min=[-np.inf] * 6, max=[np.inf] * 6)
    r = restrict(p.copy(), hold_arms=True)
    assert list(r.std) == [0.05, 0.1, 0.0, 0.0, 0.0, 0.1]   # durations still searched
    s = restrict(p.copy(), states=("P2",), hold_arms=True)
    assert list(s.std) == [0.0, 0.0, 0.0, 0.0, 0.0, 0.1]
    for bad in ({"arm_states": ("P1",)}, {"arm_std": 0.1}):
        with pytest.raises(SearchSpaceError, match="hold_arms"):
            restrict(p.copy(), hold_arms=True, **bad)
    with pytest.raises(SearchSpaceError, match="not a searched parameter"):
        restrict(p.copy(), hold_arms=True, stds={"P1.TRIL_r.C0": 0.2})


def test_declared_hold_arms_searches_only_the_legs_and_trunk_of_a_crossed_arm_step():
    sc = load_scenario(STUDY / "stages" / "AC_low_490.toml")
    assert "hold_arms" not in sc.to_toml()                 # a default the files leave out
    held = sc.with_changes(search={"hold_arms": True})
    assert "hold_arms = true" in held.to_toml()
    free, t = build(sc).template, build(held).template
    arms = [bool(ARM_PARAMETER.match(n)) for n in t.names]
    assert sum(arms) > len(arms) / 2                        # per-side crossed arms
    assert all((s == 0.0) == a for s, a, f in zip(t.std, arms, free.std) if f > 0)
    assert list(t.mean) == list(free.mean)                  # the start is unchanged
