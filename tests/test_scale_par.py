"""tools/scale_par.py: hand-tuned warm starts, reproducibly."""
from __future__ import annotations

from pathlib import Path

import pytest

from stsbio.control import ParameterSet

from repo_modules import load

ROOT = Path(__file__).resolve().parents[1]


def _tool():
    return load("tools/scale_par.py")


def _par():
    names = ["P2.RF.C0", "P2.RF-pelvis_tilt.P0", "P2.VAS.KL", "P1.RF.C0"]
    return ParameterSet(names, [0.2, -0.4, 1.0, 0.3], [0.01] * 4, [-9] * 4, [9] * 4,
                        [0.1, -0.2, 0.8, 0.5])


def test_matching_values_and_means_scale_and_the_rest_stay(tmp_path):
    tool = _tool()
    src, out = tmp_path / "in.par", tmp_path / "out.par"
    _par().write_par(src)
    tool.main([str(src), str(out), r"^P2\.RF[.-]=0.5", r"VAS\.KL$=2"])
    p = ParameterSet.read_par(out)
    assert [p[n] for n in p.names] == [0.05, -0.1, 1.6, 0.5]
    assert list(p.mean) == [0.1, -0.2, 2.0, 0.3]
    assert list(p.std) == [0.01] * 4


def test_a_pattern_that_matches_nothing_or_a_bad_spec_is_refused():
    tool = _tool()
    with pytest.raises(SystemExit, match="matches no parameter"):
        tool.scale(_par(), [(r"^P3\.", 0.5)])
    with pytest.raises(SystemExit):
        tool.main(["a.par", "b.par", "no-factor"])


#: the committed hand-tuned starts: (source, result, specs), as tools/scale_par.py documents
HAND_TUNED = (
    ("TP_unloaded_run1_best.par", "TP_unloaded_vas_half.par", [(r"^P2\.VAS\.(C0|KL|KV|KF)$", 0.5)]),
    ("AP_unloaded_run1_best.par", "AP_unloaded_vas065.par", [(r"^P2\.VAS\.(C0|KL|KV|KF)$", 0.65)]),
    ("AP_unloaded_stand_best.par", "AP_unloaded_stand_best_rf05.par", [(r"^P2\.RF[.-]", 0.5)]),
)


@pytest.mark.parametrize("source,result,specs", HAND_TUNED)
def test_the_committed_hand_tuned_starts_are_what_the_tool_writes(source, result, specs):
    init = ROOT / "studies" / "sts3d" / "init"
    made, n = _tool().scale(ParameterSet.read_par(init / source), specs)
    kept = ParameterSet.read_par(init / result)
    assert list(made.names) == list(kept.names) and n >= 4
    assert list(made.value) == list(kept.value) and list(made.mean) == list(kept.mean)
    assert list(made.std) == list(kept.std)
