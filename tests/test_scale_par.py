"""tools/scale_par.py: hand-tuned warm starts, reproducibly."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from stsbio.control import ParameterSet

ROOT = Path(__file__).resolve().parents[1]


def _tool():
    spec = importlib.util.spec_from_file_location("scale_par", ROOT / "tools" / "scale_par.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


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
